// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/sim/motion.h>
#include <gtest/gtest.h>

namespace coopmap::sim {
namespace {

RobotRoute lRoute() {
    RobotRoute r{.name = "r"};  // (assigning a literal trips GCC 12's -Wrestrict false positive)
    r.waypoints = {{0, 0}, {8, 0}, {8, 6}, {2, 6}};
    return r;
}

TEST(RobotMotion, RespectsSpeedAccelerationAndTurnLimits) {
    const MotionParams p;
    const RobotMotion m(lRoute(), p, 0.0, 1);
    const auto& s = m.samples();
    ASSERT_GT(s.size(), 100u);
    EXPECT_LE(m.topSpeed(), p.max_speed + 1e-9);
    EXPECT_GT(m.topSpeed(), 0.9 * p.max_speed);  // the legs are long enough to reach top speed
    for (std::size_t i = 1; i < s.size(); ++i) {
        const double dt = s[i].t - s[i - 1].t;
        ASSERT_LE((s[i].v - s[i - 1].v) / dt, p.max_accel + 1e-6) << i;
        ASSERT_GE((s[i].v - s[i - 1].v) / dt, -p.max_decel - 1e-6) << i;
        ASSERT_LE(std::abs(s[i].w), p.max_yaw_rate + 1e-9) << i;
        ASSERT_LE(std::abs(s[i].w - s[i - 1].w) / dt, p.max_yaw_accel + 1e-6) << i;
        ASSERT_GE(s[i].v, -1e-12);
    }
    // Standing still at the start, stopped at the goal.
    EXPECT_DOUBLE_EQ(m.state(0.5 * p.still_time).s, 0.0);
    const MotionState end = m.state(m.duration());
    EXPECT_LT((Eigen::Vector2d(end.x, end.y) - Eigen::Vector2d(2, 6)).norm(), 0.15);
    EXPECT_NEAR(end.v, 0, 1e-9);
    // About the route's length (corners are cut a little), turning left twice (+180 deg).
    EXPECT_NEAR(m.distance(), 20.0, 1.0);
    EXPECT_NEAR(end.yaw, M_PI, 0.1);
    // Stays near the route: the corner at (8, 0) is cut by less than the lookahead.
    double worst = 0;
    for (const auto& st : s) {
        const double d = std::min({std::abs(st.y) + (st.x > 8 ? st.x - 8 : 0),
                                   std::abs(st.x - 8) + (st.y > 6 ? st.y - 6 : 0),
                                   std::abs(st.y - 6) + (st.x < 2 ? 2 - st.x : 0)});
        worst = std::max(worst, d);
    }
    EXPECT_LT(worst, p.lookahead);
}

// A route that passes through its own goal on the way (a loop back to a point of its first leg)
// runs to its last waypoint: it stopped at the pass before.
TEST(RobotMotion, PassingTheGoalEarlyDoesNotEndTheRun) {
    RobotRoute r{.name = "loop"};
    r.waypoints = {{0, 0}, {8, 0}, {8, 6}, {2, 6}, {2, 0.2}, {3, 0}};
    const RobotMotion m(r, MotionParams{}, 0.0, 1);
    const MotionState end = m.state(m.duration());
    EXPECT_LT((Eigen::Vector2d(end.x, end.y) - Eigen::Vector2d(3, 0)).norm(), 0.15);
    EXPECT_GT(m.distance(), 25.0);  // 8 + 6 + 6 + 5.8 + 1.0 minus the corners cut
}

TEST(RobotMotion, FloorBumpsGiveSmallRollAndPitch) {
    MotionParams p;
    const RobotMotion bumpy(lRoute(), p, 0.0, 1);
    p.bump_roll = p.bump_pitch = 0;
    const RobotMotion flat(lRoute(), p, 0.0, 1);
    double max_roll = 0, max_pitch_flat = 0;
    for (double t = 0; t < bumpy.duration(); t += 0.1) {
        max_roll = std::max(max_roll, std::abs(bumpy.T_world_robot(t).roll()));
        max_pitch_flat = std::max(max_pitch_flat, std::abs(flat.T_world_robot(t).pitch()));
    }
    EXPECT_GT(max_roll, 0.2 * M_PI / 180);
    EXPECT_LE(max_roll, 0.5 * M_PI / 180 + 1e-9);
    EXPECT_EQ(max_pitch_flat, 0.0);
    // The Eigen pose equals MRPT's.
    const double t = 7.3;
    // Keep the matrix alive: asEigen() is a view of it (ASan caught a view of a temporary here).
    const auto m = bumpy.T_world_robot(t).getHomogeneousMatrixVal<mrpt::math::CMatrixDouble44>();
    EXPECT_LT((m.asEigen() - bumpy.isoWorldRobot(t).matrix()).norm(), 1e-12);
}

TEST(RobotMotion, DeterministicForASeedAndThrowsOnAnImpossibleRoute) {
    const RobotMotion a(lRoute(), MotionParams{}, 0.0, 5), b(lRoute(), MotionParams{}, 0.0, 5);
    EXPECT_EQ(a.T_world_robot(9.0).asString(), b.T_world_robot(9.0).asString());
    RobotRoute one = lRoute();
    one.waypoints.resize(1);
    EXPECT_THROW(RobotMotion(one, MotionParams{}, 0.0, 1), std::runtime_error);
}

TEST(SampleTrajectory, SensorPoseAtEveryPeriod) {
    const RobotMotion m(lRoute(), MotionParams{}, 0.0, 1);
    const mrpt::poses::CPose3D T_robot_sensor(0, 0, 0.85, 0, 0, 0);
    const auto traj = sampleTrajectory(m, T_robot_sensor, 100.0, 0.1);
    ASSERT_GT(traj.size(), 10u);
    EXPECT_DOUBLE_EQ(traj[0].t, 100.0);
    EXPECT_NEAR(traj[1].t - traj[0].t, 0.1, 1e-12);
    EXPECT_NEAR(traj[0].pose.z(), 0.85, 0.01);
}

}  // namespace
}  // namespace coopmap::sim
