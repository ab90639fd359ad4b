// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/local_map_2d.h"

#include <algorithm>

namespace coopmap::localmap {
using mrpt::poses::CPose3D;

LocalMapBuilder2D::LocalMapBuilder2D(const ScanOdometry2DParams& odometry,
                                     const MappingParams& mapping)
    : mapping_(mapping),
      odometry_params_(odometry),
      odometry_(odometry),
      jitter_rng_(static_cast<std::mt19937::result_type>(odometry.jitter_seed)) {}

void LocalMapBuilder2D::addOdometry(const core::OdometrySample& odo) {
    prev_odo_ = last_odo_;
    last_odo_ = odo;
    const auto& p = odometry_params_;
    if (p.jitter_xy <= 0 && p.jitter_yaw <= 0) return;
    std::normal_distribution<double> n01(0.0, 1.0);
    const auto& T = odo.T_odom_robot;
    const double dx = p.jitter_xy * n01(jitter_rng_), dy = p.jitter_xy * n01(jitter_rng_);
    const double dphi = p.jitter_yaw * n01(jitter_rng_);
    last_odo_->T_odom_robot = mrpt::poses::CPose2D(T.x() + dx, T.y() + dy, T.phi() + dphi);
}

const ScanOdometry2DStep& LocalMapBuilder2D::addScan(const core::ScanFrame& scan) {
    std::optional<mrpt::poses::CPose2D> odo;
    if (last_odo_ && last_odo_->timestamp <= scan.timestamp + 1e-6) {
        odo = last_odo_->T_odom_robot;
        // Constant velocity from the last two readings up to the scan's time (at most twice
        // their interval ahead).
        if (odometry_params_.odometry_extrapolate && prev_odo_) {
            const double dt = last_odo_->timestamp - prev_odo_->timestamp;
            if (dt > 1e-6) {
                const double f = std::clamp((scan.timestamp - last_odo_->timestamp) / dt, 0.0, 2.0);
                const auto inc = last_odo_->T_odom_robot - prev_odo_->T_odom_robot;
                *odo = *odo + mrpt::poses::CPose2D(f * inc.x(), f * inc.y(), f * inc.phi());
            }
        }
    }
    last_step_ = odometry_.process(scan, odo);
    if (frames_ > 0 && !last_step_.icp_used) ++prior_only_;
    // The odometry works in the first robot pose's frame; re-express so that the first *sensor*
    // pose is the origin: T_map_sensor = T_sensor0_robot0 (+) T_robot0_robot (+) T_robot_sensor.
    if (!T_sensor0_robot_) T_sensor0_robot_ = -scan.T_robot_sensor;
    const CPose3D T_map_sensor =
        *T_sensor0_robot_ + CPose3D(last_step_.T_map_robot) + scan.T_robot_sensor;
    trajectory_.push_back(scan.timestamp, T_map_sensor);
    if (frames_ % static_cast<std::size_t>(mapping_.keyframe_every) == 0) {
        core::Keyframe k;
        k.index = static_cast<int>(keyframes_.size());
        k.frame_index = static_cast<int>(frames_);
        k.timestamp = scan.timestamp;
        k.T_map_sensor = T_map_sensor;
        k.data = scan;
        keyframes_.push_back(std::move(k));
    }
    ++frames_;
    return last_step_;
}

}  // namespace coopmap::localmap
