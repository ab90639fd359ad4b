// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/similarity/match.h"

#include <coopmap/core/stopwatch.h>
#include <coopmap/registration/icp_2d.h>
#include <coopmap/registration/voxel_filter_2d.h>
#include <coopmap/similarity/verification.h>
#include <mrpt/math/wrap2pi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <unordered_map>

namespace coopmap::similarity {
using mrpt::poses::CPose2D;

namespace {
using core::secondsSince;

/// The ICP stage (step 4 and 5 of the funnel) for candidates of two fixed sequences: each
/// keyframe's kd-trees (its cloud, its submap) and view grids are built once for all candidates.
class IcpStage {
public:
    IcpStage(std::span<const KeyframeDescriptor> a,
             std::span<const KeyframeDescriptor> b,
             const std::vector<RotatedGrids>& rot_b,
             const MatchParams& params)
        : a_(a), b_(b), rot_b_(rot_b), params_(params), icp_(params.icp.settings()) {}

    /// ICP of the pair from each orientation's hypothesis, and the submap check if the
    /// keyframes' own score is under accept_score. Not yet judged (accepted = false).
    Candidate evaluate(std::size_t i,
                       std::size_t j,
                       double p_av,
                       const DistributionScore& d,
                       double accept_score,
                       StageTiming& timing) {
        auto t = std::chrono::steady_clock::now();
        Candidate c;
        c.a = static_cast<int>(i);
        c.b = static_cast<int>(j);
        c.p_av = p_av;
        c.distribution = d;
        c.icp_score = std::numeric_limits<double>::infinity();
        const auto& map = cached(maps_a_, i, [&] { return icpPoints(a_[i]); });
        const auto& map_b = cached(maps_b_, j, [&] { return icpPoints(b_[j]); });
        for (int q = 0; q < 4; ++q) {
            if (!params_.icp.try_all_rotations && q != d.quarter_turns) continue;
            int sr = 0, sc = 0;
            const auto& bq = rot_b_[j][static_cast<std::size_t>(q)];
            if (params_.topology.align_main_feature && a_[i].grid.main_cell >= 0 &&
                bq.main_cell >= 0) {
                sr = a_[i].grid.main_cell / kGridSize - bq.main_cell / kGridSize;
                sc = a_[i].grid.main_cell % kGridSize - bq.main_cell % kGridSize;
            }
            const CPose2D init = hypothesis(a_[i], b_[j], q, sr, sc);
            const auto r = registration::alignPointToLine(map, map_b.points(), init, icp_);
            // Both directions, unmatched points counted at the gate (IcpEvalParams).
            const auto [score, fraction] =
                registration::twoWayScore(map, map_b, r.pose, params_.icp.score_match_distance);
            if (score < c.icp_score) {
                c.icp_score = score;
                c.matched_fraction = fraction;
                c.icp_quarter_turns = q;
                c.T_a_b = r.pose;
                c.min_constraint = r.min_constraint;
            }
        }
        if (c.matched_fraction < params_.icp.min_matched_fraction)
            c.icp_score = std::numeric_limits<double>::infinity();
        timing.icp_keyframes += secondsSince(t);
        // The submap check: the same transform must join the maps around both keyframes. Only
        // for the pairs the keyframes accept (the others are rejected whatever it gives).
        t = std::chrono::steady_clock::now();
        if (params_.icp.submap_radius > 0 && a_[i].T_map_sensor && b_[j].T_map_sensor &&
            c.icp_score < accept_score) {
            const auto submap = [this](std::span<const KeyframeDescriptor> seq, std::size_t k) {
                return thinnedSubmapPoints(
                    seq, k, params_.icp.submap_radius, params_.icp.submap_voxel);
            };
            const auto& sa = cached(submaps_a_, i, [&] { return submap(a_, i); });
            const auto& sb = cached(submaps_b_, j, [&] { return submap(b_, j); });
            const auto r = registration::alignPointToLine(sa, sb.points(), c.T_a_b, icp_);
            const auto [score, fraction] =
                registration::twoWayScore(sa, sb, r.pose, params_.icp.score_match_distance);
            c.submap_score = fraction >= params_.icp.min_matched_fraction
                                 ? score
                                 : std::numeric_limits<double>::infinity();
            c.T_a_b = r.pose;  // the submaps constrain the transform better than two frames
            c.min_constraint = r.min_constraint;
        }
        timing.icp_submaps += secondsSince(t);
        return c;
    }

