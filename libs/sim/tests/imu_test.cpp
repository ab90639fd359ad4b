// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/sim/imu.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace coopmap::sim {
namespace {

RobotRoute loopRoute() {
    RobotRoute r{.name = "r"};  // (assigning a literal trips GCC 12's -Wrestrict false positive)
    r.waypoints = {{0, 0}, {6, 0}, {6, 4}, {0, 4}, {0, 1}};
    return r;
}

/// Integrates the gyro on SO(3) from the true start attitude; returns the worst yaw error.
double worstYawError(const RobotMotion& m,
                     const std::vector<core::ImuSample>& imu,
                     const mrpt::poses::CPose3D& T_ri) {
    Eigen::Matrix3d R = (m.T_world_robot(0) + T_ri).getRotationMatrix().asEigen();
    double worst = 0;
    for (std::size_t k = 0; k + 1 < imu.size(); ++k) {
        const double dt = imu[k + 1].timestamp - imu[k].timestamp;
        const Eigen::Vector3d w = 0.5 * (imu[k].gyro + imu[k + 1].gyro);
        R = R * Eigen::AngleAxisd(w.norm() * dt,
                                  w.norm() > 0 ? w.normalized() : Eigen::Vector3d::UnitZ())
                    .toRotationMatrix();
        const double t = imu[k + 1].timestamp - imu[0].timestamp;
        const Eigen::Matrix3d Rt = (m.T_world_robot(t) + T_ri).getRotationMatrix().asEigen();
        const double yaw_est = std::atan2(R(1, 0), R(0, 0)),
                     yaw_true = std::atan2(Rt(1, 0), Rt(0, 0));
        worst = std::max(worst, std::abs(std::remainder(yaw_est - yaw_true, 2 * M_PI)));
    }
    return worst;
}

TEST(SimulateImu, GyroIntegratesToTheTrueYaw_NoiseFree) {
    const RobotMotion m(loopRoute(), MotionParams{}, 0.0, 3);
    ImuModelParams p;
    p.gyro_noise = p.accel_noise = p.gyro_bias_walk = p.accel_bias_walk = 0;
    p.gyro_bias_init = p.accel_bias_init = 0;
    const mrpt::poses::CPose3D T_ri(0, 0, 0.85, 0, 0, 0);
    std::mt19937_64 rng(1);
    const auto imu = simulateImu(m, T_ri, p, 1000.0, rng);
    ASSERT_NEAR(static_cast<double>(imu.size()), m.duration() * 200, 2);
    EXPECT_LT(worstYawError(m, imu, T_ri),
              2e-3);  // 270 deg of turning, no noise: integration error only
    // Standing still at the start: the accelerometer reads +g up, the gyro zero.
    EXPECT_NEAR(imu[10].accel.norm(), kGravity, 1e-6);
    EXPECT_NEAR(imu[10].gyro.norm(), 0, 1e-9);
}

class SimulateImuNoise : public testing::TestWithParam<double> {};

TEST_P(SimulateImuNoise, GyroIntegratesToTheTrueYawWithinTheNoise) {
    const double scale = GetParam();
    const RobotMotion m(loopRoute(), MotionParams{}, 0.0, 3);
    ImuModelParams p;
    p.gyro_noise *= scale;
    p.gyro_bias_walk *= scale;
    p.gyro_bias_init *= scale;
    const mrpt::poses::CPose3D T_ri(0, 0, 0.85, 0, 0, 0);
    const double T = m.duration(), dt = 1 / p.rate;
    // 4 sigma of the yaw error: white noise (random walk of angle), turn-on bias, bias walk.
    const double bound = 4 * (p.gyro_noise * std::sqrt(T * dt) + p.gyro_bias_init * T +
                              p.gyro_bias_walk * std::pow(T, 1.5) / std::sqrt(3.0)) +
                         2e-3;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        std::mt19937_64 rng(seed);
        const auto imu = simulateImu(m, T_ri, p, 0.0, rng);
        const double err = worstYawError(m, imu, T_ri);
        EXPECT_LT(err, bound) << "seed " << seed;
        if (scale >= 1) {
            EXPECT_GT(err, 1e-4) << "noise must show";
        }
    }
}
INSTANTIATE_TEST_SUITE_P(Scales, SimulateImuNoise, testing::Values(0.5, 1.0, 3.0));

TEST(SimulateImu, AccelerometerSeesForwardAcceleration) {
    const RobotMotion m(loopRoute(), MotionParams{}, 0.0, 3);
    // Shortly after moving off, the base accelerates forward at max_accel.
    const double t = MotionParams{}.still_time + 0.5;
    const ImuTruth truth = imuTruth(m, Eigen::Isometry3d::Identity(), t);
    EXPECT_NEAR(truth.accel.x(), MotionParams{}.max_accel, 0.05);
    EXPECT_NEAR(truth.accel.z(), kGravity, 0.05);
}

TEST(ToObservation, FillsAccelerationsAndRates) {
    core::ImuSample s;
    s.timestamp = 1.7e9 + 0.25;
    s.gyro = {0.1, 0.2, 0.3};
    s.accel = {1, 2, 9.8};
    const auto obs = toObservation(s, "IMU");
    EXPECT_EQ(obs->sensorLabel, "IMU");
    EXPECT_DOUBLE_EQ(obs->get(mrpt::obs::IMU_WZ), 0.3);
    EXPECT_DOUBLE_EQ(obs->get(mrpt::obs::IMU_Z_ACC), 9.8);
    EXPECT_NEAR(mrpt::Clock::toDouble(obs->timestamp), s.timestamp, 1e-6);
}

}  // namespace
}  // namespace coopmap::sim
