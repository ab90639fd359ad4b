// SPDX-License-Identifier: BSD-3-Clause
// After the rigid merge (beyond the paper; doc/merge.md "Joint refinement"): the robots'
// keyframe chains and the frame pairs over their overlaps in one pose graph, so that each
// local map may bend where the other robot's saw it differently.
#pragma once

#include <coopmap/merge/params.h>
#include <mrpt/poses/CPose2D.h>

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace coopmap::merge {

/// A measured relative pose between keyframe `ka` of robot `ra` and keyframe `kb` of robot `rb`
/// (B's sensor in A's sensor frame): a frame pair of the overlap, aligned by ICP.
struct KeyframeLink {
    int ra = 0, ka = 0, rb = 0, kb = 0;
    mrpt::poses::CPose2D T_a_b;
    /// Covariance of T_a_b (x, y, phi in A's sensor frame) from the ICP; the edge's is
    /// RefineParams::link_covariance_scale x this + the link sigmas squared, so a corridor's
    /// axis stays free.
    std::optional<Eigen::Matrix3d> covariance;
};

/// What refineJointly did.
struct JointRefinement {
    /// Per robot, per keyframe: the keyframe's (levelled, planar) sensor pose in the global
    /// frame after the refinement; empty for robots not in the global frame.
    std::vector<std::vector<mrpt::poses::CPose2D>> T_global_keyframe;
    bool applied = false;  ///< false: T_global_keyframe is the rigid merge's (note says why)
    std::string note;
    std::size_t links_used = 0, links_dropped = 0;  ///< inter-robot links kept / dropped
    std::vector<std::size_t> dropped;               ///< positions in `links` of the dropped ones
    std::size_t own_loops = 0;                      ///< proximity edges within each robot's own map
    int iterations = 0;                             ///< Levenberg-Marquardt iterations
    /// [m] RMS over the kept links of how far the graph puts B's keyframe from where the link
    /// puts it, before (rigid merge) and after.
    double link_rms_before = 0, link_rms_after = 0;
    /// [m] largest change of any consecutive keyframe step's length and [rad] turn: how much the
    /// local maps were bent.
    double max_step_change = 0, max_turn_change = 0;
};

/// Robots' keyframe poses in their own (levelled) map frames `T_map_keyframe[r]` (time order),
/// their rigid global frames `T_global_map[r]` (nullopt: not merged) and links between robots'
/// keyframes. Each robot contributes its chain (consecutive keyframes, the map's relative pose,
/// sigma growing with the step) and its own loops (keyframes near each other in its map but far
/// in the sequence, the map's relative pose); each link, a relative-pose edge. Links whose
/// residual at the rigid merge exceeds max(outlier_factor x the median, min_outlier) are dropped.
/// The graph (MRPT SPA Levenberg-Marquardt, the root robot's first keyframe fixed) is solved and
/// the new keyframe poses returned. Without links between merged robots nothing changes.
/// Throws std::invalid_argument on sizes that do not match or links to unknown keyframes.
[[nodiscard]] JointRefinement refineJointly(
    const std::vector<std::vector<mrpt::poses::CPose2D>>& T_map_keyframe,
    const std::vector<std::optional<mrpt::poses::CPose2D>>& T_global_map,
    const std::vector<KeyframeLink>& links,
    int root,
    const RefineParams& params);

/// The planar correction C with T_after = C + T_before (global frame), linearly interpolated in
/// (x, y, phi) between the keyframes' corrections at time t (clamped at the ends). `times` and
/// `corrections` have the same size (at least one).
[[nodiscard]] mrpt::poses::CPose2D correctionAt(
    const std::vector<double>& times,
    const std::vector<mrpt::poses::CPose2D>& corrections,
    double t);

}  // namespace coopmap::merge