    /// Accepted: both scores under accept_score and (verification) the transform does not put
    /// either robot's context, wider than a keyframe's window, where the other saw free space.
    /// The conflict is computed once per candidate.
    void judge(Candidate& c, double accept_score) {
        c.accepted = std::isfinite(c.icp_score) && c.icp_score < accept_score &&
                     !(c.submap_score >= accept_score);
        const auto i = static_cast<std::size_t>(c.a), j = static_cast<std::size_t>(c.b);
        if (!c.accepted || params_.icp.context_radius <= 0 || !a_[i].T_map_sensor ||
            !b_[j].T_map_sensor)
            return;
        if (std::isnan(c.context_conflict)) {
            const auto t = std::chrono::steady_clock::now();
            if (!check_)
                check_ = std::make_unique<ConflictCheck>(a_,
                                                         b_,
                                                         params_.icp.context_radius,
                                                         params_.icp.conflict_cell,
                                                         params_.icp.conflict_margin);
            c.context_conflict = (*check_)(i,
                                           j,
                                           *a_[i].T_map_sensor + c.T_a_b + (-*b_[j].T_map_sensor),
                                           params_.icp.max_conflict);
            verification_time_ += secondsSince(t);
        }
        if (c.context_conflict > params_.icp.max_conflict) c.accepted = false;
    }

    /// Sorts r.candidates (accepted first, each group by score) and sets r.best: the best
    /// accepted candidate, recentred (IcpEvalParams::recentre_best).
    void chooseBest(MatchResult& r) const {
        std::stable_sort(
            r.candidates.begin(), r.candidates.end(), [](const Candidate& x, const Candidate& y) {
                if (x.accepted != y.accepted) return x.accepted;
                return x.icp_score < y.icp_score;
            });
        r.best.reset();
        if (r.candidates.empty() || !r.candidates.front().accepted) return;
        r.best = r.candidates.front();
        if (params_.icp.recentre_best) recentreBest(*r.best, a_, b_, params_.icp);
    }

    [[nodiscard]] double verificationTime() const { return verification_time_; }

private:
    using Cache = std::map<std::size_t, std::unique_ptr<registration::LineMap2D>>;
    template <typename MakePoints>
    static const registration::LineMap2D& cached(Cache& cache, std::size_t k, MakePoints make) {
        auto& m = cache[k];
        if (!m) m = std::make_unique<registration::LineMap2D>(make());
        return *m;
    }

    std::span<const KeyframeDescriptor> a_, b_;
    const std::vector<RotatedGrids>& rot_b_;
    const MatchParams& params_;
    registration::Icp2DSettings icp_;
    Cache maps_a_, maps_b_, submaps_a_, submaps_b_;
    std::unique_ptr<ConflictCheck> check_;
    double verification_time_ = 0;
};

}  // namespace

void recentreBest(Candidate& best,
                  std::span<const KeyframeDescriptor> a,
                  std::span<const KeyframeDescriptor> b,
                  const IcpEvalParams& p) {
    // The overlap is where the sensors come closest under the verified transform (facing
    // within overlap_heading): the best-scoring pair can be metres from it (a partial view).
    const auto ia = static_cast<std::size_t>(best.a), jb = static_cast<std::size_t>(best.b);
    if (!a[ia].T_map_sensor || !b[jb].T_map_sensor) return;
    const CPose2D T = *a[ia].T_map_sensor + best.T_a_b + (-*b[jb].T_map_sensor);
    // B's sensors in A's map frame once; a pair's distance and heading difference are then
    // those of two poses in one frame (T_a_b of the chosen pair only).
    std::vector<CPose2D> b_in_a(b.size());
    for (std::size_t j = 0; j < b.size(); ++j)
        if (b[j].T_map_sensor) b_in_a[j] = T + *b[j].T_map_sensor;
    double d_min = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (!a[i].T_map_sensor || a[i].points.empty()) continue;
        const auto& pa = *a[i].T_map_sensor;
        for (std::size_t j = 0; j < b.size(); ++j) {
            if (!b[j].T_map_sensor || b[j].points.empty()) continue;
            const double d = std::hypot(b_in_a[j].x() - pa.x(), b_in_a[j].y() - pa.y());
            if (d < d_min &&
                std::abs(mrpt::math::wrapToPi(b_in_a[j].phi() - pa.phi())) <= p.overlap_heading) {
                d_min = d;
                best.a = static_cast<int>(i);
                best.b = static_cast<int>(j);
            }
        }
    }
    if (best.a != static_cast<int>(ia) || best.b != static_cast<int>(jb)) {
        best.T_a_b = (-*a[static_cast<std::size_t>(best.a)].T_map_sensor) +
                     b_in_a[static_cast<std::size_t>(best.b)];
        const registration::LineMap2D ma(icpPoints(a[static_cast<std::size_t>(best.a)]));
        const registration::LineMap2D mb(icpPoints(b[static_cast<std::size_t>(best.b)]));
        const auto s = registration::twoWayScore(ma, mb, best.T_a_b, p.score_match_distance);
        best.icp_score = s.score;
        best.matched_fraction = s.matched_fraction;
    }
}

