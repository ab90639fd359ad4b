// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/test/room2d.h"

#include <cmath>

namespace coopmap::test {
using mrpt::poses::CPose2D;

std::vector<Segment2D> room2d() {
    const auto poly = [](std::vector<Eigen::Vector2d> v, std::vector<Segment2D>& out) {
        for (std::size_t i = 0; i < v.size(); ++i) out.push_back({v[i], v[(i + 1) % v.size()]});
    };
    std::vector<Segment2D> s;
    poly({{-2, -2}, {10, -2}, {10, 1}, {11.5, 1}, {11.5, 3}, {10, 3}, {10, 6}, {3, 6}, {-2, 4}}, s);
    poly({{4, 1}, {5, 1}, {5, 2}, {4, 2}}, s);
    return s;
}

core::ScanFrame castScan2d(const std::vector<Segment2D>& world,
                           const CPose2D& T_world_sensor,
                           double sigma,
                           std::mt19937& rng) {
    std::normal_distribution<double> noise(0.0, sigma);
    core::ScanFrame scan;
    scan.angle_start = -M_PI / 2;
    scan.aperture = M_PI;
    scan.max_range = 30;
    const int n = 180;
    for (int i = 0; i < n; ++i) {
        const double a = T_world_sensor.phi() + scan.angle_start + scan.aperture * i / (n - 1);
        const Eigen::Vector2d o(T_world_sensor.x(), T_world_sensor.y()),
            d(std::cos(a), std::sin(a));
        double best = scan.max_range;
        for (const auto& seg : world) {
            const Eigen::Vector2d e = seg.b - seg.a;
            const double den = d.x() * e.y() - d.y() * e.x();
            if (std::abs(den) < 1e-12) continue;
            const Eigen::Vector2d w = seg.a - o;
            const double t = (w.x() * e.y() - w.y() * e.x()) / den;
            const double u = (w.x() * d.y() - w.y() * d.x()) / den;
            if (t > 0 && u >= 0 && u <= 1) best = std::min(best, t);
        }
        const bool valid = best < scan.max_range;
        scan.ranges.push_back(static_cast<float>(valid ? best + noise(rng) : scan.max_range));
        scan.valid.push_back(valid);
    }
    return scan;
}

std::vector<CPose2D> loopPath2d() {
    std::vector<CPose2D> p;
    for (double x = 0; x < 8; x += 0.1) p.emplace_back(x, 0.0, 0.02 * x);
    for (double a = 0.16; a < M_PI; a += 0.08) p.emplace_back(8.0, 3.0 * (a / M_PI), a);
    for (double x = 8; x > 0; x -= 0.1) p.emplace_back(x, 3.0 + 0.25 * std::sin(x), M_PI);
    return p;
}

}  // namespace coopmap::test
