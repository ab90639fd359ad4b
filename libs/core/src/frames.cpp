// SPDX-License-Identifier: BSD-3-Clause
#include <algorithm>
#include <cmath>

#include "coopmap/core/lidar_frame.h"
#include "coopmap/core/scan_frame.h"

namespace coopmap::core {

double LidarFrame::duration() const {
    float t = 0;
    for (const auto& p : points) t = std::max(t, p.time);
    return t;
}

double ScanFrame::angleIncrement() const {
    return ranges.size() > 1 ? aperture / static_cast<double>(ranges.size() - 1) : 0.0;
}

std::vector<Eigen::Vector2d> ScanFrame::points() const {
    std::vector<Eigen::Vector2d> out;
    out.reserve(ranges.size());
    const double inc = angleIncrement();
    for (std::size_t i = 0; i < ranges.size(); ++i) {
        if (i < valid.size() && !valid[i]) continue;
        const double a = angle_start + inc * static_cast<double>(i);
        out.emplace_back(ranges[i] * std::cos(a), ranges[i] * std::sin(a));
    }
    return out;
}

}  // namespace coopmap::core
