// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/lidar_odometry.h"

#include <gtest/gtest.h>

#include "lidar_room_impl.h"

namespace coopmap::localmap {
namespace {
using test::castTurn;
using test::planarPose;

core::LidarFrame staticTurn(double x, double y, double yaw, double sigma = 0.0) {
    return castTurn([=](double) { return planarPose(0, x, y, yaw, 0, 0); }, 0.0, sigma);
}

// The LM converges to the data from a perturbed prior (1.1 / 0.6 / 0.6 deg, 6 cm) when the prior
// is weak: here the no-IMU rotation prior of 1 deg a frame. The default, 0.2 deg, holds back a
// part of so large a one-frame offset (0.12 deg of the 0.57 deg in roll, measured).
TEST(EstimateMotion, IdentityOnTheSameFrame) {
    OdometryParams weak;
    weak.prior_sigma_rotation = 1 * M_PI / 180;
    const auto f = extractFeatures(staticTurn(0, 0, 0), weak);
    const auto m =
        estimateMotion(f, f, mrpt::poses::CPose3D(0.05, -0.03, 0.02, 0.02, 0.01, -0.01), weak);
    EXPECT_GT(m.plane_matches, 50);
    EXPECT_GT(m.edge_matches, 10);
    EXPECT_NEAR(m.T_prev_cur.x(), 0, 0.01);
    EXPECT_NEAR(m.T_prev_cur.y(), 0, 0.01);
    EXPECT_NEAR(m.T_prev_cur.z(), 0, 0.005);
    EXPECT_NEAR(m.T_prev_cur.yaw(), 0, 0.002);
    EXPECT_NEAR(m.T_prev_cur.pitch(), 0, 0.002);
    EXPECT_NEAR(m.T_prev_cur.roll(), 0, 0.002);
}

}  // namespace
}  // namespace coopmap::localmap
namespace coopmap::localmap {
namespace {
TEST(EstimateMotion, NoisyStaticPair) {
    const auto a = extractFeatures(
        test::castTurn([](double) { return test::planarPose(0, 0, 0, 0, 0, 0); }, 0.0, 0.03, 1),
        OdometryParams{});
    const auto b = extractFeatures(
        test::castTurn([](double) { return test::planarPose(0, 0, 0, 0, 0, 0); }, 0.0, 0.03, 2),
        OdometryParams{});
    const auto m = estimateMotion(a, b, mrpt::poses::CPose3D(), OdometryParams{});
    EXPECT_NEAR(m.T_prev_cur.norm(), 0, 0.03)
        << m.T_prev_cur << " pm " << m.plane_matches << " em " << m.edge_matches << " Fe "
        << b.sharp_edges.size() << " fe " << a.edges.size();
}
}  // namespace
}  // namespace coopmap::localmap
namespace coopmap::localmap {
namespace {
// Plane blocks on one ring arc are tilted by the beam elevation (range noise runs along the
// beams); a forward motion then reads as pitch (about 0.6 deg for 13 cm with a weak prior).
// Ground blocks over two rings do not.
TEST(EstimateMotion, ForwardStepGivesNoPitch) {
    const auto a = extractFeatures(
        test::castTurn([](double) { return test::planarPose(0, 0, 0, 0, 0, 0); }, 0.0, 0.03, 3),
        OdometryParams{});
    const auto b = extractFeatures(
        test::castTurn([](double) { return test::planarPose(0, 0.13, 0, 0, 0, 0); }, 0.0, 0.03, 4),
        OdometryParams{});
    ASSERT_EQ(b.flat_ground.rings.size(), b.flat_ground.size());
    double pitch = 0, roll = 0;
    const auto m =
        estimateMotion(a, b, mrpt::poses::CPose3D(0.13, 0, 0, 0, 0, 0), OdometryParams{});
    pitch = m.T_prev_cur.pitch();
    roll = m.T_prev_cur.roll();
    EXPECT_GT(m.plane_matches, 30);
    EXPECT_LT(std::abs(pitch), 0.05 * M_PI / 180) << m.T_prev_cur;
    EXPECT_LT(std::abs(roll), 0.05 * M_PI / 180) << m.T_prev_cur;
    EXPECT_NEAR(m.T_prev_cur.z(), 0, 0.005);
}
}  // namespace
}  // namespace coopmap::localmap
namespace coopmap::localmap {
namespace {
// Ground plane blocks take their neighbours by azimuth, not by distance: by distance, a query
// inside a ring (ahead of a forward step) picks the points whose range noise pulled them in and
// up, one outside it (behind) those pulled out and down; the front-up / back-down blocks read
// as pitch, +0.042 deg a step on average (measured over 20 pairs), which the map refinement then
// has to undo every few frames (a 0.1 m vertical drift over a 50 m run). Averaged over noise
// draws, no pitch may remain.
TEST(EstimateMotion, ForwardStepsGiveNoMeanPitch) {
    constexpr int kPairs = 12;
    double pitch = 0;
    for (unsigned s = 0; s < kPairs; ++s) {
        const auto a = extractFeatures(
            test::castTurn(
                [](double) { return test::planarPose(0, 0, 0, 0, 0, 0); }, 0.0, 0.03, 100 + 2 * s),
            OdometryParams{});
        const auto b = extractFeatures(
            test::castTurn([](double) { return test::planarPose(0, 0.13, 0, 0, 0, 0); },
                           0.0,
                           0.03,
                           101 + 2 * s),
            OdometryParams{});
        pitch += estimateMotion(a, b, mrpt::poses::CPose3D(0.13, 0, 0, 0, 0, 0), OdometryParams{})
                     .T_prev_cur.pitch();
    }
    pitch *= 180 / M_PI / kPairs;
    EXPECT_LT(std::abs(pitch), 0.015) << "mean pitch " << pitch << " deg";
}
}  // namespace
}  // namespace coopmap::localmap
namespace coopmap::localmap {
namespace {
// The refinement's tilt prior: with an IMU it is tight (map_prior_sigma_tilt, 0.05 deg) and the
// prior's pitch stays; without an IMU it is as loose as yaw's (0.5 deg), and a prior pitched
// by 1 deg comes back to the room's floor and walls (measured: 0.09 deg left; 0.52 deg held).
TEST(FeatureMap, WithoutAnImuTheRefinementCorrectsTheTilt) {
    const OdometryParams op;
    FeatureMap map{MappingParams{}};
    map.insert(extractFeatures(staticTurn(0, 0, 0, 0.01), op), mrpt::poses::CPose3D());
    const auto turn = extractFeatures(
        test::castTurn([](double) { return test::planarPose(0, 0, 0, 0, 0, 0); }, 0.0, 0.01, 2),
        op);
    const mrpt::poses::CPose3D prior(0, 0, 0, 0, 1.0 * M_PI / 180, 0);
    const auto free = map.refine(turn, prior, op, nullptr, nullptr, /*imu_aided=*/false);
    const auto held = map.refine(turn, prior, op, nullptr, nullptr, /*imu_aided=*/true);
    ASSERT_TRUE(free.ok);
    ASSERT_TRUE(held.ok);
    EXPECT_LT(std::abs(free.T_map_sensor.pitch()), 0.2 * M_PI / 180) << free.T_map_sensor;
    EXPECT_GT(std::abs(held.T_map_sensor.pitch()), 0.4 * M_PI / 180) << held.T_map_sensor;
}
}  // namespace
}  // namespace coopmap::localmap
