// SPDX-License-Identifier: BSD-3-Clause
// Parameters of the similarity evaluation (paper Sec. III-C, Table 2, Table 10).
#pragma once

#include <coopmap/core/params.h>
#include <coopmap/registration/icp_2d.h>

namespace coopmap::similarity {

/// Beyond the paper: the descriptor of a keyframe built on several keyframes. The structure points
/// of the keyframes within `neighbours` positions along the path whose sensors are within
/// `neighbour_distance` of the keyframe's are moved into its sensor frame by the local map's
/// keyframe poses and joined to its own; the features (G, relation kinds, distribution grid,
/// canonical frame) are fitted on that. A single 180 deg scan at a revisit holds too little
/// structure to rank among the top 15 % by P_av (the ACES split, the garage's parking3 / parking4
/// pairs); a few metres of path around it do. The ICP and verification clouds stay the keyframe's
/// own. neighbours = 0: the paper's single-keyframe descriptor.
struct DescriptorParams {
    int neighbours = 0;               ///< [keyframes] on either side joined; 0 = single keyframe
    double neighbour_distance = 3.0;  ///< [m] only those whose sensor is this close

    template <class V>
    void visit(V& v) {
        v.field("neighbours",
                neighbours,
                "[keyframes] the features of a keyframe are fitted on its structure points joined "
                "with those of this many keyframes on either side (needs keyframe poses; beyond "
                "the paper); 0 = the keyframe alone (the paper)");
        v.field("neighbour_distance",
                neighbour_distance,
                "[m] only neighbours whose sensor is within this distance of the keyframe's");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

/// Attribute similarity P_av = lambda * rho + mu * sigma (eq. 14-16).
struct AttributeParams {
    double lambda = 0.5;  ///< weight of Pearson's rho (Table 2)
    double mu = 0.5;      ///< weight of the existence agreement sigma (Table 2)
    double keep_fraction =
        0.15;              ///< share of the (non-excluded) pairs kept (deletion 80-85 %, Table 2)
    int min_features = 3;  ///< keyframes with fewer features take no part (ours)

    template <class V>
    void visit(V& v) {
        v.field("lambda", lambda, "weight of Pearson's correlation rho (eq. 16)");
        v.field("mu", mu, "weight of the existence agreement sigma (eq. 16)");
        v.field("keep_fraction", keep_fraction, "share of all pairs kept by P_av");
        v.field("min_features",
                min_features,
                "keyframes with fewer fitted features are left out (featureless frames all look "
                "alike)");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

/// Topology similarity: direction filter and 5x5 distribution matrices (eq. 17-21). The direction
/// relations themselves are classified by features.fitting's direction_tolerance.
struct TopologyParams {
    double alpha = 0.4;              ///< weight of the 5x5 score (eq. 21)
    double beta = 0.2;               ///< weight of the 4x5 score
    double gamma = 0.2;              ///< weight of the 5x4 score
    double delta = 0.2;              ///< weight of the 4x4 score
    int keep_best = 10;              ///< pairs kept after the distribution stage (Table 10)
    bool count_empty_cells = true;   ///< two empty cells match (METHOD_NOTES C.2: "same value")
    bool align_main_feature = true;  ///< shift one matrix so the largest features' cells coincide

    template <class V>
    void visit(V& v) {
        v.field("alpha", alpha, "weight of the 5x5 distribution score (eq. 21)");
        v.field("beta", beta, "weight of the 4x5 sub-matrix score");
        v.field("gamma", gamma, "weight of the 5x4 sub-matrix score");
        v.field("delta", delta, "weight of the 4x4 sub-matrix score");
        v.field("keep_best", keep_best, "pairs kept by P_dv for the ICP stage");
        v.field("count_empty_cells",
                count_empty_cells,
                "cells empty in both matrices count as a match");
        v.field("align_main_feature",
                align_main_feature,
                "shift the matrices so that the cells of the largest features coincide");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

/// ICP evaluation of the surviving pairs on the keyframes' 2D structure points (METHOD_NOTES C.3),
/// with registration::alignPointToLine started from each candidate's canonical-frame hypothesis.
/// The score is the mean squared nearest-neighbour distance after alignment, taken in both
/// directions (B's points to A's and A's to B's), with points that have no partner within
/// score_match_distance counted at that distance. Beyond the paper: the matched points alone
/// score a partial overlap (one robot seeing a subset of the other's view from metres away) as
/// well as a full one; counting the unmatched makes the best pair the one that shares most.
/// With keyframe poses, each candidate is also checked on its submap pair (the keyframes within
/// submap_radius of each, in their local maps, joined by the candidate's transform, ICP-refined):
/// it is accepted only if that score is under accept_score too. A single frame of a repetitive
/// corridor can fit a wrong place; ten metres of map around it rarely do.
/// Beyond the paper, the verification: an accepted candidate is also rejected when, with its
/// transform, more than max_conflict of either robot's points (context_radius keyframes around
/// the pair, extracted over a context_window wider than the descriptors') fall where the other
/// robot saw free space (freeSpaceConflict). A keyframe of a garage's column grid fits a
/// neighbouring bay as well as its own; the end walls and ramps seen from farther away do not.
/// Beyond the paper, the ambiguity test (a ratio test on map transforms): two robots' maps have
/// one true transform. An accepted candidate is rejected as ambiguous when another accepted
/// candidate implies a different map-to-map transform (it moves the candidate's B keyframe by
/// more than ambiguity_translation or turns it by more than ambiguity_rotation) with an ICP
/// score under ambiguity_ratio times its own: the data then fit two placements about equally
/// well and cannot say which (a symmetric building's four identical junctions, a corridor that
/// fits any other corridor).
struct IcpEvalParams {
    int max_iterations = 30;             ///< point-to-line ICP iteration cap
    double max_distance_start = 1.0;     ///< [m] correspondence gate, first iteration
    double max_distance_end = 0.3;       ///< [m] correspondence gate after 5 iterations
    double huber = 0.05;                 ///< [m] Huber threshold of the residuals
    double score_match_distance = 1.0;   ///< [m] gate of the score; unmatched count at it
    double min_matched_fraction = 0.3;   ///< fewer points matched (either way): rejected (ours)
    double accept_score = 0.5;           ///< [m^2] overlap accepted below (Sec. IV-E)
    bool try_all_rotations = true;       ///< ICP from all four 90 deg hypotheses, keep the best
    int submap_radius = 5;               ///< [keyframes] submap check around each pair; 0 = off
    double submap_voxel = 0.15;          ///< [m] submap clouds thinned to one point per cell
    int context_radius = 10;             ///< [keyframes] free-space verification window; 0 = off
    double context_window = 30;          ///< [m] half side of the verification clouds' window
    double conflict_cell = 0.2;          ///< [m] grid cell of the free-space verification
    double conflict_margin = 0.3;        ///< [m] a point this close to the other's is no conflict
    double max_conflict = 0.1;           ///< share of points in the other's free space: rejected
    bool recentre_best = true;           ///< best pair: the closest under the verified transform
    double overlap_heading = M_PI / 6;   ///< [rad] ... facing within this (narrow 2D scans)
    double ambiguity_ratio = 0;          ///< score ratio of a contradicting candidate; 0 = off
    double ambiguity_translation = 2.0;  ///< [m] transforms differ by more: contradicting
    double ambiguity_rotation = 10 * M_PI / 180;  ///< [rad] ... or turn by more

    template <class V>
    void visit(V& v) {
        v.field("max_iterations", max_iterations, "ICP iteration cap");
        v.field("max_distance_start", max_distance_start, "[m] first correspondence gate");
        v.field("max_distance_end", max_distance_end, "[m] final correspondence gate");
        v.field("huber", huber, "[m] Huber threshold of point-to-line residuals");
        v.field(
            "score_match_distance", score_match_distance, "[m] max distance counted in the score");
        v.field("min_matched_fraction",
                min_matched_fraction,
                "share of either cloud matched below which the alignment is rejected");
        v.field("accept_score", accept_score, "[m^2] mean squared distance accepted as overlap");
        v.field("try_all_rotations",
                try_all_rotations,
                "start ICP from all four 90 deg orientations of the distribution match");
        v.field("submap_radius",
                submap_radius,
                "[keyframes] score each candidate on the submaps of this many keyframes on either "
                "side (needs keyframe poses); 0 scores the two keyframes alone");
        v.field("submap_voxel",
                submap_voxel,
                "[m] the submap clouds are thinned to the centroid of each cell of this size "
                "(the keyframes of a submap see the same walls; as features.extraction voxel_2d); "
                "0 = every point");
        v.field("context_radius",
                context_radius,
                "[keyframes] free-space verification of each accepted candidate over this many "
                "keyframes on either side (needs keyframe poses); 0 = off");
        v.field("context_window",
                context_window,
                "[m] half side of the window of the verification clouds (the descriptors use "
                "features.extraction window_half_size); not larger: the descriptors' points");
        v.field("conflict_cell", conflict_cell, "[m] grid cell of the free-space verification");
        v.field("conflict_margin",
                conflict_margin,
                "[m] a point this close to one of the other robot's is not a conflict");
        v.field("max_conflict",
                max_conflict,
                "share of either robot's context points in space the other saw free above which "
                "a candidate is rejected");
        v.field("recentre_best",
                recentre_best,
                "report as best pair the keyframe pair closest under the best candidate's "
                "transform (the overlap), not the best-scoring pair itself");
        v.angle("overlap_heading",
                overlap_heading,
                "[deg] recentre_best: the two keyframes face within this angle");
        v.field("ambiguity_ratio",
                ambiguity_ratio,
                "an accepted candidate is rejected as ambiguous when another accepted candidate "
                "with a score under this many times its own implies a different map-to-map "
                "transform (beyond the paper; 0 = off: coopmap match and merge judge whole merges, "
                "[merge] ambiguity_ratio)");
        v.field("ambiguity_translation",
                ambiguity_translation,
                "[m] two candidates' transforms differ when they place the candidate's B keyframe "
                "farther apart than this");
        v.angle("ambiguity_rotation", ambiguity_rotation, "[deg] ... or turn it by more than this");
    }
    void validate() const;
    /// The point-to-line ICP settings these parameters give.
    [[nodiscard]] registration::Icp2DSettings settings() const {
        registration::Icp2DSettings s;
        s.max_iterations = max_iterations;
        s.max_distance_start = max_distance_start;
        s.max_distance_end = max_distance_end;
        s.huber = huber;
        return s;
    }
    COOPMAP_PARAMS_IO()
};

}  // namespace coopmap::similarity
