// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/local_map_3d.h"

#include <gtest/gtest.h>

#include "lidar_room_impl.h"

namespace coopmap::localmap {
namespace {
constexpr double kMoveAt = 0.5;       // [s] the sensor stands, then drives
constexpr double kV = 1.3, kW = 0.3;  // [m/s], [rad/s]
constexpr int kTurns = 20;

Eigen::Isometry3d truePose(double t) {
    return t < kMoveAt ? test::planarPose(0, -2, 0.3, 0.1, 0, 0)
                       : test::planarPose(t - kMoveAt, -2, 0.3, 0.1, kV, kW);
}

/// Mean position error of the moving frames of a run in the box room.
double meanMovingError(const OdometryParams& odometry) {
    LocalMapBuilder3D b(odometry, MappingParams{});
    auto imu = test::constantGyro(-0.1, kMoveAt - 0.005, 0.0);
    const auto moving = test::constantGyro(kMoveAt, kTurns * 0.1 + 0.2, kW);
    imu.insert(imu.end(), moving.begin(), moving.end());
    std::size_t next_imu = 0;
    const Eigen::Isometry3d T0 = truePose(0);
    double sum = 0;
    int n = 0;
    for (int k = 0; k < kTurns; ++k) {
        const double t = 0.1 * k;
        const core::LidarFrame f =
            test::castTurn([t](double dt) { return truePose(t + dt); }, t, 0.01, 10 + k);
        while (next_imu < imu.size() && imu[next_imu].timestamp <= t + f.duration())
            b.addImu(imu[next_imu++]);
        const auto& step = b.addFrame(f);
        if (t < kMoveAt + 0.3) continue;
        const Eigen::Vector3d truth = (T0.inverse() * truePose(t)).translation();
        const auto& T = step.T_map_sensor;
        sum += (Eigen::Vector3d(T.x(), T.y(), T.z()) - truth).norm();
        ++n;
    }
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
}  // namespace
}  // namespace coopmap::localmap
