// SPDX-License-Identifier: BSD-3-Clause
// Trajectory accuracy against ground truth: ATE, relative error over segments, end-point error.
#pragma once

#include <coopmap/core/trajectory.h>
#include <coopmap/eval/params.h>

#include <vector>

namespace coopmap::eval {

/// An estimated pose and the true pose at the same time.
struct PosePair {
    double t = 0;  ///< [s]
    mrpt::poses::CPose3D est, gt;
};

/// Pairs the two trajectories in time: the sparser one's timestamps, the other interpolated
/// there (never across a gap longer than `max_gap` seconds). Sorted by time.
[[nodiscard]] std::vector<PosePair> associate(const core::Trajectory& est,
                                              const core::Trajectory& gt,
                                              double max_gap);

/// The rigid transform T_gt_est minimising sum |gt_i - T est_i|^2 over the positions
/// (Umeyama / Horn, no scale). Identity for fewer than 3 pairs.
[[nodiscard]] mrpt::poses::CPose3D alignPositions(const std::vector<PosePair>& pairs);

/// Accuracy figures of one trajectory.
struct TrajectoryMetrics {
    std::size_t matched = 0;       ///< associated pose pairs
    double ate_rmse = 0;           ///< [m] RMS position error after the best rigid alignment
    double ate_max = 0;            ///< [m] largest position error after that alignment
    double rpe_percent = 0;        ///< mean relative translation error over segments [%]
    std::size_t rpe_segments = 0;  ///< segments that error is averaged over
    double path_length = 0;        ///< [m] of the ground truth over the matched span
    double endpoint_error = 0;     ///< [m] end-point error, both trajectories started together
    double endpoint_percent = 0;   ///< endpoint_error / path_length [%]
};

/// Evaluates `est` against `gt`. The end-point error expresses both from their first matched pose
/// (each robot's own origin), so it measures the drift accumulated over the path; relative errors
/// use segments of `params.segment_length` metres of true path (KITTI-style, every start pose).
/// Throws std::invalid_argument when fewer than 2 poses can be associated.
[[nodiscard]] TrajectoryMetrics evaluateTrajectory(const core::Trajectory& est,
                                                   const core::Trajectory& gt,
                                                   const EvalParams& params);

}  // namespace coopmap::eval
