// SPDX-License-Identifier: BSD-3-Clause
// Motion distortion of a turn: every point is re-expressed in the sensor frame at the turn's first
// firing, from its own time, the IMU rotation and the previous motion (paper Sec. III-A).
#pragma once

#include <coopmap/core/imu_sample.h>
#include <coopmap/core/lidar_frame.h>
#include <coopmap/localmap/lidar_features.h>

#include <Eigen/Geometry>
#include <span>
#include <vector>

namespace coopmap::localmap {

/// Rotation of the sensor from time ta to tb (R_a_b: maps vectors in the frame at tb to the
/// frame at ta), integrating the gyro (piecewise constant between samples). `R_sensor_imu`
/// rotates IMU-frame rates into the sensor frame. Samples must be sorted by time; outside their
/// span the nearest sample's rate is held.
[[nodiscard]] Eigen::Quaterniond integrateGyro(std::span<const core::ImuSample> imu,
                                               const Eigen::Matrix3d& R_sensor_imu,
                                               double ta,
                                               double tb);

/// The translation of the sensor from frame time t1 to t2 (in the sensor frame at t1) that the
/// accelerometer gives on top of the previous motion (beyond the paper): `t_prev` is the
/// previous frame's translation from t0 to t1 and `R_prev` its rotation (both in the frame at
/// t0); `g1` is gravity in the sensor frame at t1 [m/s^2]. With the sensor's acceleration a(t)
/// in the frame at t1 (the rotated specific force plus g1),
///   v(t1) = (R_prev^T t_prev + int_t0^t1 (t - t0) a dt) / (t1 - t0)
///   result = v(t1) (t2 - t1) + int_t1^t2 (t2 - t) a dt,
/// exact for any a(t) the samples hold (piecewise constant). A constant twist (a robot on a
/// circle at constant speed) gives the previous motion again, through the centripetal
/// acceleration; a robot speeding up gets the speed-up the constant-velocity prior misses. The
/// IMU is taken at the sensor's origin (no lever arm).
[[nodiscard]] Eigen::Vector3d imuTranslation(std::span<const core::ImuSample> imu,
                                             const Eigen::Matrix3d& R_sensor_imu,
                                             double t0,
                                             double t1,
                                             double t2,
                                             const Eigen::Matrix3d& R_prev,
                                             const Eigen::Vector3d& t_prev,
                                             const Eigen::Vector3d& g1);

/// The sensor motion within one turn, T_start_t for t in [0, duration]: rotation tabulated in
/// fine steps, translation linear in time.
class SweepMotion {
public:
    SweepMotion() = default;  ///< no motion
    /// Rotation from the gyro, translation `t_start_end` reached at `duration` (constant velocity).
    SweepMotion(std::span<const core::ImuSample> imu,
                const Eigen::Matrix3d& R_sensor_imu,
                double t0,
                double duration,
                const Eigen::Vector3d& t_start_end);
    /// Constant twist: rotation `R_start_end` and translation `t_start_end` over `duration`.
    SweepMotion(const Eigen::Quaterniond& R_start_end,
                const Eigen::Vector3d& t_start_end,
                double duration);

    /// The point p measured at time offset `dt`, in the frame at the turn's start.
    [[nodiscard]] Eigen::Vector3f apply(const Eigen::Vector3f& p, float dt) const {
        if (rot_.empty()) return p;
        const double k = std::clamp(dt * inv_step_, 0.0, static_cast<double>(rot_.size() - 1));
        const auto i = static_cast<std::size_t>(k + 0.5);
        return rot_[i] * p + vel_ * dt;
    }

private:
    std::vector<Eigen::Matrix3f> rot_;
    double inv_step_ = 0;
    Eigen::Vector3f vel_{0, 0, 0};
};

/// Every point of `cloud` re-expressed at the turn's start (times become 0).
[[nodiscard]] FeatureCloud deskew(const FeatureCloud& cloud, const SweepMotion& motion);
/// Same for a whole frame.
[[nodiscard]] core::LidarFrame deskew(const core::LidarFrame& frame, const SweepMotion& motion);

}  // namespace coopmap::localmap
