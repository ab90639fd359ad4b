// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/similarity/params.h"

#include <cmath>

namespace coopmap::similarity {
using core::require;

void AttributeParams::validate() const {
    require(lambda >= 0 && mu >= 0, "lambda", lambda, "lambda and mu must be >= 0");
    require(std::abs(lambda + mu - 1.0) < 1e-9, "mu", mu, "lambda + mu must be 1");
    require(keep_fraction > 0 && keep_fraction <= 1, "keep_fraction", keep_fraction, "must be in (0, 1]");
}

void TopologyParams::validate() const {
    require(parallel_tolerance > 0 && parallel_tolerance < M_PI / 4, "parallel_tolerance",
            parallel_tolerance * 180 / M_PI, "must be in (0, 45) deg");
    require(perpendicular_tolerance > 0 && perpendicular_tolerance < M_PI / 4,
            "perpendicular_tolerance", perpendicular_tolerance * 180 / M_PI, "must be in (0, 45) deg");
    for (auto [k, w] : {std::pair{"alpha", alpha}, {"beta", beta}, {"gamma", gamma}, {"delta", delta}})
        require(w >= 0, k, w, "must be >= 0");
    require(std::abs(alpha + beta + gamma + delta - 1.0) < 1e-9, "delta", delta,
            "alpha + beta + gamma + delta must be 1 (eq. 21)");
    require(keep_best >= 1, "keep_best", keep_best, "must be >= 1");
}

void IcpEvalParams::validate() const {
    require(max_iterations >= 1, "max_iterations", max_iterations, "must be >= 1");
    require(threshold_dist > 0, "threshold_dist", threshold_dist, "must be > 0");
    require(threshold_ang >= 0, "threshold_ang", threshold_ang * 180 / M_PI, "must be >= 0");
    require(alfa > 0 && alfa < 1, "alfa", alfa, "must be in (0, 1)");
    require(smallest_threshold_dist > 0 && smallest_threshold_dist <= threshold_dist,
            "smallest_threshold_dist", smallest_threshold_dist, "must be in (0, threshold_dist]");
    require(score_match_distance > 0, "score_match_distance", score_match_distance, "must be > 0");
    require(accept_score > 0, "accept_score", accept_score, "must be > 0");
}

}  // namespace coopmap::similarity
