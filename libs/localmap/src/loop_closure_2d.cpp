// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/loop_closure_2d.h"

#include <coopmap/registration/icp_2d.h>
#include <coopmap/registration/voxel_filter_2d.h>
#include <mrpt/graphs/CNetworkOfPoses.h>
#include <mrpt/graphslam/levmarq.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <unordered_set>

namespace coopmap::localmap {
using mrpt::poses::CPose2D;

namespace {
double angleDiff(double a, double b) { return std::remainder(a - b, 2 * M_PI); }

mrpt::math::CMatrixDouble33 information(const Eigen::Matrix3d& cov) {
    return mrpt::math::CMatrixDouble33(Eigen::Matrix3d(cov.inverse()));
}
}  // namespace

struct LoopClosure2D::Impl {
    ScanOdometry2DParams params;
    struct Node {
        CPose2D pose, before;  // current estimate; estimate before the last optimisation
        CPose2D increment;     // odometry edge from the previous node
        double path = 0;
        std::vector<Eigen::Vector2d> points;  // robot frame
    };
    std::vector<Node> nodes;
    struct Closure {
        std::size_t old_node, new_node;
        CPose2D T_old_new;  // measured
        Eigen::Matrix3d covariance;
        bool accepted = false;
    };
    std::vector<Closure> recent;  // closures within loop_pending_path (pending or accepted)
    mrpt::graphs::CNetworkOfPoses2DInf graph;
    double last_check = -1e9, last_closure = 0;
    Stats stats;
    std::vector<Attempt> attempts;

    explicit Impl(const ScanOdometry2DParams& p) : params(p) { graph.root = 0; }

    /// Points of the nodes whose path lies in [from, to], in the map frame, voxelised.
    std::vector<Eigen::Vector2d> submap(double from, double to) const {
        std::vector<Eigen::Vector2d> all;
        for (const auto& n : nodes) {
            if (n.path < from || n.path > to) continue;
            for (const auto& p : n.points) {
                const auto q = n.pose.composePoint(mrpt::math::TPoint2D(p.x(), p.y()));
                all.emplace_back(q.x, q.y);
            }
        }
        return registration::voxelCentroids(all, params.map_voxel);
    }

    /// Loop error of two closures a, b with the estimates between their ends.
    bool consistent(const Closure& a, const Closure& b) const {
        const auto& P = [this](std::size_t i) -> const CPose2D& { return nodes[i].pose; };
        const CPose2D T_new_new = P(b.new_node) - P(a.new_node);  // a.new -> b.new
        const CPose2D T_old_old = P(a.old_node) - P(b.old_node);  // b.old -> a.old
        const CPose2D e = a.T_old_new + T_new_new + (-b.T_old_new) + T_old_old;
        const double between = std::abs(nodes[b.new_node].path - nodes[a.new_node].path) +
                               std::abs(nodes[b.old_node].path - nodes[a.old_node].path);
        return std::hypot(e.x(), e.y()) <= params.loop_consistency_xy + 0.01 * between &&
               std::abs(e.phi()) <= params.loop_consistency_yaw;
    }

    void addLoopEdge(Closure& c) {
        c.accepted = true;
        Eigen::Matrix3d cov = c.covariance;
        cov(0, 0) += params.loop_sigma_xy * params.loop_sigma_xy;
        cov(1, 1) += params.loop_sigma_xy * params.loop_sigma_xy;
        cov(2, 2) += params.loop_sigma_yaw * params.loop_sigma_yaw;
        mrpt::poses::CPosePDFGaussianInf edge;
        edge.mean = c.T_old_new;
        edge.cov_inv = information(cov);
        graph.insertEdge(c.old_node, c.new_node, edge);
        ++stats.accepted;
    }

    void optimise() {
        for (auto& n : nodes) n.before = n.pose;
        for (std::size_t i = 0; i < nodes.size(); ++i) graph.nodes[i] = nodes[i].pose;
        mrpt::graphslam::TResultInfoSpaLevMarq info;
        mrpt::containers::yaml extra;
        extra["max_iterations"] = 30;
        mrpt::graphslam::optimize_graph_spa_levmarq(graph, info, nullptr, extra);
        for (std::size_t i = 0; i < nodes.size(); ++i) nodes[i].pose = graph.nodes[i];
        ++stats.optimisations;
    }

    /// A verified (or refused) match of node `cur`'s submap against old node `best`'s.
    struct Match {
        registration::Icp2DResult r;
        bool fits = false;
        Closure closure;
    };

