// SPDX-License-Identifier: BSD-3-Clause
// Scoring a merge against ground truth (paper Sec. IV-D/E: error at the overlap, end point,
// relative accuracy; Table 12 protocol).
#pragma once

#include <coopmap/eval/ground_truth.h>
#include <coopmap/eval/params.h>

#include <optional>
#include <vector>

namespace coopmap::eval {

/// One robot of a merge as estimated.
struct RobotEstimate {
    std::vector<double> keyframe_times;  ///< [s]
    core::Trajectory T_map_sensor;       ///< the robot's own trajectory (every frame)
    /// The robot's local-map frame in the global frame; nullopt when not merged.
    std::optional<mrpt::poses::CPose3D> T_global_map;
    /// The merge's own global trajectory (robot_<k>.global.tum), which a joint refinement may
    /// have bent; when set (and T_global_map is), the global poses are taken from it instead of
    /// T_global_map + T_map_sensor.
    std::optional<core::Trajectory> T_global_sensor;
};

/// An accepted robot pair of the merge (an edge), with its best keyframe pair's times.
struct MergedEdge {
    int a = 0, b = 0;
    double t_a = 0, t_b = 0;  ///< [s] the best pair's keyframe times
};

/// The figures of one robot pair.
struct PairMergeMetrics {
    int a = 0, b = 0;
    bool merged = false;            ///< both robots in the global frame
    bool edge = false;              ///< merged directly (an accepted edge), not only through others
    std::size_t true_overlaps = 0;  ///< keyframe pairs truly closer than overlap_distance
    /// RMS error of B's keyframe pose seen from A's over the true overlaps (merged pairs with
    /// overlaps only).
    double translation_error_m = 0, rotation_error_deg = 0;
    /// The same split: in the floor plane (x, y; yaw) and out of it (z; roll and pitch).
    double horizontal_error_m = 0, vertical_error_m = 0, yaw_error_deg = 0, tilt_error_deg = 0;
    /// Signed mean of the yaw errors over the true overlaps: what one rigid transform is wrong
    /// by. yaw_error_deg is its RMS, so the rest of that is the local maps' frame-to-frame yaw
    /// noise, which no transform removes.
    double yaw_bias_deg = 0;
    /// Error of the transform between the two robots' first poses (drift up to the overlap
    /// included).
    double origin_error_m = 0, origin_error_deg = 0;
    /// Error of B's pose seen from A's at the edge's own best keyframe pair (edges only): the
    /// merge's correctness where it was made, free of the local maps' drift elsewhere.
    bool merge_pair_valid = false;
    double merge_pair_error_m = 0, merge_pair_error_deg = 0;
    /// The best pair has no true pose: merge_pair_error_* are those of the scored true overlap
    /// nearest to it in time.
    bool merge_pair_at_nearest_overlap = false;
    bool false_merge = false;  ///< an edge without a true overlap, or wrong at its own pair
    /// What the local maps allow (planar local maps, i.e. 2D; merged or not; at least 3 true
    /// overlaps with poses): the
    /// least RMS translation error over the true overlaps that any planar rigid transform
    /// between the two local maps gives (x, y, yaw and a height offset, like the merge's; the
    /// error of pair (i, j) is |T p_j - q_ij|, p_j B's keyframe position in its map, q_ij where
    /// A's keyframe and the true relative pose put it: closed form, Eigen::umeyama), and the RMS
    /// rotation error at that transform. No merge can do better than the local maps' own
    /// disagreement over the overlap.
    bool rigid_bound_valid = false;
    double rigid_bound_translation_m = 0, rigid_bound_rotation_deg = 0;
};

/// The evaluation of a merge.
struct MergeMetrics {
    std::vector<PairMergeMetrics> pairs;
    std::size_t false_merges = 0;   ///< accepted edges without a true overlap, or wrong there
    std::size_t missed_merges = 0;  ///< robot pairs that truly overlap but were not merged
    /// Table 12: the last robot's end point seen from robot 0's start, against the truth.
    bool end_point_valid = false;
    double end_point_error_m = 0;
    /// [m] of true path along the chain: robot 0 from its start to its overlap with robot 1,
    /// robot 1 from there to its overlap with robot 2, ..., the last robot to its end (a robot
    /// pair without an edge counts its robot's whole path); one robot: its whole path.
    double path_length_m = 0;
    double relative_accuracy_pct = 0;
    double ate_rmse_m = 0;  ///< keyframes of every merged robot, one rigid alignment
    std::size_t ate_poses = 0;
};

/// Scores the merge. `robots` and `truth` are in the same order. Keyframes without a true pose
/// (truePoseAt) are left out. Throws std::invalid_argument when the sizes differ.
[[nodiscard]] MergeMetrics evaluateMerge(const std::vector<RobotEstimate>& robots,
                                         const std::vector<RobotTruth>& truth,
                                         const std::vector<MergedEdge>& edges,
                                         bool narrow_fov,
                                         const EvalParams& params);

}  // namespace coopmap::eval
