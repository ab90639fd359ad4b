// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/frame_analysis.h"

#include <algorithm>
#include <cmath>

namespace coopmap::viewer {

std::vector<io::ColoredPoint> keyframeCloud(const core::Keyframe& kf) {
    std::vector<io::ColoredPoint> out;
    if (const auto* scan = std::get_if<core::ScanFrame>(&kf.data)) {
        for (const auto& p : scan->points())
            out.push_back(
                {Eigen::Vector3f(static_cast<float>(p.x()), static_cast<float>(p.y()), 0.f),
                 {30, 90, 200}});
        return out;
    }
    const auto& pts = std::get<core::LidarFrame>(kf.data).points;
    out.reserve(pts.size());
    // Colour by height over the frame's 2nd..98th percentile.
    std::vector<float> z;
    z.reserve(pts.size());
    for (const auto& p : pts) z.push_back(p.z);
    if (z.empty()) return out;
    auto sorted = z;
    const auto q = [&](double f) {
        const auto k = static_cast<std::size_t>(f * static_cast<double>(sorted.size() - 1));
        std::nth_element(
            sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
        return sorted[k];
    };
    const float lo = q(0.02), hi = q(0.98);
    for (const auto& p : pts) {
        const float u = hi > lo ? std::clamp((p.z - lo) / (hi - lo), 0.f, 1.f) : 0.5f;
        out.push_back({Eigen::Vector3f(p.x, p.y, p.z), apps::heatmapColour(u, 0.f, 1.f)});
    }
    return out;
}

apps::RgbImage drawFrameAnalysis(const core::Keyframe& kf,
                                 const FrameAnalysis& a,
                                 const apps::AllParams& params,
                                 int side) {
    return apps::drawKeyframeFeatures(kf,
                                      a.features,
                                      a.extraction.clusters,
                                      params.extraction.window_half_size,
                                      params.fitting.canonical_size,
                                      side);
}

}  // namespace coopmap::viewer