    /// ICP of the submap of the nodes with path in [new_from, new_to] (expressed in node cur's
    /// frame) against the submap of the nodes with path in [old_from, old_to] around node `best`,
    /// from cur's estimate; nullopt when a submap has too few points. `radius` bounds how far the
    /// result may move from the estimate (plus the first gate `gate`).
    std::optional<Match> match(std::size_t cur,
                               std::size_t best,
                               double new_from,
                               double new_to,
                               double old_from,
                               double old_to,
                               double radius,
                               double gate) const {
        const Node& n = nodes[cur];
        const Node& old = nodes[best];
        const auto old_pts = submap(old_from, old_to);
        auto new_pts_map = submap(new_from, new_to);
        if (old_pts.size() < 30 || new_pts_map.size() < 30) return std::nullopt;
        std::vector<Eigen::Vector2d> new_pts;
        new_pts.reserve(new_pts_map.size());
        const CPose2D inv = -n.pose;
        for (const auto& p : new_pts_map) {
            const auto q = inv.composePoint(mrpt::math::TPoint2D(p.x(), p.y()));
            new_pts.emplace_back(q.x, q.y);
        }
        const registration::LineMap2D map(old_pts);
        registration::Icp2DSettings settings;
        settings.max_iterations = 50;
        settings.max_distance_start = std::max(gate, params.icp_max_distance_end);
        settings.max_distance_end = params.icp_max_distance_end;
        settings.huber = params.icp_huber;
        // Corridor closures (allowed with loop_degenerate_closures): the unconstrained direction
        // is held at the estimate by a weak prior and left out of the edge (large variance).
        const bool corridors = params.loop_degenerate_closures;
        if (corridors) {
            settings.degenerate_min_points = params.loop_min_constraint;
            settings.prior_information.diagonal() << 1 / (radius * radius), 1 / (radius * radius),
                1 / std::pow(params.loop_yaw_search + 0.5, 2);
        }
        const auto fits = [&](const registration::Icp2DResult& x) {
            return x.inlier_fraction >= params.loop_min_inliers && x.rms <= params.loop_max_rms &&
                   (x.min_constraint >= params.loop_min_constraint ||
                    (corridors && x.min_constraint >= 0)) &&
                   x.pose.distanceTo(n.pose) <= radius + gate;
        };
        Match m;
        m.r = registration::alignPointToLine(map, new_pts, n.pose, settings);
        // The estimate may be off in yaw by more than the ICP's basin (a single-scan failure
        // since the old node was passed): retry from rotated starts, keep the best fit.
        if (!fits(m.r) && params.loop_yaw_search > 0) {
            const int steps = static_cast<int>(
                std::floor(params.loop_yaw_search / params.loop_yaw_search_step + 1e-9));
            for (int k = -steps; k <= steps; ++k) {
                if (k == 0) continue;
                const CPose2D start(
                    n.pose.x(), n.pose.y(), n.pose.phi() + k * params.loop_yaw_search_step);
                const auto rk = registration::alignPointToLine(map, new_pts, start, settings);
                if (fits(rk) && (!fits(m.r) || rk.inlier_fraction > m.r.inlier_fraction)) m.r = rk;
            }
        }
        m.fits = fits(m.r);
        if (!m.fits) return m;
        Eigen::Matrix3d cov = m.r.covariance;
        if (!cov.allFinite()) cov = Eigen::Matrix3d::Identity() * 1e6;
        if (m.r.min_constraint < params.loop_min_constraint) {
            // The weak direction of the translation (largest variance) gets the search radius'
            // variance: the closure says nothing along a corridor's axis.
            const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov.topLeftCorner<2, 2>());
            const Eigen::Vector2d u = es.eigenvectors().col(1);
            cov.topLeftCorner<2, 2>() += radius * radius * 100 * u * u.transpose();
        }
        // In the old node's frame (the edge's), rotate the map-frame covariance.
        const double c0 = std::cos(old.pose.phi()), s0 = std::sin(old.pose.phi());
        Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
        R.topLeftCorner<2, 2>() << c0, s0, -s0, c0;
        m.closure = Closure{best, cur, m.r.pose - old.pose, R * cov * R.transpose(), false};
        return m;
    }

    Attempt attempt(std::size_t cur,
                    std::size_t best,
                    double distance,
                    double radius,
                    const Match& m,
                    int round) const {
        return {nodes[cur].path,
                nodes[best].path,
                distance,
                radius,
                m.r.inlier_fraction,
                m.r.rms,
                m.r.min_constraint,
                m.r.pose - nodes[cur].pose,
                m.fits ? 1 : 0,
                round};
    }

