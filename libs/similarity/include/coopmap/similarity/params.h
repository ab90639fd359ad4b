// SPDX-License-Identifier: BSD-3-Clause
// Parameters of the similarity evaluation (paper Sec. III-C, Table 2, Table 10).
#pragma once

#include <coopmap/core/params.h>

namespace coopmap::similarity {

/// Attribute similarity P_av = lambda * rho + mu * sigma (eq. 14-16).
struct AttributeParams {
    double lambda = 0.5;         ///< weight of Pearson's rho (Table 2)
    double mu = 0.5;             ///< weight of the existence agreement sigma (Table 2)
    double keep_fraction = 0.15; ///< share of pairs kept (deletion 80-85 %, Table 2)

    template <class V>
    void visit(V& v) {
        v.field("lambda", lambda, "weight of Pearson's correlation rho (eq. 16)");
        v.field("mu", mu, "weight of the existence agreement sigma (eq. 16)");
        v.field("keep_fraction", keep_fraction, "share of all pairs kept by P_av");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

/// Topology similarity: direction filter and 5x5 distribution matrices (eq. 17-21).
struct TopologyParams {
    double parallel_tolerance = 10 * M_PI / 180;       ///< [rad] |angle| below: parallel (ours)
    double perpendicular_tolerance = 10 * M_PI / 180;  ///< [rad] |angle - 90| below: perpendicular
    double alpha = 0.4;  ///< weight of the 5x5 score (eq. 21)
    double beta = 0.2;   ///< weight of the 4x5 score
    double gamma = 0.2;  ///< weight of the 5x4 score
    double delta = 0.2;  ///< weight of the 4x4 score
    int keep_best = 10;  ///< pairs kept after the distribution stage (Table 10)

    template <class V>
    void visit(V& v) {
        v.angle("parallel_tolerance", parallel_tolerance, "[deg] line pairs closer: parallel");
        v.angle("perpendicular_tolerance", perpendicular_tolerance,
                "[deg] line pairs this close to 90 deg: perpendicular");
        v.field("alpha", alpha, "weight of the 5x5 distribution score (eq. 21)");
        v.field("beta", beta, "weight of the 4x5 sub-matrix score");
        v.field("gamma", gamma, "weight of the 5x4 sub-matrix score");
        v.field("delta", delta, "weight of the 4x4 sub-matrix score");
        v.field("keep_best", keep_best, "pairs kept by P_dv for the ICP stage");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

/// ICP evaluation of the surviving pairs (METHOD_NOTES C.3; tuned CICP, see MRPT_NOTES).
struct IcpEvalParams {
    int max_iterations = 200;
    double threshold_dist = 2.0;             ///< [m] initial matching distance
    double threshold_ang = 1 * M_PI / 180;   ///< [rad] CICP thresholdAng
    double alfa = 0.7;                       ///< CICP ALFA (threshold shrink factor)
    double smallest_threshold_dist = 0.05;   ///< [m] CICP smallestThresholdDist
    double score_match_distance = 1.0;       ///< [m] correspondences counted in the score
    double accept_score = 0.5;               ///< [m^2] overlap accepted below (Sec. IV-E)

    template <class V>
    void visit(V& v) {
        v.field("max_iterations", max_iterations, "ICP iteration cap");
        v.field("threshold_dist", threshold_dist, "[m] initial correspondence distance");
        v.angle("threshold_ang", threshold_ang, "[deg] CICP thresholdAng");
        v.field("alfa", alfa, "CICP ALFA: threshold shrink factor on convergence");
        v.field("smallest_threshold_dist", smallest_threshold_dist, "[m] final correspondence distance");
        v.field("score_match_distance", score_match_distance, "[m] max residual counted in the score");
        v.field("accept_score", accept_score, "[m^2] mean squared residual accepted as overlap");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

}  // namespace coopmap::similarity
