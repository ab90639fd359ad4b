// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/local_map_3d.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <variant>
#include <vector>

#include "lidar_room_impl.h"

namespace coopmap::localmap {
namespace {
constexpr double kMoveAt = 0.5;       // [s] the sensor stands, then drives
constexpr double kV = 1.3, kW = 0.3;  // [m/s], [rad/s]
constexpr int kTurns = 20;

Eigen::Isometry3d truePose(double t, double w = kW) {
    return t < kMoveAt ? test::planarPose(0, -2, 0.3, 0.1, 0, 0)
                       : test::planarPose(t - kMoveAt, -2, 0.3, 0.1, kV, w);
}

/// Drives the builder through kTurns turns of the box room: standing until kMoveAt, then at kV
/// with yaw rate w, ideal gyro samples up to each turn's last firing, range noise sigma; `each`
/// sees every turn's time and step.
template <class Each>
void driveBoxRoom(LocalMapBuilder3D& b, double w, double sigma, const Each& each) {
    auto imu = test::constantGyro(-0.1, kMoveAt - 0.005, 0.0);
    const auto moving = test::constantGyro(kMoveAt, kTurns * 0.1 + 0.2, w);
    imu.insert(imu.end(), moving.begin(), moving.end());
    std::size_t next_imu = 0;
    for (int k = 0; k < kTurns; ++k) {
        const double t = 0.1 * k;
        const core::LidarFrame f =
            test::castTurn([t, w](double dt) { return truePose(t + dt, w); }, t, sigma, 10 + k);
        while (next_imu < imu.size() && imu[next_imu].timestamp <= t + f.duration())
            b.addImu(imu[next_imu++]);
        each(t, b.addFrame(f));
    }
}

/// Mean position error of the moving frames of a run in the box room.
double meanMovingError(const OdometryParams& odometry) {
    LocalMapBuilder3D b(odometry, MappingParams{});
    const Eigen::Isometry3d T0 = truePose(0);
    double sum = 0;
    int n = 0;
    driveBoxRoom(b, kW, 0.01, [&](double t, const LidarOdometryStep& step) {
        if (t < kMoveAt + 0.3) return;
        const Eigen::Vector3d truth = (T0.inverse() * truePose(t)).translation();
        const auto& T = step.T_map_sensor;
        sum += (Eigen::Vector3d(T.x(), T.y(), T.z()) - truth).norm();
        ++n;
    });
    return sum / n;
}

// Without the translation deskew a moving turn is matched where the sensor was half a sweep
// later (~6 cm at 1.3 m/s); the map-pose velocity removes most of that.
TEST(LocalMapBuilder3D, TranslationDeskewRemovesTheHalfSweepLag) {
    OdometryParams off;
    off.deskew_translation = false;
    OdometryParams on;
    on.deskew_translation = true;
    on.deskew_velocity_window = 5;
    const double e_off = meanMovingError(off), e_on = meanMovingError(on);
    EXPECT_GT(e_off, 0.04);        // measured 5.3 cm
    EXPECT_LT(e_on, 0.5 * e_off);  // measured 2.3 cm
}

// The sweep's translation is the map poses' recent velocity as a constant twist: the chord of
// the window in the rotation halfway through it. Rotated into the current frame's rotation, it
// lagged the turn by half the window, a sideways deskew error that grows with the yaw rate. The
// deskewed turns (a keyframe every frame) placed at the true pose of their start must lie on the
// room's surfaces.
double meanDeskewedSurfaceDistance(double w) {
    OdometryParams odometry;
    odometry.deskew_translation = true;
    odometry.deskew_velocity_window = 5;
    MappingParams mapping;
    mapping.keyframe_every = 1;
    LocalMapBuilder3D b(odometry, mapping);
    driveBoxRoom(b, w, 0.0, [](double, const LidarOdometryStep&) {});
    double sum = 0;
    int n = 0;
    for (const auto& kf : b.keyframes()) {
        if (kf.timestamp < kMoveAt + 0.6) continue;  // a full velocity window of moving frames
        const Eigen::Isometry3d T = truePose(kf.timestamp, w);
        for (const auto& p : std::get<core::LidarFrame>(kf.data).points) {
            sum += test::surfaceDistance(T * Eigen::Vector3d(p.x, p.y, p.z));
            ++n;
        }
    }
    return sum / n;
}
TEST(LocalMapBuilder3D, TranslationDeskewFollowsATurn) {
    const double straight = meanDeskewedSurfaceDistance(0.0),
                 turning = meanDeskewedSurfaceDistance(1.0);
    // Measured: 1.3 mm straight; at 1 rad/s 2.6 mm, 12.8 mm with the velocity in the current
    // rotation (8.8 mm at 0.6 rad/s).
    EXPECT_LT(straight, 0.002);
    EXPECT_LT(turning, 0.005);
}

/// Position errors of a run in the box room that drives at kV for 1.5 s and then stands, with
/// frame-to-frame matching that has no sharp edges (F_e) to measure t_x, t_y, yaw: what a plain
/// corridor does to the motion along it (the simulated lab's robot 2 stood with 6-9 edge
/// matches a frame, under the 10 the step needs). Only the map refinement (every mapping_every
/// frames, on the f_e edges and planes) measures where the sensor is. Mean error of the frames
/// while driving (after the first second) and of the frames from 0.3 s after the stop.
std::pair<double, double> blindOdometryErrors(OdometryParams odometry) {
    odometry.sharp_edges_per_sector = 0;
    constexpr double kStart = 0.3, kStop = 1.8;
    const auto pose = [&](double t) {
        const double s = std::clamp(t, kStart, kStop) - kStart;
        return test::planarPose(s, -2, 0.3, 0.1, kV, 0);
    };
    LocalMapBuilder3D b(odometry, MappingParams{});
    const auto imu = test::constantGyro(-0.1, 3.3, 0.0);
    std::size_t next_imu = 0;
    const Eigen::Isometry3d T0 = pose(0);
    double moving_sum = 0;
    int moving_n = 0;
    double standing_sum = 0;
    int standing_n = 0;
    for (int k = 0; k < 32; ++k) {
        const double t = 0.1 * k;
        const core::LidarFrame f = test::castTurn(
            [&](double dt) { return pose(t + dt); }, t, 0.01, 200 + static_cast<unsigned>(k));
        while (next_imu < imu.size() && imu[next_imu].timestamp <= t + f.duration())
            b.addImu(imu[next_imu++]);
        const auto& T = b.addFrame(f).T_map_sensor;
        const Eigen::Vector3d truth = (T0.inverse() * pose(t)).translation();
        if (t > kStart + 1.0 && t < kStop) {
            moving_sum += (Eigen::Vector3d(T.x(), T.y(), T.z()) - truth).norm();
            ++moving_n;
        }
        if (t > kStop + 0.25) {
            standing_sum += (Eigen::Vector3d(T.x(), T.y(), T.z()) - truth).norm();
            ++standing_n;
        }
    }
    return {moving_sum / moving_n, standing_sum / standing_n};
}

// The next frame's prior takes its translation from the map poses (prior_from_map): with the
// frame-to-frame motion alone, a frame that cannot measure translation repeats its prior, so the
// odometry never learns the speed (and a robot that stops keeps it: the simulated lab's robot 2,
// stopped in a corridor, moved 8.5 cm a frame between refinements, a 17 cm sawtooth).
TEST(LocalMapBuilder3D, TheMotionPriorFollowsTheMapWhereFramesCannotSeeTranslation) {
    // check_motion_against_map is a second cure of the same lag (it refines the frames that
    // fall behind the map's velocity: 0.83 cm driving with prior_from_map off), so it is off
    // here to see the prior's own effect.
    OdometryParams on;
    on.check_motion_against_map = false;
    OdometryParams off = on;
    off.prior_from_map = false;
    const auto [moving_off, standing_off] = blindOdometryErrors(off);
    const auto [moving_on, standing_on] = blindOdometryErrors(on);
    // Measured: driving 15.2 cm off, 0.9 cm on. Standing 1.5 cm off, 2.4 cm on: the refinement
    // corrects only part of the way at once, and that lag becomes velocity for a few frames.
    EXPECT_GT(moving_off, 0.08);  // a frame behind the refinements: about kV x 0.1 s
    EXPECT_LT(moving_on, 0.2 * moving_off);
    EXPECT_LT(standing_on, 0.05) << "off: " << standing_off;
}
}  // namespace
}  // namespace coopmap::localmap
namespace coopmap::localmap {
namespace {
// A capture's first turn is often partial (the real einride pcap's: 60 % of a revolution). It
// is skipped, counted, and the next full turn starts the map; full turns are all kept.
TEST(LocalMapBuilder3D, APartialTurnIsSkipped) {
    const auto still = [](double) { return test::planarPose(0, -2, 0.3, 0.1, 0, 0); };
    core::LidarFrame partial = test::castTurn(still, 0.0, 0.01, 1);
    std::erase_if(partial.points, [](const core::LidarPoint& p) {  // keep 216 of 360 deg
        return std::atan2(p.y, p.x) > 0.6 * M_PI || std::atan2(p.y, p.x) < -0.6 * M_PI;
    });
    EXPECT_GT(extractFeatures(partial, OdometryParams{}).azimuth_gap, 140 * M_PI / 180);
    EXPECT_LT(extractFeatures(test::castTurn(still, 0.0), OdometryParams{}).azimuth_gap,
              1 * M_PI / 180);

    LocalMapBuilder3D b(OdometryParams{}, MappingParams{});
    EXPECT_TRUE(b.addFrame(partial).partial);
    for (int k = 1; k <= 3; ++k)
        EXPECT_FALSE(b.addFrame(test::castTurn(still, 0.1 * k, 0.01, 1 + k)).partial);
    EXPECT_EQ(b.partialTurns(), 1u);
    EXPECT_EQ(b.frames(), 3u);
    ASSERT_EQ(b.trajectory().size(), 3u);
    EXPECT_NEAR(b.trajectory()[0].t, 0.1, 1e-9);  // the map starts there

    OdometryParams keep_all;
    keep_all.max_azimuth_gap = 2 * M_PI;
    LocalMapBuilder3D all(keep_all, MappingParams{});
    EXPECT_FALSE(all.addFrame(partial).partial);
    EXPECT_EQ(all.frames(), 1u);
}
}  // namespace
}  // namespace coopmap::localmap