    /// Tries the nearest old node; returns true if the graph was optimised.
    bool search() {
        const std::size_t cur = nodes.size() - 1;
        const Node& n = nodes[cur];
        recent.erase(std::remove_if(recent.begin(),
                                    recent.end(),
                                    [&](const Closure& c) {
                                        return n.path - nodes[c.new_node].path >
                                               params.loop_pending_path;
                                    }),
                     recent.end());
        const double radius = std::min(
            params.loop_max_search_radius,
            params.loop_search_radius + params.loop_search_radius_per_m * (n.path - last_closure));
        std::size_t best = cur;
        double best_d = radius;
        for (std::size_t i = 0; i < cur; ++i) {
            if (n.path - nodes[i].path < params.loop_min_path) break;  // nodes are in path order
            const double d = nodes[i].pose.distance2DTo(n.pose.x(), n.pose.y());
            if (d < best_d) {
                best_d = d;
                best = i;
            }
        }
        if (best == cur) return false;
        ++stats.candidates;
        const Node& old = nodes[best];
        const double half = params.loop_submap_path;
        const auto m = match(cur,
                             best,
                             n.path - half,
                             n.path,
                             old.path - half,
                             std::min(old.path + half, n.path - params.loop_min_path),
                             radius,
                             params.loop_icp_max_distance_start);
        if (!m) return false;
        attempts.push_back(attempt(cur, best, best_d, radius, *m, 0));
        if (!m->fits) return false;
        ++stats.verified;
        const auto& r = m->r;
        Closure c = m->closure;
        bool accept = false;
        for (auto& o : recent) {
            if (o.new_node == cur || !consistent(o, c)) continue;
            if (!o.accepted) addLoopEdge(o);
            accept = true;
        }
        recent.push_back(c);
        if (!accept) return false;
        addLoopEdge(recent.back());
        attempts.back().outcome = 2;
        last_closure = n.path;
        // Optimise only when the closure disagrees with the estimate noticeably.
        const CPose2D e = r.pose - n.pose;
        if (std::hypot(e.x(), e.y()) < 0.02 && std::abs(e.phi()) < 0.2 * M_PI / 180) return false;
        optimise();
        return true;
    }

    /// Residual of a closure against the current estimate (old node + measurement vs new node).
    CPose2D residual(const Closure& c) const {
        return (nodes[c.old_node].pose + c.T_old_new) - nodes[c.new_node].pose;
    }

    /// One round of the final batch pass; returns true if edges were added and optimised.
    bool finalRound(int round) {
        const double radius = params.loop_final_radius;
        const double half = 0.5 * params.loop_submap_path;
        std::vector<Closure> verified;
        std::vector<std::size_t> attempt_of;
        for (std::size_t cur = 1; cur < nodes.size(); ++cur) {
            const Node& n = nodes[cur];
            // The nearest old node of each stretch within the radius (nodes in path order; a
            // stretch ends where the nodes leave the radius).
            std::vector<std::pair<std::size_t, double>> best;
            bool inside = false;
            for (std::size_t i = 0; i < cur; ++i) {
                if (n.path - nodes[i].path < params.loop_min_path) break;
                const double d = nodes[i].pose.distance2DTo(n.pose.x(), n.pose.y());
                if (d > radius) {
                    inside = false;
                    continue;
                }
                if (!inside)
                    best.emplace_back(i, d);
                else if (d < best.back().second)
                    best.back() = {i, d};
                inside = true;
            }
            for (const auto& [j, d] : best) {
                if (linked.count(key(j, cur))) continue;
                const Node& old = nodes[j];
                ++stats.final_candidates;
                const auto m = match(
                    cur,
                    j,
                    n.path - half,
                    n.path + half,
                    old.path - params.loop_submap_path,
                    std::min(old.path + params.loop_submap_path, n.path - params.loop_min_path),
                    radius,
                    params.loop_final_icp_max_distance_start);
                if (!m) continue;
                attempts.push_back(attempt(cur, j, d, radius, *m, round));
                if (!m->fits) continue;
                verified.push_back(m->closure);
                attempt_of.push_back(attempts.size() - 1);
            }
        }
        // Accept a verified match that agrees with the graph, or with another verified match
        // whose new node is within loop_pending_path.
        std::vector<bool> ok(verified.size(), false);
        for (std::size_t a = 0; a < verified.size(); ++a) {
            const CPose2D e = residual(verified[a]);
            if (std::hypot(e.x(), e.y()) <= params.loop_consistency_xy &&
                std::abs(e.phi()) <= params.loop_consistency_yaw) {
                ok[a] = true;
                continue;
            }
            for (std::size_t b = 0; b < verified.size() && !ok[a]; ++b) {
                if (b == a || verified[b].new_node == verified[a].new_node) continue;
                if (std::abs(nodes[verified[b].new_node].path - nodes[verified[a].new_node].path) >
                    params.loop_pending_path)
                    continue;
                if (consistent(verified[b], verified[a])) ok[a] = true;
            }
        }
        int added = 0;
        for (std::size_t a = 0; a < verified.size(); ++a) {
            if (!ok[a]) continue;
            linked.insert(key(verified[a].old_node, verified[a].new_node));
            addLoopEdge(verified[a]);
            attempts[attempt_of[a]].outcome = 2;
            ++stats.final_accepted;
            ++added;
        }
        if (added == 0) return false;
        optimise();
        return true;
    }

