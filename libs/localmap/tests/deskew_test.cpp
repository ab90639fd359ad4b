// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/deskew.h"

#include <gtest/gtest.h>

#include "lidar_room_impl.h"

namespace coopmap::localmap {
namespace {
constexpr double kV = 1.3, kW = 1.0;  // [m/s], [rad/s]: top speed, 57 deg/s turn

double meanSurfaceError(const core::LidarFrame& f, const Eigen::Isometry3d& T_world_start) {
    double sum = 0;
    for (const auto& p : f.points)
        sum += test::surfaceDistance(T_world_start * Eigen::Vector3d(p.x, p.y, p.z));
    return sum / static_cast<double>(f.points.size());
}

TEST(IntegrateGyro, ConstantRateGivesItsAngle) {
    const auto imu = test::constantGyro(0.0, 1.0, 0.5);
    const Eigen::Quaterniond q = integrateGyro(imu, Eigen::Matrix3d::Identity(), 0.1013, 0.3013);
    EXPECT_NEAR(Eigen::AngleAxisd(q).angle(), 0.1, 1e-9);
    EXPECT_NEAR(Eigen::AngleAxisd(q).axis().z(), 1.0, 1e-9);
    EXPECT_TRUE(integrateGyro({}, Eigen::Matrix3d::Identity(), 0, 1)
                    .isApprox(Eigen::Quaterniond::Identity()));
}

TEST(IntegrateGyro, RotatesRatesIntoTheSensorFrame) {
    const auto imu = test::constantGyro(0.0, 1.0, 0.5);  // about the IMU's z
    const Eigen::Matrix3d R_sensor_imu =
        Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::AngleAxisd a(integrateGyro(imu, R_sensor_imu, 0.0, 0.2));
    EXPECT_NEAR(a.angle(), 0.1, 1e-9);
    EXPECT_NEAR(std::abs(a.axis().y()), 1.0, 1e-9);  // IMU z is sensor -y
}

TEST(Deskew, LowersTheDistortionOfAMovingTurningSensor) {
    const auto pose = [](double t) { return test::planarPose(t, 0.5, 0.3, 0.2, kV, kW); };
    const core::LidarFrame raw = test::castTurn(pose, 0.0);
    const Eigen::Isometry3d T0 = pose(0.0), T1 = pose(raw.duration());
    const Eigen::Vector3d t_start_end = (T0.inverse() * T1).translation();
    const auto imu = test::constantGyro(-0.1, 0.3, kW);
    const SweepMotion motion(imu, Eigen::Matrix3d::Identity(), 0.0, raw.duration(), t_start_end);

    const double off = meanSurfaceError(raw, T0);
    const double on = meanSurfaceError(deskew(raw, motion), T0);
    EXPECT_GT(off, 0.05);  // tens of cm at the far walls
    EXPECT_LT(on, 0.005);
    EXPECT_LT(on, 0.1 * off);

    // Without the IMU: the previous motion as a constant twist does as well on this motion.
    const Eigen::Quaterniond R_start_end((T0.inverse() * T1).linear());
    const double twist =
        meanSurfaceError(deskew(raw, SweepMotion(R_start_end, t_start_end, raw.duration())), T0);
    EXPECT_LT(twist, 0.005);
    // No motion: unchanged.
    EXPECT_NEAR(meanSurfaceError(deskew(raw, SweepMotion()), T0), off, 1e-9);
}

TEST(Deskew, FeatureCloudTimesBecomeZero) {
    FeatureCloud c;
    core::LidarPoint p;
    p.x = 1;
    p.time = 0.05f;
    c.add(p);
    const auto out =
        deskew(c, SweepMotion(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.1, 0, 0), 0.1));
    ASSERT_EQ(out.size(), 1u);
    EXPECT_NEAR(out.points[0].x(), 1.05, 1e-6);
    EXPECT_EQ(out.times[0], 0.0f);
}

}  // namespace
}  // namespace coopmap::localmap
