// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/merge/params.h"

namespace coopmap::merge {
using core::require;

void MergeParams::validate() const {
    require(neighbourhood >= 0, "neighbourhood", neighbourhood, "must be >= 0");
    require(max_pairs >= 1, "max_pairs", max_pairs, "must be >= 1");
    require(accept_score > 0, "accept_score", accept_score, "must be > 0");
    require(consistency_translation > 0,
            "consistency_translation",
            consistency_translation,
            "must be > 0");
    require(consistency_rotation > 0,
            "consistency_rotation",
            consistency_rotation * 180 / M_PI,
            "must be > 0");
    require(pair_max_distance > 0, "pair_max_distance", pair_max_distance, "must be > 0");
    require(
        agreement_translation > 0, "agreement_translation", agreement_translation, "must be > 0");
    require(agreement_rotation > 0,
            "agreement_rotation",
            agreement_rotation * 180 / M_PI,
            "must be > 0");
    require(overlap_distance > 0, "overlap_distance", overlap_distance, "must be > 0");
    require(overlap_heading > 0, "overlap_heading", overlap_heading * 180 / M_PI, "must be > 0");
    require(overlap_tolerance > 0, "overlap_tolerance", overlap_tolerance, "must be > 0");
    require(pair_submap_radius >= 0, "pair_submap_radius", pair_submap_radius, "must be >= 0");
    require(pair_submap_voxel >= 0, "pair_submap_voxel", pair_submap_voxel, "must be >= 0");
    require(overlap_rounds >= 1, "overlap_rounds", overlap_rounds, "must be >= 1");
    require(overlap_min_agreement >= 0 && overlap_min_agreement <= 1,
            "overlap_min_agreement",
            overlap_min_agreement,
            "must be in [0, 1]");
    require(overlap_arm > 0, "overlap_arm", overlap_arm, "must be > 0");
    require(overlap_min_pairs >= 1, "overlap_min_pairs", overlap_min_pairs, "must be >= 1");
    require(
        min_consistent_pairs >= 1, "min_consistent_pairs", min_consistent_pairs, "must be >= 1");
    require(min_consistent_share >= 0 && min_consistent_share <= 1,
            "min_consistent_share",
            min_consistent_share,
            "must be in [0, 1]");
    require(conflict_radius >= 0, "conflict_radius", conflict_radius, "must be >= 0");
    require(conflict_cell > 0, "conflict_cell", conflict_cell, "must be > 0");
    require(conflict_margin >= 0, "conflict_margin", conflict_margin, "must be >= 0");
    require(
        max_conflict > 0 && max_conflict <= 1, "max_conflict", max_conflict, "must be in (0, 1]");
    require(fallback_keep_best >= 0, "fallback_keep_best", fallback_keep_best, "must be >= 0");
    require(ambiguity_ratio == 0 || ambiguity_ratio >= 1,
            "ambiguity_ratio",
            ambiguity_ratio,
            "must be 0 (off) or >= 1");
    require(map_voxel > 0, "map_voxel", map_voxel, "must be > 0");
    require(image_resolution > 0, "image_resolution", image_resolution, "must be > 0");
}

void RefineParams::validate() const {
    require(step_sigma > 0, "step_sigma", step_sigma, "must be > 0");
    require(step_drift >= 0, "step_drift", step_drift, "must be >= 0");
    require(step_sigma_rotation > 0,
            "step_sigma_rotation",
            step_sigma_rotation * 180 / M_PI,
            "must be > 0");
    require(step_drift_rotation >= 0,
            "step_drift_rotation",
            step_drift_rotation * 180 / M_PI,
            "must be >= 0");
    require(link_sigma > 0, "link_sigma", link_sigma, "must be > 0");
    require(link_sigma_rotation > 0,
            "link_sigma_rotation",
            link_sigma_rotation * 180 / M_PI,
            "must be > 0");
    require(
        link_covariance_scale >= 0, "link_covariance_scale", link_covariance_scale, "must be >= 0");
    require(loop_distance >= 0, "loop_distance", loop_distance, "must be >= 0");
    require(loop_heading > 0, "loop_heading", loop_heading * 180 / M_PI, "must be > 0");
    require(loop_min_gap >= 2, "loop_min_gap", loop_min_gap, "must be >= 2");
    require(outlier_factor >= 1, "outlier_factor", outlier_factor, "must be >= 1");
    require(min_outlier > 0, "min_outlier", min_outlier, "must be > 0");
    require(min_links >= 1, "min_links", min_links, "must be >= 1");
    require(rounds >= 1, "rounds", rounds, "must be >= 1");
    require(link_distance >= 0, "link_distance", link_distance, "must be >= 0");
    require(link_submap_radius >= -1, "link_submap_radius", link_submap_radius, "must be >= -1");
    require(link_tolerance >= 0, "link_tolerance", link_tolerance, "must be >= 0");
    require(min_link_rms >= 0, "min_link_rms", min_link_rms, "must be >= 0");
}

}  // namespace coopmap::merge