    static std::uint64_t key(std::size_t a, std::size_t b) {
        return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
    }
    std::unordered_set<std::uint64_t> linked;  // (old, new) node pairs with a final-pass edge
};

LoopClosure2D::LoopClosure2D(const ScanOdometry2DParams& params)
    : impl_(std::make_unique<Impl>(params)) {}
LoopClosure2D::~LoopClosure2D() = default;

bool LoopClosure2D::addKeyscan(const CPose2D& T_map_robot,
                               const std::vector<Eigen::Vector2d>& points_robot,
                               double path,
                               const Eigen::Matrix3d& covariance) {
    auto& s = *impl_;
    const auto& p = s.params;
    if (!s.nodes.empty()) {
        const auto& last = s.nodes.back().pose;
        if (T_map_robot.distanceTo(last) < p.loop_node_distance &&
            std::abs(angleDiff(T_map_robot.phi(), last.phi())) < p.loop_node_rotation)
            return false;
    }
    Impl::Node n;
    n.pose = n.before = T_map_robot;
    n.path = path;
    n.points = points_robot;
    const std::size_t id = s.nodes.size();
    s.graph.nodes[id] = T_map_robot;
    if (id > 0) {
        const auto& prev = s.nodes.back();
        n.increment = T_map_robot - prev.pose;
        const double d = std::max(path - prev.path, n.increment.norm());
        const double sxy = p.loop_odometry_sigma_xy * d + 0.005;
        const double syaw =
            p.loop_odometry_sigma_yaw * d + 0.01 * std::abs(n.increment.phi()) + 0.1 * M_PI / 180;
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        cov.diagonal() << sxy * sxy, sxy * sxy, syaw * syaw;
        // The scan-to-map ICP's own uncertainty of the new node (map frame -> previous node's).
        const double c = std::cos(prev.pose.phi()), sn = std::sin(prev.pose.phi());
        Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
        R.topLeftCorner<2, 2>() << c, sn, -sn, c;
        Eigen::Matrix3d icp = R * covariance * R.transpose();
        if (icp.allFinite() && icp.maxCoeff() < 1.0) cov += icp;
        mrpt::poses::CPosePDFGaussianInf edge;
        edge.mean = n.increment;
        edge.cov_inv = information(cov);
        s.graph.insertEdge(id - 1, id, edge);
    }
    s.nodes.push_back(std::move(n));
    if (path - s.last_check < p.loop_check_every) return false;
    s.last_check = path;
    return s.search();
}

bool LoopClosure2D::finalPass() {
    auto& s = *impl_;
    bool changed = false;
    for (int k = 1; k <= s.params.loop_final_rounds; ++k) {
        if (!s.finalRound(k)) break;
        changed = true;
    }
    return changed;
}

CPose2D LoopClosure2D::correct(const CPose2D& old_pose, double path) const {
    if (impl_->nodes.empty()) return old_pose;
    const auto& n = impl_->nodes[anchor(path)];
    return n.pose + (old_pose - n.before);
}

std::size_t LoopClosure2D::anchor(double path) const {
    const auto& nodes = impl_->nodes;
    const auto it = std::upper_bound(
        nodes.begin(), nodes.end(), path, [](double p, const Impl::Node& n) { return p < n.path; });
    return it == nodes.begin() ? 0 : static_cast<std::size_t>(it - nodes.begin() - 1);
}

std::size_t LoopClosure2D::nodes() const { return impl_->nodes.size(); }
const CPose2D& LoopClosure2D::nodePose(std::size_t i) const { return impl_->nodes[i].pose; }
double LoopClosure2D::nodePath(std::size_t i) const { return impl_->nodes[i].path; }
const CPose2D& LoopClosure2D::nodeIncrement(std::size_t i) const {
    return impl_->nodes[i].increment;
}
const LoopClosure2D::Stats& LoopClosure2D::stats() const { return impl_->stats; }
const std::vector<LoopClosure2D::Attempt>& LoopClosure2D::attempts() const {
    return impl_->attempts;
}

}  // namespace coopmap::localmap
