// SPDX-License-Identifier: BSD-3-Clause
// The two local maps in one (global) frame: robot A's map frame is the global frame, robot B's
// map is placed by a keyframe pair and its T_a_b (match.json) or by merge.json.
#pragma once

#include <coopmap/apps/drawing.h>
#include <coopmap/io/ply.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>

#include <optional>
#include <vector>

namespace coopmap::viewer {

/// T_mapA_mapB implied by keyframe a of A (pose T_mapA_sA), keyframe b of B (T_mapB_sB) and
/// T_a_b (B's levelled sensor frame in A's, a planar transform): the planar parts compose as
/// T_mapA_sA + T_a_b - T_mapB_sB; the height offset puts both sensors at the same height.
[[nodiscard]] mrpt::poses::CPose3D mapTransform(const mrpt::poses::CPose3D& T_mapA_sA,
                                                const mrpt::poses::CPose3D& T_mapB_sB,
                                                const mrpt::poses::CPose2D& T_a_b);

/// The operator's nudge applied to T_a_b: B moved by (dx, dy) and turned by dyaw about A's
/// sensor, in A's levelled sensor frame (the overlap is near it).
[[nodiscard]] mrpt::poses::CPose2D nudged(const mrpt::poses::CPose2D& T_a_b,
                                          double dx,
                                          double dy,
                                          double dyaw);

/// `points` mapped by T_new_old, recoloured with `colour` when given.
[[nodiscard]] std::vector<io::ColoredPoint> transformCloud(
    const std::vector<io::ColoredPoint>& points,
    const mrpt::poses::CPose3D& T_new_old,
    std::optional<apps::Rgb> colour = {});

/// The points more than `margin` above the ground, taken as the 2nd percentile of z (a map's
/// floor hides its walls when two maps are overlaid). Clouds without height spread are kept.
[[nodiscard]] std::vector<io::ColoredPoint> withoutGround(
    const std::vector<io::ColoredPoint>& points, double margin = 0.4);

}  // namespace coopmap::viewer
