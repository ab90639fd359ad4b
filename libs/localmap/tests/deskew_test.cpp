// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/deskew.h"

#include <gtest/gtest.h>

#include <functional>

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

/// A level sensor at p(t) with yaw(t) in a world of gravity (0, 0, -9.81); its IMU at the sensor
/// (the sensor frame), sampled at 200 Hz with each piece's middle value (the integrators hold a
/// sample over its piece).
struct PlanarMotion {
    std::function<Eigen::Vector3d(double)> p, a;  // position, acceleration (world)
    double yaw_rate = 0;
    Eigen::Matrix3d R(double t) const {
        return Eigen::AngleAxisd(yaw_rate * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    }
    std::vector<core::ImuSample> imu(double t_end) const {
        std::vector<core::ImuSample> out;
        for (double t = 0; t < t_end; t += 0.005) {
            core::ImuSample s;
            s.timestamp = t;
            const double tm = t + 0.0025;
            s.gyro = {0, 0, yaw_rate};
            s.accel = R(tm).transpose() * (a(tm) - Eigen::Vector3d(0, 0, -9.81));
            out.push_back(s);
        }
        return out;
    }
    /// The true motion from t0 to t1 (rotation, translation in the frame at t0).
    std::pair<Eigen::Matrix3d, Eigen::Vector3d> motion(double t0, double t1) const {
        return {R(t0).transpose() * R(t1), R(t0).transpose() * (p(t1) - p(t0))};
    }
};

Eigen::Vector3d imuPrior(const PlanarMotion& m, double t0, double t1, double t2) {
    const auto imu = m.imu(3.0);
    const auto [R_prev, t_prev] = m.motion(t0, t1);
    return imuTranslation(imu,
                          Eigen::Matrix3d::Identity(),
                          t0,
                          t1,
                          t2,
                          R_prev,
                          t_prev,
                          m.R(t1).transpose() * Eigen::Vector3d(0, 0, -9.81));
}

// A robot pulling away (0.8 m/s^2 forward, turning 30 deg/s): the accelerometer gives the
// frame's translation within a tenth of a millimetre, where the previous motion (the
// constant-velocity prior) is 8 mm short.
TEST(ImuTranslation, GivesTheSpeedUpTheConstantVelocityPriorMisses) {
    PlanarMotion m;
    m.yaw_rate = 30 * M_PI / 180;
    const double acc = 0.8;
    // speed v(t) = acc t along the heading yaw_rate t
    m.p = [&](double t) {
        // integral of acc s (cos w s, sin w s) ds
        const double w = m.yaw_rate;
        return Eigen::Vector3d(acc * (std::cos(w * t) + w * t * std::sin(w * t) - 1) / (w * w),
                               acc * (std::sin(w * t) - w * t * std::cos(w * t)) / (w * w),
                               0);
    };
    m.a = [&](double t) {
        const double w = m.yaw_rate, v = acc * t;
        const Eigen::Vector3d head(std::cos(w * t), std::sin(w * t), 0),
            left(-head.y(), head.x(), 0);
        return (acc * head + v * w * left).eval();  // along-track and centripetal
    };
    const auto truth = m.motion(1.1, 1.2).second;
    const auto cv = m.motion(1.0, 1.1).second;
    EXPECT_GT((cv - truth).norm(), 0.007);
    EXPECT_LT((imuPrior(m, 1.0, 1.1, 1.2) - truth).norm(), 1e-4);
    // uneven frame times
    EXPECT_LT((imuPrior(m, 1.0, 1.13, 1.21) - m.motion(1.13, 1.21).second).norm(), 1e-4);
}

// A constant twist (1 m/s on a circle at 60 deg/s): the previous motion again, the centripetal
// acceleration and the turned frame cancelling.
TEST(ImuTranslation, AConstantTwistRepeatsThePreviousMotion) {
    PlanarMotion m;
    m.yaw_rate = 60 * M_PI / 180;
    const double v = 1.0, r = v / m.yaw_rate;
    m.p = [&](double t) {
        return Eigen::Vector3d(r * std::sin(m.yaw_rate * t), r * (1 - std::cos(m.yaw_rate * t)), 0);
    };
    m.a = [&](double t) {
        const double w = m.yaw_rate;
        return Eigen::Vector3d(-r * w * w * std::sin(w * t), r * w * w * std::cos(w * t), 0);
    };
    const auto prev = m.motion(2.0, 2.1).second;
    EXPECT_LT((imuPrior(m, 2.0, 2.1, 2.2) - prev).norm(), 1e-4);
    EXPECT_LT((m.motion(2.1, 2.2).second - prev).norm(), 1e-12);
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
