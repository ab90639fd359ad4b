// SPDX-License-Identifier: BSD-3-Clause
// Loop closure for the 2D path: a pose graph over keyscan nodes (beyond the paper, see
// doc/localmap.md "Loop closure (2D path)").
#pragma once

#include <coopmap/localmap/params.h>
#include <mrpt/poses/CPose2D.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace coopmap::localmap {

/// Pose graph of the 2D local map. Nodes are keyscans (one every loop_node_distance /
/// loop_node_rotation) with their scan points; consecutive nodes are tied by odometry edges.
/// Every loop_check_every metres the nearest old node (passed at least loop_min_path ago, within
/// a radius that grows with the path travelled since the last closure) is tried: the recent
/// submap is aligned by point-to-line ICP to the old node's submap. A closure that fits (inlier
/// share, residual, constrained in both translation directions) is only accepted once a second,
/// later one agrees with it (the loop of the two closures and the odometry between them is
/// near the identity); then both become edges and the graph is optimised with
/// mrpt::graphslam::optimize_graph_spa_levmarq.
class LoopClosure2D {
public:
    explicit LoopClosure2D(const ScanOdometry2DParams& params);
    ~LoopClosure2D();
    LoopClosure2D(const LoopClosure2D&) = delete;
    LoopClosure2D& operator=(const LoopClosure2D&) = delete;

    /// Offers a keyscan: `T_map_robot` is the current estimate (in the frame of the graph as
    /// last optimised), `points_robot` its scan points, `path` the path travelled [m],
    /// `covariance` the scan-to-map ICP covariance (x, y, phi). It becomes a node if far enough
    /// from the last one. Returns true when the graph was optimised: node poses changed, and
    /// poses estimated before are mapped to the new ones by correct().
    bool addKeyscan(const mrpt::poses::CPose2D& T_map_robot,
                    const std::vector<Eigen::Vector2d>& points_robot,
                    double path,
                    const Eigen::Matrix3d& covariance);

    /// The final batch pass (loop_final_rounds > 0; see ScanOdometry2DParams): after the last
    /// keyscan, every node is matched against the old nodes near it in the optimised graph, the
    /// verified matches that agree with the graph or with each other become edges, and the graph
    /// is re-optimised; repeated per round. Returns true if the graph changed.
    bool finalPass();

    /// A pose estimated before the last optimisation, at path `path`, in the optimised frame
    /// (moved with the last node taken at or before that path).
    [[nodiscard]] mrpt::poses::CPose2D correct(const mrpt::poses::CPose2D& old_pose,
                                               double path) const;

    [[nodiscard]] std::size_t nodes() const;
    [[nodiscard]] const mrpt::poses::CPose2D& nodePose(std::size_t i) const;
    [[nodiscard]] double nodePath(std::size_t i) const;
    /// The odometry edge from node i-1 to node i (its relative pose when node i was added).
    [[nodiscard]] const mrpt::poses::CPose2D& nodeIncrement(std::size_t i) const;
    /// Index of the last node taken at or before `path`.
    [[nodiscard]] std::size_t anchor(double path) const;

    /// Counters: closures that passed the ICP checks, accepted ones, optimisations.
    struct Stats {
        int candidates = 0, verified = 0, accepted = 0, optimisations = 0;
        int final_candidates = 0, final_accepted = 0;  ///< of the final pass
    };
    [[nodiscard]] const Stats& stats() const;

    /// One closure attempt (for loops.csv): the nodes, the ICP's fit and what became of it.
    struct Attempt {
        double path = 0, old_path = 0;    ///< [m] path at the current and at the old node
        double distance = 0, radius = 0;  ///< [m] estimated distance of the nodes, search radius
        double inliers = 0, rms = 0, min_constraint = 0;
        mrpt::poses::CPose2D correction;  ///< ICP result relative to the current estimate
        int outcome = 0;  ///< 0: refused by the fit, 1: fits, unconfirmed, 2: accepted
        int round = 0;    ///< 0: online; k: round k of the final pass
    };
    [[nodiscard]] const std::vector<Attempt>& attempts() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace coopmap::localmap
