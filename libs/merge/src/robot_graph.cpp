// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/merge/robot_graph.h"

#include <coopmap/merge/pair_merge.h>
#include <mrpt/graphs/CNetworkOfPoses.h>
#include <mrpt/graphslam/levmarq.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace coopmap::merge {
using mrpt::poses::CPose2D;

namespace {

/// Poses of a forest: per robot its pose in its tree root's frame (and height), by walking the
/// kept edges.
struct Forest {
    std::vector<int> parent;
    std::vector<std::vector<std::pair<int, const RobotEdge*>>> adj;

    explicit Forest(int n) : parent(static_cast<std::size_t>(n)), adj(static_cast<std::size_t>(n)) {
        std::iota(parent.begin(), parent.end(), 0);
    }
    int find(int x) {
        while (parent[static_cast<std::size_t>(x)] != x)
            x = parent[static_cast<std::size_t>(x)] =
                parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
        return x;
    }
    void add(const RobotEdge& e) {
        adj[static_cast<std::size_t>(e.a)].push_back({e.b, &e});
        adj[static_cast<std::size_t>(e.b)].push_back({e.a, &e});
        parent[static_cast<std::size_t>(find(e.a))] = find(e.b);
    }
    /// Pose (and height) of every robot reachable from `from`, in `from`'s frame.
    void poses(int from, std::vector<std::optional<CPose2D>>& T, std::vector<double>& z) const {
        T.assign(adj.size(), std::nullopt);
        z.assign(adj.size(), 0.0);
        T[static_cast<std::size_t>(from)] = CPose2D();
        std::vector<int> stack{from};
        while (!stack.empty()) {
            const int u = stack.back();
            stack.pop_back();
            for (const auto& [v, e] : adj[static_cast<std::size_t>(u)]) {
                if (T[static_cast<std::size_t>(v)]) continue;
                const auto& Tu = *T[static_cast<std::size_t>(u)];
                if (e->a == u) {
                    T[static_cast<std::size_t>(v)] = Tu + e->T_mapa_mapb;
                    z[static_cast<std::size_t>(v)] = z[static_cast<std::size_t>(u)] + e->z_offset;
                } else {
                    T[static_cast<std::size_t>(v)] = Tu + (-e->T_mapa_mapb);
                    z[static_cast<std::size_t>(v)] = z[static_cast<std::size_t>(u)] - e->z_offset;
                }
                stack.push_back(v);
            }
        }
    }
};

}  // namespace

GlobalFrames joinRobots(int n, std::vector<RobotEdge>& edges, const MergeParams& p) {
    if (n < 1) throw std::invalid_argument("joinRobots: no robots");
    for (const auto& e : edges)
        if (e.a < 0 || e.b < 0 || e.a >= n || e.b >= n || e.a == e.b)
            throw std::invalid_argument("joinRobots: edge between invalid robots");
    std::vector<std::size_t> order(edges.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
        return edges[x].score < edges[y].score;
    });

    // 1. Spanning forest, best edges first; loop-closing edges checked against it.
    Forest forest(n);
    std::vector<const RobotEdge*> loops;
    for (const auto k : order) {
        auto& e = edges[k];
        if (!e.accepted) continue;
        if (forest.find(e.a) != forest.find(e.b)) {
            forest.add(e);
            continue;
        }
        std::vector<std::optional<CPose2D>> T;
        std::vector<double> z;
        forest.poses(e.a, T, z);
        const CPose2D& implied = *T[static_cast<std::size_t>(e.b)];
        if (transformsAgree(e.T_mapa_mapb,
                            implied,
                            e.at_b,
                            p.consistency_translation,
                            p.consistency_rotation)) {
            loops.push_back(&e);
        } else {
            const auto pa =
                e.T_mapa_mapb.composePoint(mrpt::math::TPoint2D(e.at_b.x(), e.at_b.y()));
            const auto pb = implied.composePoint(mrpt::math::TPoint2D(e.at_b.x(), e.at_b.y()));
            std::ostringstream os;
            os << "inconsistent with the other accepted robot pairs: the loop through them "
                  "disagrees by "
               << std::hypot(pa.x - pb.x, pa.y - pb.y) << " m, "
               << std::abs(std::remainder(e.T_mapa_mapb.phi() - implied.phi(), 2 * M_PI)) * 180 /
                      M_PI
               << " deg";
            e.accepted = false;
            e.reason = os.str();
        }
    }

    // 2. Components; the largest (ties: the lowest robot) is the global one.
    GlobalFrames out;
    out.component.assign(static_cast<std::size_t>(n), -1);
    std::vector<std::vector<int>> comps;
    std::vector<bool> seen(static_cast<std::size_t>(n), false);
    for (int r = 0; r < n; ++r) {
        if (seen[static_cast<std::size_t>(r)]) continue;
        std::vector<int> members;
        for (int s = r; s < n; ++s)
            if (forest.find(s) == forest.find(r)) {
                members.push_back(s);
                seen[static_cast<std::size_t>(s)] = true;
            }
        comps.push_back(members);
    }
    std::stable_sort(comps.begin(), comps.end(), [](const auto& x, const auto& y) {
        return x.size() > y.size();
    });
    for (std::size_t c = 0; c < comps.size(); ++c)
        for (const int r : comps[c])
            out.component[static_cast<std::size_t>(r)] = static_cast<int>(c);
    out.root = comps.front().front();
    forest.poses(out.root, out.T_global_robot, out.z_global_robot);
    for (int r = 0; r < n; ++r)
        if (out.component[static_cast<std::size_t>(r)] != 0)
            out.T_global_robot[static_cast<std::size_t>(r)].reset();
    if (loops.empty()) return out;

    // 3. The pose graph over the global component (only loops change anything).
    mrpt::graphs::CNetworkOfPoses2DInf graph;
    graph.root = static_cast<mrpt::graphs::TNodeID>(out.root);
    for (int r = 0; r < n; ++r)
        if (out.T_global_robot[static_cast<std::size_t>(r)])
            graph.nodes[static_cast<mrpt::graphs::TNodeID>(r)] =
                *out.T_global_robot[static_cast<std::size_t>(r)];
    for (const auto& e : edges) {
        if (!e.accepted || out.component[static_cast<std::size_t>(e.a)] != 0) continue;
        mrpt::poses::CPosePDFGaussianInf edge;
        edge.mean = e.T_mapa_mapb;
        // The ICP covariance treats points as independent (optimistic): floor it at 1 cm and
        // 0.1 deg so that no edge is infinitely certain.
        Eigen::Matrix3d cov = e.covariance;
        cov(0, 0) += 1e-4;
        cov(1, 1) += 1e-4;
        cov(2, 2) += std::pow(0.1 * M_PI / 180, 2);
        edge.cov_inv = mrpt::math::CMatrixDouble33(Eigen::Matrix3d(cov.inverse()));
        graph.insertEdge(
            static_cast<mrpt::graphs::TNodeID>(e.a), static_cast<mrpt::graphs::TNodeID>(e.b), edge);
    }
    mrpt::graphslam::TResultInfoSpaLevMarq info;
    mrpt::graphslam::optimize_graph_spa_levmarq(graph, info);
    out.graph_iterations = static_cast<int>(info.num_iters);
    for (const auto& [id, pose] : graph.nodes)
        out.T_global_robot[static_cast<std::size_t>(id)] = pose;
    return out;
}

}  // namespace coopmap::merge
