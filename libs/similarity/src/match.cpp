// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/similarity/match.h"

#include <coopmap/core/stopwatch.h>
#include <coopmap/registration/icp_2d.h>
#include <coopmap/registration/voxel_filter_2d.h>
#include <coopmap/similarity/verification.h>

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

}  // namespace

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
                           bool full_distribution) {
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
    const auto best_n = std::min<std::size_t>(survivors.size(),
                                              static_cast<std::size_t>(params.topology.keep_best));
    std::partial_sort(survivors.begin(),
                      survivors.begin() + static_cast<long>(best_n),
                      survivors.end(),
                      [pav](const Scored& x, const Scored& y) {
                          if (x.d.p_dv != y.d.p_dv) return x.d.p_dv > y.d.p_dv;
                          return pav[x.k] > pav[y.k] || (pav[x.k] == pav[y.k] && x.k < y.k);
                      });
    survivors.resize(best_n);
    out.funnel.distribution = survivors.size();
    out.timing.topology = secondsSince(t0);

    // Stage 3: ICP of the survivors from their canonical-frame hypotheses.
    t0 = std::chrono::steady_clock::now();
    const auto icp = params.icp.settings();
    // Per keyframe, built once for all the candidates that share it.
    std::map<std::size_t, std::unique_ptr<registration::LineMap2D>> maps, maps_b, submaps_a,
        submaps_b;
    for (const auto& s : survivors) {
        const auto i = s.k % static_cast<std::uint32_t>(na),
                   j = s.k / static_cast<std::uint32_t>(na);
        Candidate c;
        c.a = static_cast<int>(i);
        c.b = static_cast<int>(j);
        c.p_av = pav[s.k];
        c.distribution = s.d;
        c.icp_score = std::numeric_limits<double>::infinity();
        auto& map = maps[i];
        if (!map) map = std::make_unique<registration::LineMap2D>(icpPoints(a[i]));
        for (int q = 0; q < 4; ++q) {
            if (!params.icp.try_all_rotations && q != s.d.quarter_turns) continue;
            int sr = 0, sc = 0;
            const auto& bq = rot_b[j][static_cast<std::size_t>(q)];
            if (params.topology.align_main_feature && a[i].grid.main_cell >= 0 &&
                bq.main_cell >= 0) {
                sr = a[i].grid.main_cell / kGridSize - bq.main_cell / kGridSize;
                sc = a[i].grid.main_cell % kGridSize - bq.main_cell % kGridSize;
            }
            const CPose2D init = hypothesis(a[i], b[j], q, sr, sc);
            const auto r = registration::alignPointToLine(*map, icpPoints(b[j]), init, icp);
            // Both directions, unmatched points counted at the gate (IcpEvalParams).
            auto& map_b = maps_b[j];
            if (!map_b) map_b = std::make_unique<registration::LineMap2D>(icpPoints(b[j]));
            const auto [score, fraction] =
                registration::twoWayScore(*map, *map_b, r.pose, params.icp.score_match_distance);
            if (score < c.icp_score) {
                c.icp_score = score;
                c.matched_fraction = fraction;
                c.icp_quarter_turns = q;
                c.T_a_b = r.pose;
            }
        }
        if (c.matched_fraction < params.icp.min_matched_fraction)
            c.icp_score = std::numeric_limits<double>::infinity();
        // The submap check: the same transform must join the maps around both keyframes. Only
        // for the pairs the keyframes accept (the others are rejected whatever it gives).
        if (params.icp.submap_radius > 0 && a[i].T_map_sensor && b[j].T_map_sensor &&
            c.icp_score < params.icp.accept_score) {
            const auto submap = [&params](auto& cache, auto seq, std::size_t k) -> auto& {
                auto& m = cache[k];
                if (!m)
                    m = std::make_unique<registration::LineMap2D>(registration::voxelCentroids(
                        submapPoints(seq, k, params.icp.submap_radius), params.icp.submap_voxel));
                return *m;
            };
            const auto& sa = submap(submaps_a, a, i);
            const auto& sb = submap(submaps_b, b, j);
            const auto r = registration::alignPointToLine(sa, sb.points(), c.T_a_b, icp);
            const auto [score, fraction] =
                registration::twoWayScore(sa, sb, r.pose, params.icp.score_match_distance);
            c.submap_score = fraction >= params.icp.min_matched_fraction
                                 ? score
                                 : std::numeric_limits<double>::infinity();
            c.T_a_b = r.pose;  // the submaps constrain the transform better than two frames
        }
        c.accepted = std::isfinite(c.icp_score) && c.icp_score < params.icp.accept_score &&
                     !(c.submap_score >= params.icp.accept_score);
        mark(s.k, c.accepted ? Stage::Accepted : Stage::RejectedIcp);
        out.funnel.icp += c.accepted;
        out.candidates.push_back(c);
    }
    // Verification: the candidate's transform must not put either robot's context (wider than
    // a keyframe's window) where the other saw free space.
    if (params.icp.context_radius > 0) {
        ConflictCheck check(
            a, b, params.icp.context_radius, params.icp.conflict_cell, params.icp.conflict_margin);
        for (auto& c : out.candidates) {
            const auto i = static_cast<std::size_t>(c.a), j = static_cast<std::size_t>(c.b);
            if (!c.accepted || !a[i].T_map_sensor || !b[j].T_map_sensor) continue;
            c.context_conflict = check(i,
                                       j,
                                       *a[i].T_map_sensor + c.T_a_b + (-*b[j].T_map_sensor),
                                       params.icp.max_conflict);
            if (c.context_conflict > params.icp.max_conflict) {
                c.accepted = false;
                --out.funnel.icp;
                out.stage(c.a, c.b) = static_cast<std::uint8_t>(Stage::RejectedIcp);
            }
        }
    }
    std::stable_sort(
        out.candidates.begin(), out.candidates.end(), [](const Candidate& x, const Candidate& y) {
            if (x.accepted != y.accepted) return x.accepted;
            return x.icp_score < y.icp_score;
        });
    if (!out.candidates.empty() && out.candidates.front().accepted) {
        out.best = out.candidates.front();
        // The overlap is where the sensors come closest under the verified transform (facing
        // within overlap_heading): the best-scoring pair can be metres from it (a partial view).
        auto& best = *out.best;
        const auto ia = static_cast<std::size_t>(best.a), jb = static_cast<std::size_t>(best.b);
        if (params.icp.recentre_best && a[ia].T_map_sensor && b[jb].T_map_sensor) {
            const CPose2D T = *a[ia].T_map_sensor + best.T_a_b + (-*b[jb].T_map_sensor);
            double d_min = std::numeric_limits<double>::infinity();
            for (std::size_t i = 0; i < a.size(); ++i) {
                if (!a[i].T_map_sensor || a[i].points.empty()) continue;
                for (std::size_t j = 0; j < b.size(); ++j) {
                    if (!b[j].T_map_sensor || b[j].points.empty()) continue;
                    const CPose2D T_a_b = (-*a[i].T_map_sensor) + T + *b[j].T_map_sensor;
                    const double d = std::hypot(T_a_b.x(), T_a_b.y());
                    if (d < d_min && std::abs(T_a_b.phi()) <= params.icp.overlap_heading) {
                        d_min = d;
                        best.a = static_cast<int>(i);
                        best.b = static_cast<int>(j);
                        best.T_a_b = T_a_b;
                    }
                }
            }
            if (best.a != static_cast<int>(ia) || best.b != static_cast<int>(jb)) {
                const registration::LineMap2D ma(icpPoints(a[static_cast<std::size_t>(best.a)]));
                const registration::LineMap2D mb(icpPoints(b[static_cast<std::size_t>(best.b)]));
                const auto s =
                    registration::twoWayScore(ma, mb, best.T_a_b, params.icp.score_match_distance);
                best.icp_score = s.score;
                best.matched_fraction = s.matched_fraction;
            }
        }
    }
    out.timing.icp = secondsSince(t0);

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
