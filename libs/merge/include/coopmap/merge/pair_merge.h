// SPDX-License-Identifier: BSD-3-Clause
// The map transform between two robots from the submap pair around their best keyframe pair
// (paper Sec. III-D, eq. 22-23; METHOD_NOTES D).
#pragma once

#include <coopmap/merge/params.h>
#include <coopmap/similarity/match.h>
#include <coopmap/similarity/verification.h>
#include <mrpt/poses/CPose2D.h>

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace coopmap::merge {

/// One frame pair of the submap pair and the map transform it implies.
struct PairTransform {
    int a = 0, b = 0;             ///< positions in the A and B descriptor sequences
    double score = 0;             ///< [m^2] two-way ICP score of the two keyframes (lower: better)
    double matched_fraction = 0;  ///< the smaller share of either keyframe matched
    mrpt::poses::CPose2D T_mapa_mapb;  ///< B's local-map frame in A's, through this pair
    /// Covariance of the pair's ICP (B's sensor in A's sensor frame: x, y, phi), from its final
    /// correspondences (registration::Icp2DResult::covariance: optimistic, points independent).
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
};

/// What the overlap fit found over the overlap a transform implies.
struct OverlapCounts {
    int candidates = 0;  ///< B keyframes the transform puts near an A keyframe
    int icp_failed = 0;  ///< of those, pairs whose ICP failed the score check
    int moved = 0;       ///< pairs whose ICP moved B's sensor beyond the tolerance
};

/// One candidate whose merge mergePair attempted, in the order tried.
struct MergeAttempt {
    int a = -1, b = -1;  ///< the candidate's keyframe pair (descriptor positions)
    double score = 0;    ///< its ICP score in the match
    bool merged = false;
    bool refuted = false;  ///< PairMerge::refuted
    std::string reason;    ///< why it did not merge (empty when it did)
};

/// The outcome of mergePair.
struct PairMerge {
    bool merged = false;
    std::string reason;            ///< why not merged (empty when merged)
    int best_a = -1, best_b = -1;  ///< the best pair (descriptor positions)
    double best_score = 0;
    /// The submap pair's frame pairs that passed the ICP check, best score first.
    std::vector<PairTransform> pairs;
    /// Matching error of the submap pair (two-way score, m^2) with the first k pairs averaged,
    /// k = 1 .. size(); the chosen k minimises it.
    std::vector<double> error_by_count;
    std::size_t pairs_used = 0;
    mrpt::poses::CPose2D T_mean;       ///< weighted SE(2) mean of the pairs used
    mrpt::poses::CPose2D T_mapa_mapb;  ///< after the final ICP of the submap pair
    double final_score = 0;            ///< [m^2] submap pair's score at T_mapa_mapb
    double final_matched_fraction = 0;
    /// Covariance of T_mapa_mapb (x, y, phi in A's map frame) from the final ICP's correspondences.
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
    /// Pairs whose own transform agrees with T_mapa_mapb within the consistency tolerance
    /// (evaluated at the pair's B keyframe).
    std::size_t consistent_pairs = 0;
    /// Share of each robot's structure points (around the overlap) that the merge puts where
    /// the other robot saw free space (freeSpaceConflict); the larger of the two directions.
    double free_space_conflict = 0;
    /// The overlap fit (MergeParams::overlap_fit): the frame pairs over the whole overlap,
    /// their own transforms, and whether the fit replaced T_mapa_mapb (then T_submap holds the
    /// final ICP's transform and `covariance` is the fit's).
    std::vector<PairTransform> overlap_pairs;
    std::size_t overlap_inliers = 0;
    double overlap_rms = 0;  ///< [m] RMS anchor residual of the fit
    bool overlap_fitted = false;
    OverlapCounts overlap_counts;   ///< overlap_pairs.size() = candidates - icp_failed - moved
    std::string overlap_note;       ///< why the fit was not used (empty when it was)
    mrpt::poses::CPose2D T_submap;  ///< the final ICP's transform of the submap pair
    int candidates_tried = 1;       ///< accepted candidates of the match whose merge was attempted
    std::vector<MergeAttempt> attempts;  ///< mergePair: each of those, in the order tried
    /// Not merged because the evidence contradicts the transform (the maps' free space, the
    /// frame pairs' disagreement, the overlap's agreement), not for want of support (too few
    /// frame pairs around this keyframe pair): only a refuted transform is not tried again
    /// from another keyframe pair.
    bool refuted = false;
    /// Not merged because a second, different transform of a comparable score merged too
    /// (MergeParams::ambiguity_ratio); T_mapa_mapb is the better-scoring one.
    bool ambiguous = false;
    bool widened = false;  ///< found only with the ICP stage widened (fallback_keep_best)
};

using similarity::freeSpaceConflict;

/// Keyframe sequences of the two robots (descriptors with T_map_sensor) and their match. The
/// match's accepted candidates are tried best first (skipping transforms that agree with one
/// already refused) until one passes every check; the result is the first that does, else the
/// best candidate's refusal.
/// Throws std::invalid_argument when a descriptor of the best pair has no T_map_sensor.
/// No best pair, too few consistent pairs or a final score over the threshold are outcomes
/// (merged = false, reason set), not errors.
[[nodiscard]] PairMerge mergePair(std::span<const similarity::KeyframeDescriptor> a,
                                  std::span<const similarity::KeyframeDescriptor> b,
                                  const similarity::MatchResult& match,
                                  const MergeParams& params,
                                  const similarity::IcpEvalParams& icp);

/// The same from a given keyframe pair and an initial T_mapa_mapb (the viewer's "pick another
/// candidate" and "nudge and re-run"): the submap pair is gathered around (best_a, best_b) with
/// `T_initial` as the start of every pair's ICP. `match` supplies the stage matrix (pairs that
/// passed the attribute stage count as high-similarity); it may be empty (then every pair in the
/// neighbourhood is tried).
[[nodiscard]] PairMerge mergePairFrom(std::span<const similarity::KeyframeDescriptor> a,
                                      std::span<const similarity::KeyframeDescriptor> b,
                                      const similarity::MatchResult& match,
                                      int best_a,
                                      int best_b,
                                      const mrpt::poses::CPose2D& T_initial,
                                      const MergeParams& params,
                                      const similarity::IcpEvalParams& icp);

/// The frame pairs over an overlap, with the keyframes placed by `pose_a` and `pose_b` (one per
/// descriptor, in one common frame; nullopt: left out): each B keyframe with an A keyframe near
/// it (the nearest by distance plus 1 m per radian of heading, within overlap_distance and
/// overlap_heading) is aligned to it by ICP from the relative pose the poses give, and kept when
/// it passes the ICP check and the ICP moved B's sensor by at most overlap_tolerance and
/// consistency_rotation. The overlap fit collects its pairs so (pose_b = T (+) B's map poses);
/// the joint refinement, again around its refined poses.
/// Throws std::invalid_argument when the pose lists and the sequences differ in size.
[[nodiscard]] std::vector<PairTransform> overlapFramePairs(
    std::span<const similarity::KeyframeDescriptor> a,
    std::span<const similarity::KeyframeDescriptor> b,
    std::span<const std::optional<mrpt::poses::CPose2D>> pose_a,
    std::span<const std::optional<mrpt::poses::CPose2D>> pose_b,
    const MergeParams& params,
    const similarity::IcpEvalParams& icp);

/// Whether two map transforms agree at a point (B's map frame): the point's displacement and the
/// heading difference within the tolerances.
[[nodiscard]] bool transformsAgree(const mrpt::poses::CPose2D& T1,
                                   const mrpt::poses::CPose2D& T2,
                                   const Eigen::Vector2d& at_b,
                                   double translation_tolerance,
                                   double rotation_tolerance);

}  // namespace coopmap::merge
