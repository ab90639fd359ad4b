// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/merge/joint_refine.h"

#include <mrpt/containers/yaml.h>
#include <mrpt/graphs/CNetworkOfPoses.h>
#include <mrpt/graphslam/levmarq.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>

namespace coopmap::merge {
using mrpt::poses::CPose2D;

namespace {

mrpt::poses::CPosePDFGaussianInf edge(const CPose2D& mean, double sigma_xy, double sigma_phi) {
    mrpt::poses::CPosePDFGaussianInf e;
    e.mean = mean;
    e.cov_inv.setZero();
    e.cov_inv(0, 0) = e.cov_inv(1, 1) = 1 / (sigma_xy * sigma_xy);
    e.cov_inv(2, 2) = 1 / (sigma_phi * sigma_phi);
    return e;
}

double turn(const CPose2D& d) { return std::abs(std::remainder(d.phi(), 2 * M_PI)); }

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

}  // namespace

JointRefinement refineJointly(const std::vector<std::vector<CPose2D>>& T_map_keyframe,
                              const std::vector<std::optional<CPose2D>>& T_global_map,
                              const std::vector<KeyframeLink>& links,
                              int root,
                              const RefineParams& p) {
    const std::size_t n = T_map_keyframe.size();
    if (T_global_map.size() != n)
        throw std::invalid_argument("refineJointly: " + std::to_string(n) + " robots but " +
                                    std::to_string(T_global_map.size()) + " global frames");
    if (root < 0 || static_cast<std::size_t>(root) >= n || !T_global_map[root])
        throw std::invalid_argument("refineJointly: the root robot is not in the global frame");
    for (const auto& l : links)
        if (l.ra < 0 || l.rb < 0 || static_cast<std::size_t>(l.ra) >= n ||
            static_cast<std::size_t>(l.rb) >= n || l.ka < 0 || l.kb < 0 ||
            static_cast<std::size_t>(l.ka) >= T_map_keyframe[l.ra].size() ||
            static_cast<std::size_t>(l.kb) >= T_map_keyframe[l.rb].size() || l.ra == l.rb)
            throw std::invalid_argument("refineJointly: a link to an unknown keyframe");

    JointRefinement out;
    // The rigid merge's poses.
    out.T_global_keyframe.resize(n);
    for (std::size_t r = 0; r < n; ++r)
        if (T_global_map[r])
            for (const auto& P : T_map_keyframe[r])
                out.T_global_keyframe[r].push_back(*T_global_map[r] + P);

    // Links between merged robots.
    std::vector<const KeyframeLink*> kept;
    for (const auto& l : links)
        if (T_global_map[l.ra] && T_global_map[l.rb]) kept.push_back(&l);
    const std::size_t offered = kept.size();

    // Own loops, per robot: per keyframe the nearest later one in its map within loop_distance
    // and loop_heading, at least loop_min_gap keyframes on (they do not depend on the links).
    std::vector<std::vector<std::pair<std::size_t, std::size_t>>> loops(n);
    for (std::size_t r = 0; r < n && p.loop_distance > 0; ++r) {
        if (!T_global_map[r]) continue;
        const auto& M = T_map_keyframe[r];
        for (std::size_t k = 0; k < M.size(); ++k) {
            std::optional<std::size_t> best;
            double best_d = p.loop_distance;
            for (std::size_t j = k + static_cast<std::size_t>(p.loop_min_gap); j < M.size(); ++j) {
                const double d = std::hypot(M[j].x() - M[k].x(), M[j].y() - M[k].y());
                if (d < best_d && turn(M[j] - M[k]) < p.loop_heading) {
                    best = j;
                    best_d = d;
                }
            }
            if (best) loops[r].emplace_back(k, *best);
        }
    }

    // The graph over the robots joined to the root through `ls`: node = offset[r] + k.
    std::vector<std::size_t> offset(n, 0);
    for (std::size_t r = 1; r < n; ++r) offset[r] = offset[r - 1] + T_map_keyframe[r - 1].size();
    const auto id = [&](std::size_t r, std::size_t k) {
        return static_cast<mrpt::graphs::TNodeID>(offset[r] + k);
    };
    const auto residual = [&](const std::vector<std::vector<CPose2D>>& P, const KeyframeLink& l) {
        const CPose2D predicted = P[l.ra][l.ka] + l.T_a_b;
        return std::hypot(predicted.x() - P[l.rb][l.kb].x(), predicted.y() - P[l.rb][l.kb].y());
    };
    // Robot pairs with fewer than min_links links are not joined.
    const auto prune = [&](std::vector<const KeyframeLink*>& ls) {
        std::map<std::pair<int, int>, std::size_t> count;
        for (const auto* l : ls) ++count[{std::min(l->ra, l->rb), std::max(l->ra, l->rb)}];
        std::erase_if(ls, [&](const KeyframeLink* l) {
            return count[{std::min(l->ra, l->rb), std::max(l->ra, l->rb)}] <
                   static_cast<std::size_t>(p.min_links);
        });
    };
    std::vector<bool> in(n, false);
    const auto solve = [&](std::vector<const KeyframeLink*>& ls) {
        prune(ls);
        in.assign(n, false);
        in[static_cast<std::size_t>(root)] = true;
        for (bool grew = true; grew;) {
            grew = false;
            for (const auto* l : ls)
                if (in[l->ra] != in[l->rb]) in[l->ra] = in[l->rb] = grew = true;
        }
        std::erase_if(ls, [&](const KeyframeLink* l) { return !in[l->ra]; });
        std::vector<std::vector<CPose2D>> P = out.T_global_keyframe;
        if (ls.empty()) return P;
        mrpt::graphs::CNetworkOfPoses2DInf graph;
        graph.root = id(static_cast<std::size_t>(root), 0);
        out.own_loops = 0;
        for (std::size_t r = 0; r < n; ++r) {
            if (!in[r]) continue;
            const auto& M = T_map_keyframe[r];
            for (std::size_t k = 0; k < M.size(); ++k) graph.nodes[id(r, k)] = P[r][k];
            // The chain.
            for (std::size_t k = 0; k + 1 < M.size(); ++k) {
                const CPose2D d = M[k + 1] - M[k];
                const double len = d.norm();
                graph.insertEdge(id(r, k),
                                 id(r, k + 1),
                                 edge(d,
                                      p.step_sigma + p.step_drift * len,
                                      p.step_sigma_rotation + p.step_drift_rotation * len));
            }
            for (const auto& [k, j] : loops[r]) {
                graph.insertEdge(
                    id(r, k), id(r, j), edge(M[j] - M[k], p.link_sigma, p.link_sigma_rotation));
                ++out.own_loops;
            }
        }
        for (const auto* l : ls) {
            auto e = edge(l->T_a_b, p.link_sigma, p.link_sigma_rotation);
            if (l->covariance) {
                Eigen::Matrix3d cov = p.link_covariance_scale * *l->covariance;
                cov(0, 0) += p.link_sigma * p.link_sigma;
                cov(1, 1) += p.link_sigma * p.link_sigma;
                cov(2, 2) += p.link_sigma_rotation * p.link_sigma_rotation;
                e.cov_inv = mrpt::math::CMatrixDouble33(Eigen::Matrix3d(cov.inverse()));
            }
            graph.insertEdge(id(static_cast<std::size_t>(l->ra), static_cast<std::size_t>(l->ka)),
                             id(static_cast<std::size_t>(l->rb), static_cast<std::size_t>(l->kb)),
                             e);
        }
        mrpt::graphslam::TResultInfoSpaLevMarq info;
        mrpt::containers::yaml extra = mrpt::containers::yaml::Map();
        extra["max_iterations"] = 100;
        mrpt::graphslam::optimize_graph_spa_levmarq(graph, info, nullptr, extra);
        out.iterations += static_cast<int>(info.num_iters);
        for (std::size_t r = 0; r < n; ++r)
            if (in[r])
                for (std::size_t k = 0; k < T_map_keyframe[r].size(); ++k)
                    P[r][k] = graph.nodes.at(id(r, k));
        return P;
    };

    // Maps that already agree within the links' noise are not bent.
    if (!kept.empty() && p.min_link_rms > 0) {
        double se = 0;
        for (const auto* l : kept) se += std::pow(residual(out.T_global_keyframe, *l), 2);
        const double rms = std::sqrt(se / static_cast<double>(kept.size()));
        if (rms < p.min_link_rms) {
            out.link_rms_before = out.link_rms_after = rms;
            out.note = "the maps agree with the rigid merge within the links' noise (link RMS " +
                       std::to_string(rms) + " m < min_link_rms)";
            return out;
        }
    }
    // Solve with every link; drop the links the solution disagrees with (a wrong ICP), solve
    // again.
    auto P = solve(kept);
    if (!kept.empty()) {
        std::vector<double> res;
        for (const auto* l : kept) res.push_back(residual(P, *l));
        const double limit = std::max(p.outlier_factor * median(res), p.min_outlier);
        std::vector<const KeyframeLink*> ok;
        for (std::size_t k = 0; k < kept.size(); ++k)
            if (res[k] <= limit) ok.push_back(kept[k]);
        if (ok.size() < kept.size()) {
            kept = std::move(ok);
            P = solve(kept);
        }
    }
    out.links_used = kept.size();
    out.links_dropped = offered - kept.size();
    for (std::size_t k = 0; k < links.size(); ++k)
        if (std::find(kept.begin(), kept.end(), &links[k]) == kept.end()) out.dropped.push_back(k);
    if (kept.empty()) {
        out.note = "no overlap links between merged robots";
        out.own_loops = 0;
        return out;
    }
    double se0 = 0, se1 = 0;
    for (const auto* l : kept) {
        se0 += std::pow(residual(out.T_global_keyframe, *l), 2);
        se1 += std::pow(residual(P, *l), 2);
    }
    out.link_rms_before = std::sqrt(se0 / static_cast<double>(kept.size()));
    out.link_rms_after = std::sqrt(se1 / static_cast<double>(kept.size()));
    for (std::size_t r = 0; r < n; ++r) {
        if (!in[r]) continue;
        for (std::size_t k = 0; k + 1 < T_map_keyframe[r].size(); ++k) {
            const CPose2D d0 = out.T_global_keyframe[r][k + 1] - out.T_global_keyframe[r][k];
            const CPose2D d1 = P[r][k + 1] - P[r][k];
            out.max_step_change = std::max(out.max_step_change, std::abs(d1.norm() - d0.norm()));
            out.max_turn_change = std::max(out.max_turn_change, turn(d1 - d0));
        }
    }
    out.T_global_keyframe = std::move(P);
    out.applied = true;
    return out;
}

CPose2D correctionAt(const std::vector<double>& times,
                     const std::vector<CPose2D>& corrections,
                     double t) {
    if (times.empty() || times.size() != corrections.size())
        throw std::invalid_argument(
            "correctionAt: times and corrections differ in size or are "
            "empty");
    if (t <= times.front()) return corrections.front();
    if (t >= times.back()) return corrections.back();
    const auto it = std::upper_bound(times.begin(), times.end(), t);
    const auto k = static_cast<std::size_t>(it - times.begin());
    const double s = (t - times[k - 1]) / std::max(1e-12, times[k] - times[k - 1]);
    const CPose2D& c0 = corrections[k - 1];
    const CPose2D& c1 = corrections[k];
    return CPose2D(c0.x() + s * (c1.x() - c0.x()),
                   c0.y() + s * (c1.y() - c0.y()),
                   c0.phi() + s * std::remainder(c1.phi() - c0.phi(), 2 * M_PI));
}

}  // namespace coopmap::merge
