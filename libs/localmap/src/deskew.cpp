// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/deskew.h"

#include <algorithm>
#include <type_traits>

namespace coopmap::localmap {
namespace {
constexpr double kTableStep = 0.5e-3;  // [s] rotation table step: < 0.3 mrad error at 60 deg/s

Eigen::Quaterniond expRotation(const Eigen::Vector3d& w) {
    const double a = w.norm();
    if (a < 1e-12) return Eigen::Quaterniond::Identity();
    return Eigen::Quaterniond(Eigen::AngleAxisd(a, w / a));
}

struct NoCallback {};  ///< forEachPiece for the rotation alone

/// Steps through the samples from ta to tb, each held over its piece [t_k, t_k+1) (the
/// nearest one's outside their span): calls f(t_mid, dt, R_a_mid, specific force in the sensor
/// frame) per piece (unless f is NoCallback), R_a_mid the rotation at the piece's middle;
/// returns R_a_b (maps vectors in
/// the frame at tb to the frame at ta).
template <class F>
Eigen::Quaterniond forEachPiece(std::span<const core::ImuSample> imu,
                                const Eigen::Matrix3d& R_sensor_imu,
                                double ta,
                                double tb,
                                F&& f) {
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    if (imu.empty() || tb <= ta) return q;
    // first sample whose interval [t_k, t_{k+1}) contains ta
    auto it = std::upper_bound(imu.begin(), imu.end(), ta, [](double t, const core::ImuSample& s) {
        return t < s.timestamp;
    });
    std::size_t k = it == imu.begin() ? 0 : static_cast<std::size_t>(it - imu.begin() - 1);
    double t = ta;
    while (t < tb) {
        const double t_next =
            k + 1 < imu.size() ? std::min(tb, std::max(t, imu[k + 1].timestamp)) : tb;
        const Eigen::Vector3d w = R_sensor_imu * imu[k].gyro;
        if constexpr (!std::is_same_v<std::decay_t<F>, NoCallback>) {
            const double dt = t_next - t;
            const Eigen::Quaterniond q_mid = q * expRotation(w * (0.5 * dt));
            f(t + 0.5 * dt, dt, q_mid.toRotationMatrix(), (R_sensor_imu * imu[k].accel).eval());
        }
        q = q * expRotation(w * (t_next - t));
        t = t_next;
        if (k + 1 < imu.size()) ++k;
    }
    return q.normalized();
}
}  // namespace

Eigen::Quaterniond integrateGyro(std::span<const core::ImuSample> imu,
                                 const Eigen::Matrix3d& R_sensor_imu,
                                 double ta,
                                 double tb) {
    return forEachPiece(imu, R_sensor_imu, ta, tb, NoCallback{});
}

Eigen::Vector3d imuTranslation(std::span<const core::ImuSample> imu,
                               const Eigen::Matrix3d& R_sensor_imu,
                               double t0,
                               double t1,
                               double t2,
                               const Eigen::Matrix3d& R_prev,
                               const Eigen::Vector3d& t_prev,
                               const Eigen::Vector3d& g1) {
    if (!(t1 > t0) || !(t2 > t1)) return t_prev;
    // int_t0^t1 (t - t0) R_1_t f(t) dt, first in the frame at t0 (R_0_t), then turned to t1
    Eigen::Vector3d back = Eigen::Vector3d::Zero();
    const Eigen::Quaterniond q01 = forEachPiece(
        imu, R_sensor_imu, t0, t1, [&](double t, double dt, const auto& R_0t, const auto& f) {
            back += (t - t0) * dt * (R_0t * f);
        });
    const Eigen::Matrix3d R_10 = q01.toRotationMatrix().transpose();
    back = R_10 * back + 0.5 * (t1 - t0) * (t1 - t0) * g1;
    Eigen::Vector3d fwd = Eigen::Vector3d::Zero();
    forEachPiece(
        imu, R_sensor_imu, t1, t2, [&](double t, double dt, const auto& R_1t, const auto& f) {
            fwd += (t2 - t) * dt * (R_1t * f);
        });
    fwd += 0.5 * (t2 - t1) * (t2 - t1) * g1;
    const Eigen::Vector3d v1 = (R_prev.transpose() * t_prev + back) / (t1 - t0);
    return v1 * (t2 - t1) + fwd;
}

SweepMotion::SweepMotion(std::span<const core::ImuSample> imu,
                         const Eigen::Matrix3d& R_sensor_imu,
                         double t0,
                         double duration,
                         const Eigen::Vector3d& t_start_end) {
    const int n = std::max(2, static_cast<int>(std::ceil(duration / kTableStep)) + 1);
    const double step = duration > 0 ? duration / (n - 1) : kTableStep;
    inv_step_ = 1.0 / step;
    rot_.reserve(static_cast<std::size_t>(n));
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    rot_.push_back(Eigen::Matrix3f::Identity());
    for (int i = 1; i < n; ++i) {
        q = q * integrateGyro(imu, R_sensor_imu, t0 + (i - 1) * step, t0 + i * step);
        rot_.push_back(q.normalized().toRotationMatrix().cast<float>());
    }
    vel_ = duration > 0 ? Eigen::Vector3f((t_start_end / duration).cast<float>())
                        : Eigen::Vector3f::Zero();
}

SweepMotion::SweepMotion(const Eigen::Quaterniond& R_start_end,
                         const Eigen::Vector3d& t_start_end,
                         double duration) {
    const int n = std::max(2, static_cast<int>(std::ceil(duration / kTableStep)) + 1);
    const double step = duration > 0 ? duration / (n - 1) : kTableStep;
    inv_step_ = 1.0 / step;
    const Eigen::AngleAxisd aa(R_start_end);
    for (int i = 0; i < n; ++i) {
        const double f = static_cast<double>(i) / (n - 1);
        rot_.push_back(
            Eigen::AngleAxisd(aa.angle() * f, aa.axis()).toRotationMatrix().cast<float>());
    }
    vel_ = duration > 0 ? Eigen::Vector3f((t_start_end / duration).cast<float>())
                        : Eigen::Vector3f::Zero();
}

FeatureCloud deskew(const FeatureCloud& cloud, const SweepMotion& motion) {
    FeatureCloud out;
    out.points.resize(cloud.size());
    out.times.assign(cloud.size(), 0.0f);
    out.rings = cloud.rings;
    for (std::size_t i = 0; i < cloud.size(); ++i)
        out.points[i] = motion.apply(cloud.points[i], cloud.times[i]);
    return out;
}

core::LidarFrame deskew(const core::LidarFrame& frame, const SweepMotion& motion) {
    core::LidarFrame out = frame;
    for (auto& p : out.points) {
        const Eigen::Vector3f q = motion.apply(Eigen::Vector3f(p.x, p.y, p.z), p.time);
        p.x = q.x();
        p.y = q.y();
        p.z = q.z();
    }
    return out;
}

}  // namespace coopmap::localmap
