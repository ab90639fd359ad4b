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
    std::vector<Eigen::Vector2d> out;
    const int n = static_cast<int>(robot.keyframes.size());
    if (centre < 0 || centre >= n) return out;
    const CPose2D T_map_c(robot.keyframes[static_cast<std::size_t>(centre)].T_map_sensor);
    for (int k = std::max(0, centre - radius); k <= std::min(n - 1, centre + radius); ++k) {
        const auto& kf = robot.keyframes[static_cast<std::size_t>(k)];
        const auto a = analyzeKeyframe(kf, params);
        const CPose2D T_c_k = CPose2D(kf.T_map_sensor) - T_map_c;
        for (const auto& p : a.descriptor.points) {
            const auto q = T_c_k.composePoint(mrpt::math::TPoint2D(p.x(), p.y()));
            out.emplace_back(q.x, q.y);
        }
    }
    return out;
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
