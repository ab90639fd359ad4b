// SPDX-License-Identifier: BSD-3-Clause
// n robots (paper Sec. IV-E; METHOD_NOTES D): the accepted pairwise map transforms joined in a
// pose graph so that loops of robots agree; robots without an accepted edge are reported.
#pragma once

#include <coopmap/merge/params.h>
#include <mrpt/poses/CPose2D.h>

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace coopmap::merge {

/// A pairwise result between robots `a` and `b` (indices 0 .. n-1).
struct RobotEdge {
    int a = 0, b = 0;
    bool accepted = false;  ///< in: the pairwise merge succeeded; out: also loop-consistent
    std::string reason;     ///< out: why rejected (empty when accepted)
    mrpt::poses::CPose2D T_mapa_mapb;
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
    double z_offset = 0;  ///< [m] height of B's map origin in A's map (3D maps)
    double score = 0;     ///< [m^2] final submap score (orders the edges: lower first)
    Eigen::Vector2d at_b = Eigen::Vector2d::Zero();  ///< where the overlap is, in B's map
};

/// Where each robot's local map sits in the global frame.
struct GlobalFrames {
    /// T_global_robot per robot; nullopt for robots not connected to the global component.
    std::vector<std::optional<mrpt::poses::CPose2D>> T_global_robot;
    std::vector<double> z_global_robot;  ///< [m] height of each robot's map origin
    std::vector<int> component;          ///< connected component of each robot (0 = global)
    int root = 0;                        ///< the robot whose map frame is the global frame
    int graph_iterations = 0;            ///< Levenberg-Marquardt iterations of the pose graph
};

/// Joins the accepted edges of `n` robots: the edges are taken best score first into a spanning
/// forest; an edge that closes a loop is kept only when it agrees with the forest's transform
/// (consistency_translation / consistency_rotation at its overlap), else it is rejected with the
/// reason. The kept edges are optimised as a pose graph (MRPT SPA Levenberg-Marquardt, inverse
/// covariances as information). The global frame is the map frame of the lowest-numbered robot
/// of the largest connected component.
[[nodiscard]] GlobalFrames joinRobots(int n, std::vector<RobotEdge>& edges, const MergeParams& p);

}  // namespace coopmap::merge
