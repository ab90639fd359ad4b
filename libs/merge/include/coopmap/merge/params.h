// SPDX-License-Identifier: BSD-3-Clause
// Parameters of map merging (paper Sec. III-D, IV-E; METHOD_NOTES D).
#pragma once

#include <coopmap/core/params.h>

namespace coopmap::merge {

/// Submap pair around the best pair, weighted SE(3) mean, final ICP, multi-robot acceptance.
struct MergeParams {
    int neighbourhood = 10;     ///< [keyframes] search radius around the best pair, both sequences
    int max_pairs = 10;         ///< upper bound on the pairs averaged (best count is searched)
    double accept_score = 0.5;  ///< [m^2] case 2: edge accepted when its best ICP score is below
    double consistency_translation = 1.0;          ///< [m] loop-consistency tolerance (case 2)
    double consistency_rotation = 5 * M_PI / 180;  ///< [rad]
    double pair_max_distance = 6.0;      ///< [m] submap frame pairs farther apart are not tried
    double agreement_translation = 0.2;  ///< [m] a pair agrees with the final transform within
    double agreement_rotation = 1.0 * M_PI / 180;  ///< [rad]
    int min_consistent_pairs = 2;       ///< frame pairs that must agree for the edge to be accepted
    double min_consistent_share = 0.2;  ///< ... and at least this share of the pairs checked
    int conflict_radius = 20;           ///< [keyframes] around the best pair, free-space check
    double conflict_cell = 0.2;         ///< [m] grid cell of the free-space check
    double conflict_margin = 0.3;       ///< [m] a point this close to the other's is no conflict
    double max_conflict = 0.05;         ///< share of points in the other's free space: rejected
    bool overlap_fit = true;        ///< the transform fitted to frame pairs over the whole overlap
    double overlap_distance = 1.5;  ///< [m] frame pairs of the overlap fit
    double overlap_heading = 45 * M_PI / 180;  ///< [rad] ... facing within this
    double overlap_arm = 2.0;                  ///< [m] anchor points around each B sensor
    int overlap_min_pairs = 3;                 ///< fewer agreeing pairs: the fit is not used
    double overlap_tolerance = 1.0;            ///< [m] a pair's transform agrees within
    int overlap_rounds = 1;                    ///< pairs collected again around the last fit
    int fallback_keep_best = 200;  ///< ICP stage widened to this many pairs when no merge passes
    /// Beyond the paper: once a candidate merges, the accepted candidates of a score under this
    /// many times its own that imply a different transform are tried too; if one of them also
    /// merges, the robot pair is ambiguous and not merged (0 = off).
    double ambiguity_ratio = 2.0;
    double map_voxel = 0.1;          ///< [m] voxel of global_map.ply
    double image_resolution = 0.05;  ///< [m/pixel] of global_map.png

    template <class V>
    void visit(V& v) {
        v.field("neighbourhood", neighbourhood, "[keyframes] radius around the best pair");
        v.field("max_pairs", max_pairs, "most pairs averaged into the map transform");
        v.field("accept_score", accept_score, "[m^2] best ICP score that accepts a robot pair");
        v.field("consistency_translation", consistency_translation, "[m] loop tolerance");
        v.angle("consistency_rotation", consistency_rotation, "[deg] loop tolerance");
        v.field("pair_max_distance",
                pair_max_distance,
                "[m] frame pairs of the submap pair farther apart than this are not tried");
        v.field("agreement_translation",
                agreement_translation,
                "[m] a frame pair agrees with the merged transform when it moves its B keyframe "
                "by less than this");
        v.angle("agreement_rotation", agreement_rotation, "[deg] and turns it by less than this");
        v.field("min_consistent_pairs",
                min_consistent_pairs,
                "frame pairs of the submap pair that must agree with the merged transform "
                "(beyond the paper: one pair alone is not trusted)");
        v.field("min_consistent_share",
                min_consistent_share,
                "share of the submap pair's frame pairs (those that pass the ICP check) that must "
                "agree with the merged transform (beyond the paper; 0 = off)");
        v.field("conflict_radius",
                conflict_radius,
                "[keyframes] each robot's keyframes this close to the best pair are checked for "
                "points in the other's free space (beyond the paper)");
        v.field("conflict_cell", conflict_cell, "[m] grid cell of the free-space check");
        v.field("conflict_margin",
                conflict_margin,
                "[m] a point this close to one of the other robot's points is not a conflict");
        v.field("max_conflict",
                max_conflict,
                "share of a robot's points in the other's free space above which the merge is "
                "rejected");
        v.field("overlap_fit",
                overlap_fit,
                "beyond the paper: once a pair is accepted, every B keyframe with an A keyframe "
                "near it under the transform is aligned by ICP, and the transform is refitted to "
                "all the agreeing frame pairs over the overlap (fitOverlap), not one "
                "neighbourhood's");
        v.field("overlap_distance",
                overlap_distance,
                "[m] overlap fit: a B keyframe is paired with the nearest A keyframe this close");
        v.angle("overlap_heading", overlap_heading, "[deg] overlap fit: ... facing within this");
        v.field("overlap_arm",
                overlap_arm,
                "[m] overlap fit: anchor points this far ahead, behind and aside of each B sensor");
        v.field("overlap_min_pairs",
                overlap_min_pairs,
                "overlap fit: used only with at least this many agreeing frame pairs");
        v.field("overlap_tolerance",
                overlap_tolerance,
                "[m] overlap fit: a frame pair is used when its transform moves its B keyframe "
                "this little from the merged transform's (rotation: consistency_rotation)");
        v.field("overlap_rounds",
                overlap_rounds,
                "overlap fit: rounds (the pairs collected again around the last fit)");
        v.field("fallback_keep_best",
                fallback_keep_best,
                "when no accepted candidate merges, the ICP stage is re-run on this many pairs "
                "by P_dv and their candidates tried (beyond the paper; 0 = off)");
        v.field("ambiguity_ratio",
                ambiguity_ratio,
                "once a candidate merges, accepted candidates of a score under this many times "
                "its own with a different transform are tried too; if one also merges, the pair "
                "is ambiguous and not merged (beyond the paper; 0 = off)");
        v.field("map_voxel", map_voxel, "[m] voxel size of the merged map");
        v.field("image_resolution", image_resolution, "[m/pixel] of the top-view global_map.png");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

}  // namespace coopmap::merge
