// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/overlay.h"

#include <algorithm>

namespace coopmap::viewer {
using mrpt::poses::CPose2D;
using mrpt::poses::CPose3D;

CPose3D mapTransform(const CPose3D& T_mapA_sA, const CPose3D& T_mapB_sB, const CPose2D& T_a_b) {
    // MRPT: a - b is inv(b) + a, so the inverse of the last pose is composed explicitly.
    const CPose2D planar = CPose2D(T_mapA_sA) + T_a_b + (-CPose2D(T_mapB_sB));
    return {planar.x(), planar.y(), T_mapA_sA.z() - T_mapB_sB.z(), planar.phi(), 0, 0};
}

CPose2D nudged(const CPose2D& T_a_b, double dx, double dy, double dyaw) {
    return CPose2D(dx, dy, dyaw) + T_a_b;
}

std::vector<io::ColoredPoint> transformCloud(const std::vector<io::ColoredPoint>& points,
                                             const CPose3D& T_new_old,
                                             std::optional<apps::Rgb> colour) {
    std::vector<io::ColoredPoint> out;
    out.reserve(points.size());
    for (const auto& p : points) {
        double x = 0, y = 0, z = 0;
        T_new_old.composePoint(p.p.x(), p.p.y(), p.p.z(), x, y, z);
        out.push_back(
            {Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)),
             colour ? *colour : p.rgb});
    }
    return out;
}

std::vector<io::ColoredPoint> withoutGround(const std::vector<io::ColoredPoint>& points,
                                            double margin) {
    if (points.size() < 10) return points;
    std::vector<float> z;
    z.reserve(points.size());
    for (const auto& p : points) z.push_back(p.p.z());
    const auto k = z.size() / 50;
    std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(k), z.end());
    const double ground = z[k];
    std::vector<io::ColoredPoint> out;
    for (const auto& p : points)
        if (p.p.z() > ground + margin) out.push_back(p);
    return out.empty() ? points : out;
}

}  // namespace coopmap::viewer
