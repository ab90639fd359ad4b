// SPDX-License-Identifier: BSD-3-Clause
// A robot's local map from 2D laser scans and wheel odometry (the 2D path of paper Sec. III-A).
#pragma once

#include <coopmap/core/imu_sample.h>
#include <coopmap/core/keyframe.h>
#include <coopmap/core/trajectory.h>
#include <coopmap/localmap/loop_closure_2d.h>
#include <coopmap/localmap/params.h>
#include <coopmap/localmap/scan_odometry_2d.h>

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <random>
#include <vector>

namespace coopmap::localmap {

/// Whether two odometry readings stamped dt apart, `increment` apart in pose, carry stamps that
/// interpolation can use: dt > 0 and the motion between them no faster than
/// interpolate_max_speed / interpolate_max_turn_rate (a burst of readings delivered and stamped
/// together fails it; a long interval does not).
[[nodiscard]] bool interpolationTrusted(const ScanOdometry2DParams& p,
                                        double dt,
                                        const mrpt::poses::CPose2D& increment);

/// Feeds scans and odometry in time order; keeps the trajectory of every frame and one keyframe
/// every `keyframe_every` frames. The map frame is the first scan's sensor pose.
class LocalMapBuilder2D {
public:
    LocalMapBuilder2D(const ScanOdometry2DParams& odometry, const MappingParams& mapping);

    /// Wheel odometry; the latest sample at or before a scan's time is its prior (with
    /// `odometry_interpolate`: interpolated between that sample and the next one, so the caller
    /// should hold a scan back until a reading at or after its time has been added, see
    /// holdsScans()). With `jitter_xy`/`jitter_yaw` set, each reading is perturbed first
    /// (stability checks).
    void addOdometry(const core::OdometrySample& odo);
    /// True when scans are best added after the next odometry reading (odometry_interpolate).
    [[nodiscard]] bool holdsScans() const { return odometry_params_.odometry_interpolate; }
    /// How the last scan's odometry prior was taken: the interpolation weight in [0, 1] between
    /// the reading at or before it and the next one (0: the latest reading, no next one or no
    /// interpolation), -2: the latest reading because the two readings' stamps were not
    /// trusted (interpolationTrusted), -1: no reading at or before the scan.
    [[nodiscard]] double odometryWeight() const { return odometry_weight_; }
    /// One scan: aligned, appended to the trajectory, kept as a keyframe every N frames.
    const ScanOdometry2DStep& addScan(const core::ScanFrame& scan);

    /// After the last scan: the loop closure's final batch pass (loop_final_rounds > 0), whose
    /// optimised nodes re-place every frame (trajectory(), keyframes()). Call once.
    void finish();

    /// T_map_sensor of every frame; with loop closure on, every frame's pose is re-interpolated
    /// from the optimised graph nodes around it (blended between the node before and after).
    [[nodiscard]] const core::Trajectory& trajectory() const;
    /// Every keyframe_every-th frame, starting with the first (poses as in trajectory()).
    [[nodiscard]] const std::vector<core::Keyframe>& keyframes() const;
    /// The pose graph (nullptr with loop_closure off).
    [[nodiscard]] const LoopClosure2D* loopClosure() const { return loop_.get(); }
    /// The scan-to-map odometry (its local map memory).
    [[nodiscard]] const ScanOdometry2D& odometry() const { return odometry_; }
    [[nodiscard]] std::size_t frames() const { return frames_; }
    /// Frames whose ICP result was refused (the prior was kept).
    [[nodiscard]] std::size_t priorOnlyFrames() const { return prior_only_; }

private:
    MappingParams mapping_;
    ScanOdometry2DParams odometry_params_;
    ScanOdometry2D odometry_;
    std::mt19937 jitter_rng_;
    std::optional<core::OdometrySample> last_odo_, prev_odo_;
    std::optional<core::OdometrySample> last_raw_odo_;  // as given (no jitter)
    std::deque<core::OdometrySample> odo_history_;  // the last readings (jittered), arrival order
    std::deque<std::size_t> odo_clean_;  // per reading: readings in a row whose intervals fit
    /// Odometry at time t from odo_history_ (interpolated, or the newest reading at or before t);
    /// sets odometry_weight_.
    [[nodiscard]] std::optional<mrpt::poses::CPose2D> interpolatedOdometry(double t);
    double odometry_weight_ = -1;
    std::optional<mrpt::poses::CPose3D>
        T_sensor0_robot_;  // fixes the map frame at the first sensor
    std::unique_ptr<LoopClosure2D> loop_;
    /// Every frame as estimated: its robot pose relative to the newest graph node then.
    struct Frame {
        double t = 0;
        mrpt::poses::CPose2D T_map_robot;     // estimate (used with loop closure off)
        std::size_t anchor = SIZE_MAX;        // graph node, SIZE_MAX: none
        mrpt::poses::CPose2D T_anchor_robot;  // robot pose in the anchor node's frame
        double path = 0;
        mrpt::poses::CPose3D T_robot_sensor;
    };
    std::vector<Frame> frame_log_;
    mutable bool dirty_ = false;  // trajectory_ / keyframes_ need re-interpolating
    mutable core::Trajectory trajectory_;
    mutable std::vector<core::Keyframe> keyframes_;
    void rebuild() const;
    ScanOdometry2DStep last_step_;
    std::size_t frames_ = 0, prior_only_ = 0;
};

}  // namespace coopmap::localmap
