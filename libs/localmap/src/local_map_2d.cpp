// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/local_map_2d.h"

#include <algorithm>
#include <cmath>

namespace coopmap::localmap {
using mrpt::poses::CPose3D;

LocalMapBuilder2D::LocalMapBuilder2D(const ScanOdometry2DParams& odometry,
                                     const MappingParams& mapping)
    : mapping_(mapping),
      odometry_params_(odometry),
      odometry_(odometry),
      jitter_rng_(static_cast<std::mt19937::result_type>(odometry.jitter_seed)) {
    if (odometry.loop_closure) loop_ = std::make_unique<LoopClosure2D>(odometry);
}

void LocalMapBuilder2D::addOdometry(const core::OdometrySample& odo) {
    const auto& p = odometry_params_;
    // Readings in a row (up to this one) whose intervals fit their motion, from the readings as
    // given (before any jitter); the log is taken as regular until an interval shows otherwise.
    // A repeated reading (same stamp, same pose; aces has one) neither breaks nor extends it.
    std::size_t clean = static_cast<std::size_t>(p.interpolate_clean_readings);
    if (last_raw_odo_) {
        const auto inc = odo.T_odom_robot - last_raw_odo_->T_odom_robot;
        const double dt = odo.timestamp - last_raw_odo_->timestamp;
        if (std::abs(dt) <= 1e-6 && inc.norm() < 1e-9 && std::abs(inc.phi()) < 1e-9)
            clean = odo_clean_.back();
        else
            clean = interpolationTrusted(p, dt, inc) ? odo_clean_.back() + 1 : 0;
    }
    last_raw_odo_ = odo;
    prev_odo_ = last_odo_;
    last_odo_ = odo;
    if (p.jitter_xy > 0 || p.jitter_yaw > 0) {
        std::normal_distribution<double> n01(0.0, 1.0);
        const auto& T = odo.T_odom_robot;
        const double dx = p.jitter_xy * n01(jitter_rng_), dy = p.jitter_xy * n01(jitter_rng_);
        const double dphi = p.jitter_yaw * n01(jitter_rng_);
        last_odo_->T_odom_robot = mrpt::poses::CPose2D(T.x() + dx, T.y() + dy, T.phi() + dphi);
    }
    odo_history_.push_back(*last_odo_);
    odo_clean_.push_back(clean);
    if (odo_history_.size() > 32) {
        odo_history_.pop_front();
        odo_clean_.pop_front();
    }
}

std::optional<mrpt::poses::CPose2D> LocalMapBuilder2D::interpolatedOdometry(double t) {
    // The newest reading at or before t (arrival order; stamps may step backwards), and the one
    // that arrived after it, if it is later in time and their stamps are plausible for the
    // motion between them (not a burst: interpolationTrusted()).
    odometry_weight_ = -1;
    for (std::size_t i = odo_history_.size(); i-- > 0;) {
        const auto& a = odo_history_[i];
        if (a.timestamp > t + 1e-6) continue;
        odometry_weight_ = 0;
        if (i + 1 == odo_history_.size()) return a.T_odom_robot;
        const auto& b = odo_history_[i + 1];
        const auto inc = b.T_odom_robot - a.T_odom_robot;
        // The interval a-b must fit its motion, and so must the ones before it: in a stretch
        // of the log that delivers its messages in bursts, the stamps are arrival times even
        // where an interval looks plausible.
        if (!interpolationTrusted(odometry_params_, b.timestamp - a.timestamp, inc) ||
            odo_clean_[i + 1] <
                static_cast<std::size_t>(odometry_params_.interpolate_clean_readings)) {
            odometry_weight_ = -2;
            return a.T_odom_robot;
        }
        const double w = std::clamp((t - a.timestamp) / (b.timestamp - a.timestamp), 0.0, 1.0);
        odometry_weight_ = w;
        return a.T_odom_robot + mrpt::poses::CPose2D(w * inc.x(), w * inc.y(), w * inc.phi());
    }
    return std::nullopt;
}

bool interpolationTrusted(const ScanOdometry2DParams& p,
                          double dt,
                          const mrpt::poses::CPose2D& increment) {
    if (dt <= 1e-6) return false;
    return increment.norm() <= p.interpolate_max_speed * dt &&
           std::abs(increment.phi()) <= p.interpolate_max_turn_rate * dt;
}

const ScanOdometry2DStep& LocalMapBuilder2D::addScan(const core::ScanFrame& scan) {
    std::optional<mrpt::poses::CPose2D> odo;
    odometry_weight_ = -1;
    if (odometry_params_.odometry_interpolate) {
        odo = interpolatedOdometry(scan.timestamp);
    } else if (last_odo_ && last_odo_->timestamp <= scan.timestamp + 1e-6) {
        odo = last_odo_->T_odom_robot;
        odometry_weight_ = 0;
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
    Frame f;
    f.t = scan.timestamp;
    f.path = last_step_.path;
    f.T_robot_sensor = scan.T_robot_sensor;
    if (loop_) {
        if (last_step_.keyscan && loop_->addKeyscan(last_step_.T_map_robot,
                                                    last_step_.points,
                                                    last_step_.path,
                                                    last_step_.covariance)) {
            // Closed a loop: the local map and the current pose move with the optimised graph.
            const auto correct = [this](const mrpt::poses::CPose2D& p, double path) {
                return loop_->correct(p, path);
            };
            odometry_.remap(correct);
            last_step_.T_map_robot = correct(last_step_.T_map_robot, last_step_.path);
        }
        if (loop_->nodes() > 0) {
            f.anchor = loop_->nodes() - 1;
            f.T_anchor_robot = last_step_.T_map_robot - loop_->nodePose(f.anchor);
        }
    }
    f.T_map_robot = last_step_.T_map_robot;
    frame_log_.push_back(f);
    dirty_ = true;
    if (frames_ % static_cast<std::size_t>(mapping_.keyframe_every) == 0) {
        core::Keyframe k;
        k.index = static_cast<int>(keyframes_.size());
        k.frame_index = static_cast<int>(frames_);
        k.timestamp = scan.timestamp;
        k.data = scan;
        keyframes_.push_back(std::move(k));
    }
    ++frames_;
    return last_step_;
}

void LocalMapBuilder2D::finish() {
    if (loop_ && loop_->finalPass()) dirty_ = true;
}

const core::Trajectory& LocalMapBuilder2D::trajectory() const {
    if (dirty_) rebuild();
    return trajectory_;
}

const std::vector<core::Keyframe>& LocalMapBuilder2D::keyframes() const {
    if (dirty_) rebuild();
    return keyframes_;
}

void LocalMapBuilder2D::rebuild() const {
    using mrpt::poses::CPose2D;
    trajectory_ = core::Trajectory();
    std::vector<CPose3D> poses;
    poses.reserve(frame_log_.size());
    for (const auto& f : frame_log_) {
        CPose2D T = f.T_map_robot;
        if (loop_ && f.anchor != SIZE_MAX) {
            const std::size_t a = f.anchor;
            T = loop_->nodePose(a) + f.T_anchor_robot;
            if (a + 1 < loop_->nodes()) {
                // Blend with the same pose seen from the next node, by path.
                const std::size_t b = a + 1;
                const CPose2D Tb =
                    loop_->nodePose(b) + (-loop_->nodeIncrement(b) + f.T_anchor_robot);
                const double span = loop_->nodePath(b) - loop_->nodePath(a);
                const double w =
                    span > 1e-9 ? std::clamp((f.path - loop_->nodePath(a)) / span, 0.0, 1.0) : 0.0;
                const double dphi = std::remainder(Tb.phi() - T.phi(), 2 * M_PI);
                T = CPose2D(
                    T.x() + w * (Tb.x() - T.x()), T.y() + w * (Tb.y() - T.y()), T.phi() + w * dphi);
            }
        }
        poses.push_back(*T_sensor0_robot_ + CPose3D(T) + f.T_robot_sensor);
        trajectory_.push_back(f.t, poses.back());
    }
    for (auto& k : keyframes_) k.T_map_sensor = poses[static_cast<std::size_t>(k.frame_index)];
    dirty_ = false;
}

}  // namespace coopmap::localmap
