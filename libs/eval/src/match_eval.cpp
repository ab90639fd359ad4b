// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/eval/match_eval.h"

#include <algorithm>
#include <cmath>

namespace coopmap::eval {
using mrpt::poses::CPose3D;

std::optional<CPose3D> truePoseAt(const RobotTruth& truth,
                                  const core::Trajectory& est,
                                  double t,
                                  const EvalParams& params) {
    const auto& gt = truth.T_world_sensor;
    if (auto p = gt.interpolate(t, params.interpolation_max_gap)) return p;
    if (gt.empty() || est.empty()) return std::nullopt;
    const auto& v = gt.poses();
    auto it =
        std::lower_bound(v.begin(), v.end(), t, [](const auto& p, double x) { return p.t < x; });
    const core::StampedPose* nearest = nullptr;
    if (it != v.end()) nearest = &*it;
    if (it != v.begin() && (!nearest || t - (it - 1)->t < nearest->t - t)) nearest = &*(it - 1);
    if (!nearest || std::abs(nearest->t - t) > params.truth_max_gap) return std::nullopt;
    const auto e_t = est.interpolate(t, 1.0), e_k = est.interpolate(nearest->t, 1.0);
    if (!e_t || !e_k) return std::nullopt;
    return nearest->pose + (*e_t - *e_k);
}

bool isTrueOverlap(const CPose3D& x, const CPose3D& y, bool narrow_fov, const EvalParams& params) {
    if (x.translation().distanceTo(y.translation()) >= params.overlap_distance) return false;
    return !narrow_fov ||
           std::abs(std::remainder(x.yaw() - y.yaw(), 2 * M_PI)) <= params.overlap_max_heading;
}

MatchEvaluation evaluateMatch(const MatchOutcome& m,
                              const RobotTruth& a,
                              const RobotTruth& b,
                              const EvalParams& params) {
    const auto truthAt =
        [&](const RobotTruth& r, const core::Trajectory& est, const std::vector<double>& times) {
            std::vector<std::optional<CPose3D>> out;
            out.reserve(times.size());
            for (double t : times) out.push_back(truePoseAt(r, est, t, params));
            return out;
        };
    const auto pa = truthAt(a, m.est_a, m.times_a), pb = truthAt(b, m.est_b, m.times_b);
    const auto overlap = [&](const CPose3D& x, const CPose3D& y) {
        return isTrueOverlap(x, y, m.narrow_fov, params);
    };
    MatchEvaluation e;
    std::array<std::size_t, 4> entered{}, agreed{};
    for (Eigen::Index i = 0; i < m.stage.rows(); ++i) {
        for (Eigen::Index j = 0; j < m.stage.cols(); ++j) {
            const auto& x = pa[static_cast<std::size_t>(i)];
            const auto& y = pb[static_cast<std::size_t>(j)];
            if (!x || !y) continue;
            ++e.pairs_with_truth;
            const bool truth = overlap(*x, *y);
            e.true_overlaps += truth;
            const int reached = m.stage(i, j);
            if (truth && reached >= 0 && reached < 6)
                ++e.true_overlaps_by_stage[static_cast<std::size_t>(reached)];
            // Stage s (1..4) decided "keep" when the pair got past it.
            for (int s = 1; s <= 4; ++s) {
                if (reached < s) break;
                ++entered[static_cast<std::size_t>(s - 1)];
                agreed[static_cast<std::size_t>(s - 1)] += (reached > s) == truth;
            }
        }
    }
    StageAccuracy* acc[4] = {&e.attribute, &e.direction, &e.distribution, &e.icp};
    for (std::size_t s = 0; s < 4; ++s) {
        acc[s]->evaluated = entered[s];
        acc[s]->accuracy =
            entered[s] ? static_cast<double>(agreed[s]) / static_cast<double>(entered[s]) : 0.0;
    }
    for (std::size_t k = 0; k < m.candidates.size(); ++k) {
        const auto [i, j] = m.candidates[k];
        if (i < 0 || j < 0 || static_cast<std::size_t>(i) >= pa.size() ||
            static_cast<std::size_t>(j) >= pb.size())
            continue;
        const auto& x = pa[static_cast<std::size_t>(i)];
        const auto& y = pb[static_cast<std::size_t>(j)];
        if (!x || !y) continue;
        ++e.candidates_with_truth;
        if (!overlap(*x, *y)) continue;
        ++e.true_candidates;
        if (!e.first_true_candidate) e.first_true_candidate = k;
    }
    if (m.best) {
        e.has_best = true;
        const auto& x = pa[static_cast<std::size_t>(m.best->first)];
        const auto& y = pb[static_cast<std::size_t>(m.best->second)];
        if (x && y) {
            e.best_has_truth = true;
            e.best_is_overlap = overlap(*x, *y);
            e.best_distance = x->translation().distanceTo(y->translation());
            e.best_heading_deg =
                std::abs(std::remainder(x->yaw() - y->yaw(), 2 * M_PI)) * 180 / M_PI;
            if (m.T_a_b) {
                const CPose3D truth = *y - *x;  // B's sensor pose in A's
                const CPose3D err = truth - *m.T_a_b;
                // Planar comparison: the 2D match estimates x, y, yaw between levelled frames.
                e.best_translation_error = std::hypot(err.x(), err.y());
                e.best_rotation_error_deg =
                    std::abs(std::remainder(err.yaw(), 2 * M_PI)) * 180 / M_PI;
            }
        }
    }
    return e;
}

}  // namespace coopmap::eval
