// SPDX-License-Identifier: BSD-3-Clause
// Ground truth for scoring: which structures a keyframe sees, with the paper's type, and which
// keyframes of two robots overlap.
#pragma once

#include <coopmap/sim/geometry.h>
#include <coopmap/sim/lidar.h>
#include <coopmap/sim/params.h>

#include <Eigen/Geometry>
#include <array>
#include <vector>

namespace coopmap::sim {

/// Consecutive segments first..last of one piece of a wall (last < first: a closed wall's run
/// wraps).
struct WallRun {
    int structure = -1, piece = -1, first_part = -1, last_part = -1;
};

/// A structure (or, for a wall, one run of consecutive segments) that a keyframe sees.
struct VisibleStructure {
    int structure = -1;  ///< index into SceneGeometry::structures
    StructureType type = StructureType::WallLine;
    int piece = -1;  ///< walls: the piece (between openings) and its segments [first, last]
    int first_part = -1, last_part = -1;
    int cells = 0;  ///< 2D cells of hits (TruthParams::cell_size) on it
    int faces = 0;  ///< rectangular columns: vertical faces seen (>= 2 cells each); one
                    ///< face alone looks like a short line to the fitting
    /// walls: runs of other walls joined to this one at a seen common vertex (one feature)
    std::vector<WallRun> joined;
};

/// The structures a turn sees: hits between z_min and z_max above the floor and within the x/y
/// window around the sensor (in its yaw frame, as eq. 7), counted in 2D cells. A wall segment is
/// seen with min_cells cells; consecutive seen segments of a wall form one feature whose type is
/// l_w (no foot), p_f (one vertex with an angle in the corner range) or p_F (several). Runs of
/// two different walls whose ends meet (within wall_join_distance) join the same way when both
/// are seen near that vertex: the scene's files model an L as two polylines. A wall ending on
/// another's face (a T, join_tees) joins that wall's run when the run is seen on one side of the
/// junction only and up to it (the slice shows one corner). Beams and
/// clutter are not listed (the method must ignore them).
[[nodiscard]] std::vector<VisibleStructure> visibleStructures(
    const LidarTurn& turn,
    const SceneGeometry& geometry,
    const Eigen::Isometry3d& T_world_sensor,
    const TruthParams& params);

/// The attribute vector G = [l_w, a_w, p_f, p_F, a_c, r_c] of the visible structures.
[[nodiscard]] std::array<int, 6> attributeVector(const std::vector<VisibleStructure>& visible);

/// A pair of keyframes of two robots closer than the overlap distance.
struct OverlapPair {
    int keyframe_a = 0, keyframe_b = 0;  ///< keyframe indices
    double distance = 0;                 ///< [m] between the sensor positions (2D)
};

/// Every keyframe pair (a from `a`, b from `b`) with positions closer than `max_distance`.
[[nodiscard]] std::vector<OverlapPair> overlapPairs(const std::vector<Eigen::Vector2d>& a,
                                                    const std::vector<Eigen::Vector2d>& b,
                                                    double max_distance);

}  // namespace coopmap::sim
