// SPDX-License-Identifier: BSD-3-Clause
// Scoring a keyframe match against ground truth (paper Table 11: each stage's accuracy).
#pragma once

#include <coopmap/eval/ground_truth.h>
#include <coopmap/eval/params.h>

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>

namespace coopmap::eval {

/// Keyframe timestamps of the two robots and how far each pair got through the funnel
/// (similarity::Stage values: 0 excluded, 1 dropped by P_av, 2 by direction, 3 by P_dv,
/// 4 rejected by ICP, 5 accepted).
struct MatchOutcome {
    std::vector<double> times_a, times_b;
    Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic> stage;
    std::optional<std::pair<int, int>> best;
    /// The ranked candidate pairs (match.json's `candidates`, best first), which the merge tries
    /// in this order.
    std::vector<std::pair<int, int>> candidates;
    std::optional<mrpt::poses::CPose3D> T_a_b;  ///< the best pair's B sensor pose in A's
    bool narrow_fov = false;  ///< 2D scans narrower than 360 deg: overlap also needs the heading
    /// The robots' own trajectories (T_map_sensor, trajectory.tum), used to carry a sparse truth
    /// (e.g. the Radish corrected poses) to keyframe times by the short relative motion.
    core::Trajectory est_a, est_b;
};

/// Share of the pairs that entered a stage whose keep/drop decision agrees with the truth.
struct StageAccuracy {
    std::size_t evaluated = 0;  ///< pairs with known truth that entered the stage
    double accuracy = 0;
};

/// The evaluation.
struct MatchEvaluation {
    std::size_t pairs_with_truth = 0, true_overlaps = 0;
    StageAccuracy attribute, direction, distribution, icp;
    /// The true overlaps by the stage they reached (index = similarity::Stage value, 0..5): where
    /// the funnel lost them.
    std::array<std::size_t, 6> true_overlaps_by_stage{};
    std::size_t candidates_with_truth = 0, true_candidates = 0;
    /// Rank (0 = best) of the first ranked candidate that is a true overlap, if any.
    std::optional<std::size_t> first_true_candidate;
    bool has_best = false, best_is_overlap = false, best_has_truth = false;
    double best_distance = 0;           ///< [m] between the best pair's true sensor positions
    double best_heading_deg = 0;        ///< true heading difference
    double best_translation_error = 0;  ///< [m] of T_a_b against the truth
    double best_rotation_error_deg = 0;
};

/// The true sensor pose at time t: the truth interpolated there if it has poses within
/// interpolation_max_gap; else the nearest true pose within truth_max_gap carried to t by the
/// robot's own relative motion (est); else nullopt.
[[nodiscard]] std::optional<mrpt::poses::CPose3D> truePoseAt(const RobotTruth& truth,
                                                             const core::Trajectory& est,
                                                             double t,
                                                             const EvalParams& params);

/// Whether two true sensor poses overlap: closer than overlap_distance and, for scans narrower
/// than 360 deg (`narrow_fov`), headings within overlap_max_heading.
[[nodiscard]] bool isTrueOverlap(const mrpt::poses::CPose3D& x,
                                 const mrpt::poses::CPose3D& y,
                                 bool narrow_fov,
                                 const EvalParams& params);

/// Scores `m` against the truth of robots `a` and `b` (keyframes without a true pose, see
/// truePoseAt, are left out).
[[nodiscard]] MatchEvaluation evaluateMatch(const MatchOutcome& m,
                                            const RobotTruth& a,
                                            const RobotTruth& b,
                                            const EvalParams& params);

}  // namespace coopmap::eval