void rejectAmbiguous(std::vector<Candidate>& candidates,
                     std::span<const KeyframeDescriptor> a,
                     std::span<const KeyframeDescriptor> b,
                     const IcpEvalParams& p) {
    for (auto& c : candidates) c.ambiguous = false;
    if (p.ambiguity_ratio <= 0) return;
    std::vector<std::size_t> acc;
    std::vector<CPose2D> T;  // T_mapa_mapb of each accepted candidate
    for (std::size_t k = 0; k < candidates.size(); ++k) {
        const auto& c = candidates[k];
        const auto& pa = a[static_cast<std::size_t>(c.a)].T_map_sensor;
        const auto& pb = b[static_cast<std::size_t>(c.b)].T_map_sensor;
        if (!c.accepted || !pa || !pb) continue;
        acc.push_back(k);
        T.push_back(*pa + c.T_a_b + (-*pb));
    }
    // Compared by the stronger evidence: the submap score where both have one, else the
    // keyframes'. Judged on the scores as they are (all at once): rejecting one does not clear
    // another.
    const auto score = [&](const Candidate& x, const Candidate& y) {
        return std::isfinite(x.submap_score) && std::isfinite(y.submap_score)
                   ? std::pair{x.submap_score, y.submap_score}
                   : std::pair{x.icp_score, y.icp_score};
    };
    std::vector<bool> ambiguous(acc.size(), false);
    for (std::size_t u = 0; u < acc.size(); ++u) {
        const auto& c = candidates[acc[u]];
        // The two transforms compared where they matter: at the candidate's own B keyframe.
        const CPose2D& at = *b[static_cast<std::size_t>(c.b)].T_map_sensor;
        const CPose2D here = T[u] + at;
        for (std::size_t v = 0; v < acc.size() && !ambiguous[u]; ++v) {
            if (v == u) continue;
            const auto [own, other] = score(c, candidates[acc[v]]);
            if (!(other < p.ambiguity_ratio * own)) continue;
            const CPose2D there = T[v] + at;
            ambiguous[u] =
                std::hypot(there.x() - here.x(), there.y() - here.y()) > p.ambiguity_translation ||
                std::abs(mrpt::math::wrapToPi(there.phi() - here.phi())) > p.ambiguity_rotation;
        }
    }
    for (std::size_t u = 0; u < acc.size(); ++u)
        if (ambiguous[u]) {
            candidates[acc[u]].accepted = false;
            candidates[acc[u]].ambiguous = true;
        }
}

CPose2D hypothesis(const KeyframeDescriptor& a,
                   const KeyframeDescriptor& b,
                   int quarter_turns,
                   int shift_row,
                   int shift_col) {
    const double half = 0.5 * a.canonical_size, cell = a.canonical_size / kGridSize;
    const double phi = quarter_turns * M_PI / 2;
    const double c = std::cos(phi), s = std::sin(phi);
    // p' = R (p - centre) + centre + shift
    const CPose2D G(half - (c * half - s * half) + shift_col * cell,
                    half - (s * half + c * half) + shift_row * cell,
                    phi);
    return (-a.T_canon_sensor) + G + b.T_canon_sensor;
}

