// SPDX-License-Identifier: BSD-3-Clause
// PLY point clouds (binary little endian). MRPT's CPointCloud::saveToPlyFile writes a stray
// "element face 0" header line (MRPT_NOTES), so coopmap writes its own.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace coopmap::io {

/// A point with a colour.
struct ColoredPoint {
    Eigen::Vector3f p;
    std::array<std::uint8_t, 3> rgb{200, 200, 200};
};

/// Writes the points atomically as binary PLY with x y z (float) and red green blue (uchar).
void savePly(const std::filesystem::path& path, const std::vector<ColoredPoint>& points);

/// Reads a PLY written by savePly (or any binary little-endian PLY with float x y z first).
[[nodiscard]] std::vector<ColoredPoint> loadPly(const std::filesystem::path& path);

/// One point per `voxel`-sized cube (the centroid of the points in it, the colour of the first).
[[nodiscard]] std::vector<ColoredPoint> voxelDownsample(const std::vector<ColoredPoint>& points,
                                                        double voxel);

}  // namespace coopmap::io
