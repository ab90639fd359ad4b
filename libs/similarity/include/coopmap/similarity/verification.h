// SPDX-License-Identifier: BSD-3-Clause
// Geometric verification of a candidate overlap on the robots' local maps (beyond the paper).
#pragma once

#include <coopmap/similarity/descriptor.h>

#include <limits>
#include <map>
#include <memory>

namespace coopmap::similarity {

/// The points a keyframe's view is judged by: its context cloud if it has one, else the
/// structure points the descriptor was built from.
[[nodiscard]] const std::vector<Eigen::Vector2d>& viewPoints(const KeyframeDescriptor& d);

class ViewGrid;

/// freeSpaceConflict for many candidate pairs of the same two sequences: each robot's view grid
/// around a keyframe is built once and reused.
class ConflictCheck {
public:
    ConflictCheck(std::span<const KeyframeDescriptor> a,
                  std::span<const KeyframeDescriptor> b,
                  int radius,
                  double cell,
                  double margin);
    ~ConflictCheck();
    ConflictCheck(const ConflictCheck&) = delete;
    ConflictCheck& operator=(const ConflictCheck&) = delete;
    /// freeSpaceConflict(a, i, b, j, radius, T_mapa_mapb, cell, margin). Early exit: when B's
    /// points against A's view already conflict more than `stop_above`, that share is returned
    /// (a lower bound of the result) and A's points against B's view are not looked at.
    [[nodiscard]] double operator()(std::size_t i,
                                    std::size_t j,
                                    const mrpt::poses::CPose2D& T_mapa_mapb,
                                    double stop_above = std::numeric_limits<double>::infinity());

private:
    const ViewGrid& grid(bool of_a, std::size_t centre);
    std::span<const KeyframeDescriptor> a_, b_;
    int radius_;
    double cell_, margin_;
    std::map<std::size_t, std::unique_ptr<ViewGrid>> grids_a_, grids_b_;
};

/// How much of cloud B contradicts robot A's view when B's map is placed at T_mapa_mapb: the
/// keyframes of A within `radius` positions of `centre_a` are ray-cast into a grid (a cell that
/// a ray crosses is free, a cell holding a point is occupied); the result is the share of B's
/// points (keyframes within `radius` of `centre_b`) that land in cells A saw free at least
/// twice, with no A point within `margin`, among B's points that land in cells A observed at all.
/// A shift between repeated structures (a garage's bays, a corridor's doors) puts B's walls in
/// A's free space; a right merge does not. 0 when A observed none of B's points. The clouds are
/// the keyframes' viewPoints.
[[nodiscard]] double freeSpaceConflict(std::span<const KeyframeDescriptor> a,
                                       std::size_t centre_a,
                                       std::span<const KeyframeDescriptor> b,
                                       std::size_t centre_b,
                                       int radius,
                                       const mrpt::poses::CPose2D& T_mapa_mapb,
                                       double cell,
                                       double margin);

}  // namespace coopmap::similarity
