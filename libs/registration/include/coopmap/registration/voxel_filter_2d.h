// SPDX-License-Identifier: BSD-3-Clause
// Thinning of 2D point sets to one point per grid cell, shared by the 2D local map, its loop
// closure and the similarity stage's submaps.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace coopmap::registration {

/// The centroid of the points in each `voxel` x `voxel` cell (cells aligned to the origin), in
/// the order of each cell's first point; `voxel` <= 0 returns the points as they are.
[[nodiscard]] std::vector<Eigen::Vector2d> voxelCentroids(const std::vector<Eigen::Vector2d>& pts,
                                                          double voxel);

}  // namespace coopmap::registration
