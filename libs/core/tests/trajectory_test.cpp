// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/core/trajectory.h>
#include <gtest/gtest.h>

namespace {
using coopmap::core::Trajectory;
using mrpt::poses::CPose3D;

TEST(Trajectory, InterpolatesTranslationAndYaw) {
    Trajectory tr;
    tr.push_back(0.0, CPose3D(0, 0, 0, 0, 0, 0));
    tr.push_back(1.0, CPose3D(2, 0, 0, M_PI / 2, 0, 0));
    const auto mid = tr.interpolate(0.5);
    ASSERT_TRUE(mid.has_value());
    EXPECT_NEAR(mid->yaw(), M_PI / 4, 1e-12);
    // Interpolation on SE(3) follows the arc of constant twist: the end point is reached exactly.
    const auto end = tr.interpolate(1.0);
    ASSERT_TRUE(end.has_value());
    EXPECT_NEAR(end->x(), 2.0, 1e-12);
    // Pure translation interpolates linearly.
    Trajectory line;
    line.push_back(10.0, CPose3D(0, 0, 0, 0, 0, 0));
    line.push_back(12.0, CPose3D(4, -2, 1, 0, 0, 0));
    const auto q = line.interpolate(10.5, /*max_gap=*/5.0);
    ASSERT_TRUE(q.has_value());
    EXPECT_NEAR(q->x(), 1.0, 1e-12);
    EXPECT_NEAR(q->y(), -0.5, 1e-12);
    EXPECT_NEAR(q->z(), 0.25, 1e-12);
}

TEST(Trajectory, InterpolateOutsideOrAcrossGapsIsEmpty) {
    Trajectory tr;
    tr.push_back(0.0, CPose3D());
    tr.push_back(5.0, CPose3D(1, 0, 0, 0, 0, 0));
    EXPECT_FALSE(tr.interpolate(-0.1).has_value());
    EXPECT_FALSE(tr.interpolate(5.1).has_value());
    EXPECT_FALSE(tr.interpolate(2.0, 1.0).has_value());
    EXPECT_TRUE(tr.interpolate(2.0, 10.0).has_value());
}

TEST(Trajectory, PushBackRejectsTimeGoingBackwards) {
    Trajectory tr;
    tr.push_back(1.0, CPose3D());
    EXPECT_THROW(tr.push_back(0.5, CPose3D()), std::invalid_argument);
}

TEST(Trajectory, PathLengthAndTransform) {
    Trajectory tr;
    tr.push_back(0, CPose3D(0, 0, 0, 0, 0, 0));
    tr.push_back(1, CPose3D(3, 0, 0, 0, 0, 0));
    tr.push_back(2, CPose3D(3, 4, 0, 0, 0, 0));
    EXPECT_DOUBLE_EQ(tr.pathLength(), 7.0);
    const auto moved = tr.transformed(CPose3D(1, 1, 0, M_PI / 2, 0, 0));
    EXPECT_NEAR(moved[1].pose.x(), 1.0, 1e-12);
    EXPECT_NEAR(moved[1].pose.y(), 4.0, 1e-12);
    EXPECT_DOUBLE_EQ(moved.pathLength(), 7.0);
}

}  // namespace
