// SPDX-License-Identifier: BSD-3-Clause
// Inertial and wheel-odometry samples.
#pragma once

#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>

#include <Eigen/Core>
#include <optional>

namespace coopmap::core {

/// One IMU reading in the IMU frame (`T_robot_imu` places it on the robot).
struct ImuSample {
    double timestamp = 0;            ///< [s] UNIX time
    Eigen::Vector3d gyro{0, 0, 0};   ///< [rad/s] angular velocity
    Eigen::Vector3d accel{0, 0, 0};  ///< [m/s^2] specific force (includes +g on z when level)
    std::optional<Eigen::Vector4d> orientation;  ///< quaternion (x, y, z, w) if the IMU fuses one
    mrpt::poses::CPose3D T_robot_imu;            ///< IMU pose on the robot
};

/// One wheel-odometry reading: the robot pose in the odometry frame.
struct OdometrySample {
    double timestamp = 0;  ///< [s] UNIX time
    mrpt::poses::CPose2D T_odom_robot;
};

}  // namespace coopmap::core
