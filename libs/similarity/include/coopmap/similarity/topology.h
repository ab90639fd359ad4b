// SPDX-License-Identifier: BSD-3-Clause
// Topology similarity: the direction filter and the distribution similarity P_dv (eq. 17-21).
#pragma once

#include <coopmap/similarity/descriptor.h>
#include <coopmap/similarity/params.h>

#include <array>

namespace coopmap::similarity {

/// The direction filter (Sec. III-C.2): two frames pass when they have the same set of relation
/// kinds (parallel / perpendicular / oblique) between their line-like features.
[[nodiscard]] inline bool directionCompatible(unsigned kinds_a, unsigned kinds_b) {
    return kinds_a == kinds_b;
}

/// P_dv of a frame pair and how it was reached.
struct DistributionScore {
    double p_dv = 0;                   ///< eq. 21, the best over the four orientations
    int quarter_turns = 0;             ///< B's grid rotated by this x 90 deg CCW (Fig. 9)
    int shift_row = 0, shift_col = 0;  ///< then shifted by this many cells (main-feature alignment)
    double s5x5 = 0, s4x5 = 0, s5x4 = 0, s4x4 = 0;  ///< the four terms at that orientation
};

/// B's grid in its four orientations, computed once per keyframe.
using RotatedGrids = std::array<DistributionGrid, 4>;
[[nodiscard]] RotatedGrids rotations(const DistributionGrid& g);

/// The distribution similarity of A's grid against B's (eq. 17-21): for each orientation of B,
/// B is shifted so that the cells of the two largest features coincide (if enabled), then the
/// 5x5 match (eq. 17), the best one-row (4x5, eq. 18) and one-column (5x4, eq. 19) offset
/// sub-matrix pairings, and the best pairing of two different 4x4 corner sub-matrices (eq. 20;
/// all 12 ordered pairs) are fused with alpha..delta. A cell matches when both hold the same
/// value (empty cells too, if count_empty_cells).
[[nodiscard]] DistributionScore distributionSimilarity(const DistributionGrid& a,
                                                       const RotatedGrids& b,
                                                       const TopologyParams& p);

}  // namespace coopmap::similarity
