// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/registration/voxel_filter_2d.h"

#include <gtest/gtest.h>

namespace coopmap::registration {
namespace {
TEST(VoxelCentroids, OneCentroidPerCellInFirstSeenOrder) {
    // cells of 1 m: (0,0) gets two points, (-1,0) one (negative coordinates floor down), (0,0)
    // again
    const std::vector<Eigen::Vector2d> pts = {{0.2, 0.2}, {-0.5, 0.5}, {0.6, 0.8}, {0.1, 0.1}};
    const auto out = voxelCentroids(pts, 1.0);
    ASSERT_EQ(out.size(), 2u);
    EXPECT_NEAR(out[0].x(), (0.2 + 0.6 + 0.1) / 3, 1e-12);
    EXPECT_NEAR(out[0].y(), (0.2 + 0.8 + 0.1) / 3, 1e-12);
    EXPECT_NEAR(out[1].x(), -0.5, 1e-12);
    EXPECT_EQ(voxelCentroids(pts, 0).size(), pts.size());
}
}  // namespace
}  // namespace coopmap::registration
