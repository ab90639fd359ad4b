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
    /// Beyond the paper: each frame pair's ICP (submap pair, overlap fit, refinement links)
    /// aligns the two keyframes' submaps of this many keyframes on either side instead of the
    /// two keyframes alone (0 = the keyframes alone).
    int pair_submap_radius = 0;
    double pair_submap_voxel = 0.15;  ///< [m] those submaps thinned to one point per cell
    /// Beyond the paper: of the keyframe pairs the merged transform brings together (the overlap
    /// fit's candidates), at least this share must confirm it (pass the ICP check and agree
    /// with the fit); otherwise the candidate is refused (0 = off)
    double overlap_min_agreement = 0.75;
    /// Beyond the paper: a candidate whose merge failed for want of support (too few frame
    /// pairs around it agree) does not rule out its transform: other candidates implying the
    /// same transform are still tried. Only a refuted transform (free space, disagreement)
    /// is skipped.
    bool retry_unsupported = true;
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
        v.field("pair_submap_radius",
                pair_submap_radius,
                "[keyframes] each frame pair's ICP (submap pair, overlap fit, refinement links) "
                "aligns the keyframes' submaps of this many keyframes on either side (0 = the "
                "two keyframes alone)");
        v.field("pair_submap_voxel",
                pair_submap_voxel,
                "[m] those submaps thinned to one point per cell of this size (0 = every point)");
        v.field("retry_unsupported",
                retry_unsupported,
                "a candidate that failed for want of support (too few agreeing frame pairs "
                "around it) does not rule out its transform for the other candidates");
        v.field("overlap_min_agreement",
                overlap_min_agreement,
                "of the keyframe pairs the merged transform brings together, at least this "
                "share must confirm it (ICP check passed, agreeing with the fit); else refused "
                "(0: off)");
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

/// Beyond the paper: the joint refinement after the rigid merge (refineJointly, doc/merge.md).
struct RefineParams {
    bool enabled = true;       ///< refine the merged robots' trajectories in one pose graph
    double step_sigma = 0.01;  ///< [m] chain edge: sigma of a step's position
    double step_drift = 0.01;  ///< ... plus this per metre of the step
    double step_sigma_rotation = 0.1 * M_PI / 180;  ///< [rad] chain edge: sigma of a step's turn
    double step_drift_rotation = 0.1 * M_PI / 180;  ///< [rad/m] ... plus this per metre
    double link_sigma = 0.02;                       ///< [m] an overlap link's position sigma
    double link_sigma_rotation = 0.2 * M_PI / 180;  ///< [rad] and heading sigma
    double link_covariance_scale = 10;      ///< x the ICP's covariance, added (0: isotropic links)
    double loop_distance = 1.5;             ///< [m] own-map loops: keyframes this close in the map
    double loop_heading = 45 * M_PI / 180;  ///< [rad] ... facing within this
    int loop_min_gap = 20;                  ///< [keyframes] ... and this far apart in sequence
    double outlier_factor = 3.0;  ///< a link whose residual exceeds this x the median is dropped
    double min_outlier = 0.3;     ///< [m] ... but never one under this
    int min_links = 3;            ///< fewer kept links between two robots: not refined
    int rounds = 2;               ///< links collected again around the refined poses, re-solved
    double min_link_rms = 0.03;   ///< [m] links agreeing with the rigid merge better: not refined
    double link_distance =
        0;  ///< [m] later rounds' pair search radius (0: [merge] overlap_distance)
    double link_tolerance = 0;  ///< [m] later rounds' ICP move limit (0: [merge] overlap_tolerance)
    /// [keyframes] later rounds' link ICP on submaps of this many keyframes on either side
    /// ([merge] pair_submap_radius for these links; -1: the same as [merge])
    int link_submap_radius = 2;

    template <class V>
    void visit(V& v) {
        v.field("enabled",
                enabled,
                "beyond the paper: after the rigid merge, the merged robots' keyframe chains and "
                "the frame pairs over their overlaps are solved as one pose graph, so a local map "
                "may bend where the other robot saw it differently (robot_<k>.global.tum, "
                "global_map.ply); T_global_robot stays the rigid transform");
        v.field("step_sigma", step_sigma, "[m] chain edge: sigma of a keyframe step's position");
        v.field("step_drift", step_drift, "chain edge: plus this many m per m of the step");
        v.angle("step_sigma_rotation",
                step_sigma_rotation,
                "[deg] chain edge: sigma of a keyframe step's turn");
        v.angle("step_drift_rotation",
                step_drift_rotation,
                "[deg] chain edge: plus this per m of the step");
        v.field("link_sigma", link_sigma, "[m] overlap link (ICP of a frame pair): position sigma");
        v.angle("link_sigma_rotation", link_sigma_rotation, "[deg] overlap link: heading sigma");
        v.field("link_covariance_scale",
                link_covariance_scale,
                "overlap link: this many times the ICP's own covariance is added to the sigmas "
                "(the ICP's treats points as independent; a corridor's axis stays free); 0 = "
                "isotropic links");
        v.field("loop_distance",
                loop_distance,
                "[m] own-map loops: a robot's keyframes this close in its map keep their relative "
                "pose (its own loop closures are not undone)");
        v.angle("loop_heading", loop_heading, "[deg] own-map loops: facing within this");
        v.field("loop_min_gap",
                loop_min_gap,
                "[keyframes] own-map loops: at least this far apart in the sequence");
        v.field("outlier_factor",
                outlier_factor,
                "a link whose residual at the rigid merge exceeds this many times the median is "
                "dropped");
        v.field("min_outlier", min_outlier, "[m] ... but never a link with a residual under this");
        v.field("min_links",
                min_links,
                "two robots with fewer kept links between them are not refined");
        v.field("link_distance",
                link_distance,
                "[m] rounds after the first: a B keyframe is linked to the nearest A keyframe "
                "this close under the refined poses (0 = [merge] overlap_distance)");
        v.field("link_tolerance",
                link_tolerance,
                "[m] rounds after the first: a link's ICP may move B's keyframe this far from the "
                "refined poses (0 = [merge] overlap_tolerance)");
        v.field("link_submap_radius",
                link_submap_radius,
                "[keyframes] rounds after the first: each link's ICP aligns the keyframes' "
                "submaps of this many keyframes on either side (-1: [merge] pair_submap_radius)");
        v.field("min_link_rms",
                min_link_rms,
                "[m] the refinement is applied only when the links disagree with the rigid merge "
                "by more than this RMS (else the maps agree within the ICP's noise and bending "
                "them only adds it); 0 = always");
        v.field("rounds",
                rounds,
                "rounds of the refinement: after the first (links = the overlap fit's frame "
                "pairs), the frame pairs are collected again around the refined poses "
                "([merge] overlap_distance, overlap_heading, overlap_tolerance) and solved again");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

}  // namespace coopmap::merge
