// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/refine.h"

#include <algorithm>
#include <stdexcept>

#include "coopmap/viewer/frame_analysis.h"

namespace coopmap::viewer {
using mrpt::poses::CPose2D;

std::vector<Eigen::Vector2d> submapPoints2D(const RobotData& robot,
                                            int centre,
                                            int radius,
                                            const apps::AllParams& params) {
    const int n = static_cast<int>(robot.keyframes.size());
    if (centre < 0 || centre >= n) return {};
    // The window's descriptors, then the same submap as the merge builds.
    const int lo = std::max(0, centre - radius), hi = std::min(n - 1, centre + radius);
    std::vector<similarity::KeyframeDescriptor> window;
    for (int k = lo; k <= hi; ++k)
        window.push_back(
            analyzeKeyframe(robot.keyframes[static_cast<std::size_t>(k)], params).descriptor);
    return similarity::submapPoints(window, static_cast<std::size_t>(centre - lo), radius);
}

RefineResult refineTransform(std::span<const Eigen::Vector2d> points_a,
                             std::span<const Eigen::Vector2d> points_b,
                             const CPose2D& initial,
                             const similarity::IcpEvalParams& params) {
    if (points_a.empty() || points_b.empty())
        throw std::invalid_argument("refineTransform: a keyframe has no structure points");
    const registration::LineMap2D map_a({points_a.begin(), points_a.end()});
    const registration::LineMap2D map_b({points_b.begin(), points_b.end()});
    RefineResult r;
    r.icp = registration::alignPointToLine(map_a, points_b, initial, params.settings());
    r.T_a_b = r.icp.pose;
    const auto ab =
        registration::scoreAlignment(map_a, points_b, r.T_a_b, params.score_match_distance);
    const auto ba =
        registration::scoreAlignment(map_b, points_a, -r.T_a_b, params.score_match_distance);
    r.score = 0.5 * (ab.mean_squared + ba.mean_squared);
    r.matched_fraction = std::min(ab.matched_fraction, ba.matched_fraction);
    return r;
}

}  // namespace coopmap::viewer