MatchResult matchKeyframes(std::span<const KeyframeDescriptor> a,
                           std::span<const KeyframeDescriptor> b,
                           const MatchParams& params,
                           bool full_distribution,
                           const Widening* widening) {
    MatchResult out;
    const auto na = static_cast<Eigen::Index>(a.size()), nb = static_cast<Eigen::Index>(b.size());
    out.funnel.pairs = a.size() * b.size();
    out.P_dv = Eigen::MatrixXf::Constant(na, nb, std::numeric_limits<float>::quiet_NaN());
    out.stage.setConstant(na, nb, static_cast<std::uint8_t>(Stage::Excluded));
    const auto mark = [&out, na](std::uint32_t k, Stage st) {
        out.stage(static_cast<Eigen::Index>(k % static_cast<std::uint32_t>(na)),
                  static_cast<Eigen::Index>(k / static_cast<std::uint32_t>(na))) =
            static_cast<std::uint8_t>(st);
    };
    if (a.empty() || b.empty()) {
        out.P_av.resize(na, nb);
        return out;
    }

    // Stage 1: attribute similarity of every pair; keep the top keep_fraction.
    auto t0 = std::chrono::steady_clock::now();
    out.P_av = attributeMatrix(a, b, params.attribute);
    // Keyframes with too few features take no part: featureless frames all look alike (equal,
    // constant G) and would crowd out real matches. Their rows/columns of P_av become NaN.
    const auto featureCount = [](const KeyframeDescriptor& d) {
        int n = 0;
        for (int g : d.G) n += g;
        return n;
    };
    for (Eigen::Index i = 0; i < na; ++i)
        if (featureCount(a[static_cast<std::size_t>(i)]) < params.attribute.min_features)
            out.P_av.row(i).setConstant(std::numeric_limits<float>::quiet_NaN());
    for (Eigen::Index j = 0; j < nb; ++j)
        if (featureCount(b[static_cast<std::size_t>(j)]) < params.attribute.min_features)
            out.P_av.col(j).setConstant(std::numeric_limits<float>::quiet_NaN());
    const std::size_t n = out.funnel.pairs;
    std::vector<std::uint32_t> order;
    order.reserve(n);
    const float* pav = out.P_av.data();  // column-major: k = i + j * na
    for (std::size_t k = 0; k < n; ++k) {
        if (std::isnan(pav[k])) continue;
        order.push_back(static_cast<std::uint32_t>(k));
        mark(static_cast<std::uint32_t>(k), Stage::DroppedAttribute);
    }
    // keep_fraction of the pairs that take part (the excluded ones are already dropped).
    const auto keep =
        std::min(order.size(),
                 std::max<std::size_t>(
                     1,
                     static_cast<std::size_t>(std::ceil(params.attribute.keep_fraction *
                                                        static_cast<double>(order.size())))));
    const auto by_pav = [pav](std::uint32_t x, std::uint32_t y) {
        return pav[x] > pav[y] || (pav[x] == pav[y] && x < y);
    };
    if (keep < order.size())
        std::nth_element(
            order.begin(), order.begin() + static_cast<long>(keep), order.end(), by_pav);
    order.resize(keep);
    out.funnel.attribute = order.size();
    out.timing.attribute = secondsSince(t0);

    // Stage 2: direction filter, then the distribution similarity; keep the keep_best best.
    t0 = std::chrono::steady_clock::now();
    std::vector<RotatedGrids> rot_b(b.size());
    for (std::size_t j = 0; j < b.size(); ++j) rot_b[j] = rotations(b[j].grid);
    struct Scored {
        std::uint32_t k;
        DistributionScore d;
    };
    std::vector<Scored> survivors;
    survivors.reserve(order.size());
    for (const auto k : order) {
        const auto i = k % static_cast<std::uint32_t>(na), j = k / static_cast<std::uint32_t>(na);
        if (!directionCompatible(a[i].relation_kinds, b[j].relation_kinds)) {
            mark(k, Stage::DroppedDirection);
            continue;
        }
        mark(k, Stage::DroppedDistribution);
        survivors.push_back({k, distributionSimilarity(a[i].grid, rot_b[j], params.topology)});
        out.P_dv(i, j) = static_cast<float>(survivors.back().d.p_dv);
    }
    out.funnel.direction = survivors.size();
    // The ICP stage's order: by P_dv, ties by P_av. Sorted as far as a widened stage may go.
    const auto keep_best = static_cast<std::size_t>(std::max(params.topology.keep_best, 0));
    const bool may_widen =
        widening && widening->max_pairs > params.topology.keep_best && survivors.size() > keep_best;
    const auto ranked_n = std::min<std::size_t>(
        survivors.size(), may_widen ? static_cast<std::size_t>(widening->max_pairs) : keep_best);
    std::partial_sort(survivors.begin(),
                      survivors.begin() + static_cast<long>(ranked_n),
                      survivors.end(),
                      [pav](const Scored& x, const Scored& y) {
                          if (x.d.p_dv != y.d.p_dv) return x.d.p_dv > y.d.p_dv;
                          return pav[x.k] > pav[y.k] || (pav[x.k] == pav[y.k] && x.k < y.k);
                      });
    survivors.resize(ranked_n);
    const auto best_n = std::min(ranked_n, keep_best);  // the paper's ICP stage
    out.timing.topology = secondsSince(t0);

    // Stage 3: ICP of the survivors from their canonical-frame hypotheses.
    t0 = std::chrono::steady_clock::now();
    IcpStage stage(a, b, rot_b, params);
    std::vector<Candidate> evaluated;
    const auto evaluate = [&](std::size_t from, std::size_t to, double accept_score) {
        for (std::size_t n = from; n < to; ++n) {
            const auto k = survivors[n].k;
            evaluated.push_back(stage.evaluate(k % static_cast<std::uint32_t>(na),
                                               k / static_cast<std::uint32_t>(na),
                                               pav[k],
                                               survivors[n].d,
                                               accept_score,
                                               out.timing));
        }
    };
    // The result of the candidates evaluated so far, judged by accept_score.
    const auto result = [&](double accept_score) {
        for (auto& c : evaluated) stage.judge(c, accept_score);
        auto r = out;
        r.candidates = evaluated;
        rejectAmbiguous(r.candidates, a, b, params.icp);
        r.funnel.distribution = evaluated.size();
        for (const auto& c : r.candidates) {
            r.funnel.icp += c.accepted;
            r.stage(c.a, c.b) =
                static_cast<std::uint8_t>(c.accepted ? Stage::Accepted : Stage::RejectedIcp);
        }
        stage.chooseBest(r);
        return r;
    };
    // The caller's test, its time not counted in the ICP stage's.
    double outside = 0;
    const auto enough = [&](const MatchResult& r) {
        if (!widening->enough) return false;
        const auto t = std::chrono::steady_clock::now();
        const bool e = widening->enough(r);
        outside += secondsSince(t);
        return e;
    };
    evaluate(0, best_n, params.icp.accept_score);
    auto paper = result(params.icp.accept_score);
    if (may_widen && !enough(paper)) {
        const double accept = params.icp.accept_score * widening->score_share;
        std::optional<MatchResult> wide;
        for (std::size_t done = best_n; done < ranked_n;) {
            const auto next = std::min(ranked_n, 2 * std::max<std::size_t>(done, 1));
            evaluate(done, next, accept);
            done = next;
            wide = result(accept);
            if (enough(*wide)) break;
        }
        if (wide && wide->best) {
            wide->widened_to = static_cast<int>(evaluated.size());
            paper = std::move(*wide);
        }
    }
    // Timing of everything the stage did (a widened stage that found nothing included).
    paper.timing.icp = secondsSince(t0) - outside;
    paper.timing.icp_keyframes = out.timing.icp_keyframes;
    paper.timing.icp_submaps = out.timing.icp_submaps;
    paper.timing.icp_verification = stage.verificationTime();
    out = std::move(paper);

    if (full_distribution) {
        for (Eigen::Index j = 0; j < nb; ++j)
            for (Eigen::Index i = 0; i < na; ++i)
                if (std::isnan(out.P_dv(i, j)))
                    out.P_dv(i, j) = static_cast<float>(
                        distributionSimilarity(a[static_cast<std::size_t>(i)].grid,
                                               rot_b[static_cast<std::size_t>(j)],
                                               params.topology)
                            .p_dv);
    }
    return out;
}

}  // namespace coopmap::similarity
