// SPDX-License-Identifier: BSD-3-Clause
// A 64-bit key of the voxel holding a point (private to localmap).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>

namespace coopmap::localmap::detail {

/// The voxel of p for voxels of size 1 / inv: 21 bits per axis (+-2^20 voxels).
inline std::uint64_t voxelKey(const Eigen::Vector3f& p, float inv) {
    const auto q = [inv](float v) {
        return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv)) +
                                          (1 << 20)) &
               0x1FFFFF;
    };
    return (q(p.x()) << 42) | (q(p.y()) << 21) | q(p.z());
}

}  // namespace coopmap::localmap::detail
