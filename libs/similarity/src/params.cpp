// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/similarity/params.h"

#include <cmath>

namespace coopmap::similarity {
using core::require;

void DescriptorParams::validate() const {
    require(neighbours >= 0, "neighbours", neighbours, "must be >= 0");
    require(neighbour_distance >= 0, "neighbour_distance", neighbour_distance, "must be >= 0");
}

void AttributeParams::validate() const {
    require(lambda >= 0 && mu >= 0, "lambda", lambda, "lambda and mu must be >= 0");
    require(std::abs(lambda + mu - 1.0) < 1e-9, "mu", mu, "lambda + mu must be 1");
    require(keep_fraction > 0 && keep_fraction <= 1,
            "keep_fraction",
            keep_fraction,
            "must be in (0, 1]");
    require(min_features >= 0, "min_features", min_features, "must be >= 0");
}

void TopologyParams::validate() const {
    for (auto [k, w] :
         {std::pair{"alpha", alpha}, {"beta", beta}, {"gamma", gamma}, {"delta", delta}})
        require(w >= 0, k, w, "must be >= 0");
    require(std::abs(alpha + beta + gamma + delta - 1.0) < 1e-9,
            "delta",
            delta,
            "alpha + beta + gamma + delta must be 1 (eq. 21)");
    require(keep_best >= 1, "keep_best", keep_best, "must be >= 1");
}

void IcpEvalParams::validate() const {
    require(max_iterations >= 1, "max_iterations", max_iterations, "must be >= 1");
    require(max_distance_end > 0, "max_distance_end", max_distance_end, "must be > 0");
    require(max_distance_start >= max_distance_end,
            "max_distance_start",
            max_distance_start,
            "must be >= max_distance_end");
    require(huber > 0, "huber", huber, "must be > 0");
    require(score_match_distance > 0, "score_match_distance", score_match_distance, "must be > 0");
    require(min_matched_fraction >= 0 && min_matched_fraction <= 1,
            "min_matched_fraction",
            min_matched_fraction,
            "must be in [0, 1]");
    require(accept_score > 0, "accept_score", accept_score, "must be > 0");
    require(submap_voxel >= 0, "submap_voxel", submap_voxel, "must be >= 0");
    require(context_radius >= 0, "context_radius", context_radius, "must be >= 0");
    require(context_window >= 0, "context_window", context_window, "must be >= 0");
    require(conflict_cell > 0, "conflict_cell", conflict_cell, "must be > 0");
    require(conflict_margin >= 0, "conflict_margin", conflict_margin, "must be >= 0");
    require(
        max_conflict >= 0 && max_conflict <= 1, "max_conflict", max_conflict, "must be in [0, 1]");
    require(ambiguity_ratio == 0 || ambiguity_ratio >= 1,
            "ambiguity_ratio",
            ambiguity_ratio,
            "must be 0 (off) or >= 1");
    require(
        ambiguity_translation > 0, "ambiguity_translation", ambiguity_translation, "must be > 0");
    require(ambiguity_rotation > 0, "ambiguity_rotation", ambiguity_rotation, "must be > 0");
}

}  // namespace coopmap::similarity
