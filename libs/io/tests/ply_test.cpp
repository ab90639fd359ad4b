// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/io/ply.h>
#include <coopmap/test/helpers.h>
#include <gtest/gtest.h>

#include <fstream>

namespace {
using coopmap::io::ColoredPoint;

TEST(Ply, RoundTripsPointsAndColours) {
    const std::vector<ColoredPoint> pts = {{{1.5f, -2.f, 0.25f}, {255, 0, 10}},
                                           {{-100.f, 3.f, 7.f}, {1, 2, 3}}};
    const auto path = coopmap::test::scratchDir("ply") / "a.ply";
    coopmap::io::savePly(path, pts);
    const auto back = coopmap::io::loadPly(path);
    ASSERT_EQ(back.size(), 2u);
    EXPECT_EQ(back[1].p, pts[1].p);
    EXPECT_EQ(back[0].rgb, pts[0].rgb);
    std::ifstream f(path);
    std::string header((std::istreambuf_iterator<char>(f)), {});
    EXPECT_EQ(header.find("element face"), std::string::npos);
}

TEST(Ply, TruncatedFileIsAnError) {
    const auto dir = coopmap::test::scratchDir("ply_bad");
    coopmap::io::savePly(dir / "a.ply", std::vector<ColoredPoint>(10));
    std::filesystem::resize_file(dir / "a.ply", std::filesystem::file_size(dir / "a.ply") - 5);
    EXPECT_THROW((void)coopmap::io::loadPly(dir / "a.ply"), std::runtime_error);
}

TEST(VoxelDownsample, OnePointPerCellAtTheCentroid) {
    std::vector<ColoredPoint> pts;
    for (int i = 0; i < 10; ++i) pts.push_back({{0.01f * static_cast<float>(i), 0.05f, 0.05f}, {}});
    pts.push_back({{-0.05f, 0.05f, 0.05f}, {}});  // the next cell in -x
    const auto out = coopmap::io::voxelDownsample(pts, 0.1);
    ASSERT_EQ(out.size(), 2u);
    EXPECT_NEAR(out[0].p.x(), 0.045f, 1e-6);
    EXPECT_NEAR(out[1].p.x(), -0.05f, 1e-6);
}

}  // namespace
