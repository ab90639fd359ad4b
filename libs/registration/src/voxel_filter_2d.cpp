// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/registration/voxel_filter_2d.h"

#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace coopmap::registration {

std::vector<Eigen::Vector2d> voxelCentroids(const std::vector<Eigen::Vector2d>& pts, double voxel) {
    if (voxel <= 0 || pts.empty()) return pts;
    std::unordered_map<std::uint64_t, std::size_t> cell_of;
    cell_of.reserve(pts.size());
    std::vector<Eigen::Vector2d> sum;
    std::vector<int> count;
    for (const auto& p : pts) {
        const auto x = static_cast<std::int32_t>(std::floor(p.x() / voxel));
        const auto y = static_cast<std::int32_t>(std::floor(p.y() / voxel));
        const std::uint64_t key =
            (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) |
            static_cast<std::uint32_t>(y);
        const auto [it, fresh] = cell_of.try_emplace(key, sum.size());
        if (fresh) {
            sum.push_back(p);
            count.push_back(1);
        } else {
            sum[it->second] += p;
            ++count[it->second];
        }
    }
    for (std::size_t k = 0; k < sum.size(); ++k) sum[k] /= count[k];
    return sum;
}

}  // namespace coopmap::registration
