// SPDX-License-Identifier: BSD-3-Clause
// IMU model (LPMS-IG1-like): gyro and accelerometer with gravity, white noise, bias random walk.
#pragma once

#include <coopmap/core/imu_sample.h>
#include <coopmap/sim/motion.h>
#include <coopmap/sim/params.h>
#include <mrpt/obs/CObservationIMU.h>

#include <random>
#include <string>
#include <vector>

namespace coopmap::sim {

inline constexpr double kGravity = 9.80665;  ///< [m/s^2]

/// Noise-free angular velocity [rad/s] and specific force [m/s^2] of the frame `T_robot_imu` at
/// time t, in that frame (finite differences of the planned motion).
struct ImuTruth {
    Eigen::Vector3d gyro{0, 0, 0};
    Eigen::Vector3d accel{0, 0, 0};
};
[[nodiscard]] ImuTruth imuTruth(const RobotMotion& m,
                                const Eigen::Isometry3d& T_robot_imu,
                                double t);

/// The IMU readings over the whole run at `params.rate`, timestamps t0 + k / rate.
[[nodiscard]] std::vector<core::ImuSample> simulateImu(const RobotMotion& m,
                                                       const mrpt::poses::CPose3D& T_robot_imu,
                                                       const ImuModelParams& params,
                                                       double t0,
                                                       std::mt19937_64& rng);

/// An MRPT observation of one reading (accelerations and angular velocities set).
[[nodiscard]] mrpt::obs::CObservationIMU::Ptr toObservation(const core::ImuSample& s,
                                                            const std::string& label);

}  // namespace coopmap::sim
