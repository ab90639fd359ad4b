// SPDX-License-Identifier: BSD-3-Clause
// Test-only ray caster: vertical walls (segments), columns (circles), floor and ceiling, seen by
// a planar scanner or a VLP-16-like 16-ring LiDAR. Header-only; shared by tests and the bench.
#pragma once

#include <coopmap/core/lidar_frame.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <vector>

namespace coopmap::features::test {

struct Wall {
    Eigen::Vector2d a, b;
    double height = 3.0;  ///< [m] top above the floor
};
struct Column {
    Eigen::Vector2d centre;
    double radius = 0.2;
    double height = 3.0;
};

/// A scene in world coordinates (floor at z = 0).
struct Scene {
    std::vector<Wall> walls;
    std::vector<Column> columns;
    double ceiling = 3.0;  ///< [m] 0: none

    void addPolyline(const std::vector<Eigen::Vector2d>& v, double h = 3.0) {
        for (std::size_t i = 1; i < v.size(); ++i) walls.push_back({v[i - 1], v[i], h});
    }
    void addBox(const Eigen::Vector2d& c, double sx, double sy, double yaw, double h = 3.0) {
        const Eigen::Rotation2Dd R(yaw);
        std::vector<Eigen::Vector2d> v;
        for (const auto& o : {Eigen::Vector2d(-sx, -sy),
                              Eigen::Vector2d(sx, -sy),
                              Eigen::Vector2d(sx, sy),
                              Eigen::Vector2d(-sx, sy),
                              Eigen::Vector2d(-sx, -sy)})
            v.push_back(c + R * (0.5 * o));
        addPolyline(v, h);
    }
};

/// Hits of a horizontal ray (origin o, unit dir d) with the scene: (distance, top height).
inline std::vector<std::pair<double, double>> horizontalHits(const Scene& s,
                                                             const Eigen::Vector2d& o,
                                                             const Eigen::Vector2d& d) {
    std::vector<std::pair<double, double>> hits;
    for (const auto& w : s.walls) {
        const Eigen::Vector2d e = w.b - w.a;
        const double den = d.x() * e.y() - d.y() * e.x();
        if (std::abs(den) < 1e-12) continue;
        const Eigen::Vector2d q = w.a - o;
        const double t = (q.x() * e.y() - q.y() * e.x()) / den;
        const double u = (q.x() * d.y() - q.y() * d.x()) / den;
        if (t > 1e-6 && u >= 0 && u <= 1) hits.emplace_back(t, w.height);
    }
    for (const auto& c : s.columns) {
        const Eigen::Vector2d q = o - c.centre;
        const double b = q.dot(d), cc = q.squaredNorm() - c.radius * c.radius;
        const double disc = b * b - cc;
        if (disc < 0) continue;
        const double t = -b - std::sqrt(disc);
        if (t > 1e-6) hits.emplace_back(t, c.height);
    }
    std::sort(hits.begin(), hits.end());
    return hits;
}

/// Planar scan from pose (x, y, yaw): points in the sensor frame, range noise sigma.
inline std::vector<Eigen::Vector2d> scan2D(const Scene& s,
                                           const Eigen::Vector2d& pos,
                                           double yaw,
                                           double sigma,
                                           std::mt19937& rng,
                                           int beams = 1800,
                                           double max_range = 30) {
    std::normal_distribution<double> noise(0, sigma > 0 ? sigma : 1);
    std::vector<Eigen::Vector2d> out;
    for (int i = 0; i < beams; ++i) {
        const double a = -M_PI + 2 * M_PI * i / beams;
        const Eigen::Vector2d d(std::cos(yaw + a), std::sin(yaw + a));
        const auto hits = horizontalHits(s, pos, d);
        if (hits.empty() || hits.front().first > max_range) continue;
        const double r = hits.front().first + (sigma > 0 ? noise(rng) : 0.0);
        out.emplace_back(r * std::cos(a), r * std::sin(a));
    }
    return out;
}

/// VLP-16 elevations [deg], ring 0 = lowest.
inline double vlp16Elevation(int ring) { return -15.0 + 2.0 * ring; }

/// A VLP-16-like turn (16 rings x `columns`) from a sensor at (pos, height) with yaw and an
/// optional tilt (roll, pitch) of the sensor; points in the sensor frame, range noise sigma.
inline core::LidarFrame scan3D(const Scene& s,
                               const Eigen::Vector2d& pos,
                               double yaw,
                               double sigma,
                               std::mt19937& rng,
                               double sensor_height = 0.85,
                               double roll = 0,
                               double pitch = 0,
                               int columns = 1800,
                               double max_range = 50,
                               bool floor_returns = true) {
    std::normal_distribution<double> noise(0, sigma > 0 ? sigma : 1);
    // World-from-sensor rotation: yaw, then pitch, then roll.
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    core::LidarFrame f;
    f.points.reserve(static_cast<std::size_t>(16 * columns));
    for (int c = 0; c < columns; ++c) {
        const double az = 2 * M_PI * c / columns;
        for (int ring = 0; ring < 16; ++ring) {
            const double el = vlp16Elevation(ring) * M_PI / 180;
            const Eigen::Vector3d ds(
                std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
            const Eigen::Vector3d dw = R * ds;
            const double hor = std::hypot(dw.x(), dw.y());
            double best = std::numeric_limits<double>::infinity();
            if (dw.z() < -1e-9) best = sensor_height / -dw.z();
            if (s.ceiling > 0 && dw.z() > 1e-9) best = (s.ceiling - sensor_height) / dw.z();
            if (hor > 1e-9) {
                const Eigen::Vector2d d2(dw.x() / hor, dw.y() / hor);
                for (const auto& [t, top] : horizontalHits(s, pos, d2)) {
                    const double range = t / hor;
                    if (range >= best) break;
                    const double z = sensor_height + range * dw.z();
                    if (z >= 0 && z <= top) {
                        best = range;
                        break;
                    }
                }
            }
            if (!(best < max_range)) continue;
            if (!floor_returns && std::abs(sensor_height + best * dw.z()) < 1e-6) continue;
            const double r = best + (sigma > 0 ? noise(rng) : 0.0);
            core::LidarPoint p;
            p.x = static_cast<float>(r * ds.x());
            p.y = static_cast<float>(r * ds.y());
            p.z = static_cast<float>(r * ds.z());
            p.ring = static_cast<std::uint16_t>(ring);
            p.time = static_cast<float>(0.1 * c / columns);
            f.points.push_back(p);
        }
    }
    return f;
}

/// A furnished room: 12 x 8 m walls with a notch (corners), a round and a square column, and a
/// 0.8 m bin (under H_min).
inline Scene officeScene() {
    Scene s;
    s.addPolyline({{-6, -4}, {6, -4}, {6, 1}, {4.5, 1}, {4.5, 4}, {-6, 4}, {-6, -4}});
    s.columns.push_back({{-3, 2}, 0.25, 3.0});
    s.addBox({2.5, -2}, 0.5, 0.5, 0.3);
    s.columns.push_back({{-1.5, -2.5}, 0.2, 0.8});  // bin
    return s;
}

/// One generated shape, the sensor pose that sees it, and the type it should be classified as.
struct ShapeCase {
    Scene scene;
    Eigen::Vector2d sensor = Eigen::Vector2d::Zero();
    double yaw = 0;
    int type = 0;  ///< FeatureType as int (l_w a_w p_f p_F a_c r_c)
};

/// A random instance of shape `type` (0..5 in G order), placed in a random pose around a sensor
/// at the origin; the whole shape lies within 8 m.
inline ShapeCase randomShape(int type, std::mt19937& rng) {
    std::uniform_real_distribution<double> U(0, 1);
    auto uni = [&](double a, double b) { return a + (b - a) * U(rng); };
    ShapeCase c;
    c.type = type;
    c.yaw = uni(-M_PI, M_PI);
    const double th = uni(-M_PI, M_PI);  // bearing of the shape's reference point
    const Eigen::Vector2d dir(std::cos(th), std::sin(th));
    const Eigen::Vector2d nrm(-dir.y(), dir.x());
    // Local shape frame: x across the line of sight, y away from the sensor, origin d away.
    auto local = [&](std::vector<Eigen::Vector2d> v, double d) {
        const double lateral = uni(-0.3, 0.3);
        for (auto& q : v) q = (d + q.y()) * dir + (q.x() + lateral) * nrm;
        return v;
    };
    switch (type) {
        case 0: {  // straight wall facing the sensor (within 45 deg)
            const double d = uni(2, 5), L = uni(3, 6), off = uni(-0.3, 0.3) * L;
            const Eigen::Rotation2Dd tilt(uni(-M_PI / 4, M_PI / 4));
            const Eigen::Vector2d m = d * dir, t = tilt * nrm;
            c.scene.walls.push_back({m + (off - L / 2) * t, m + (off + L / 2) * t, 3});
            break;
        }
        case 1: {  // concave wall arc, sensor inside the circle
            const double r = uni(2.5, 5), span = uni(70, 120) * M_PI / 180;
            const Eigen::Vector2d ctr = uni(0, 0.5) * r * -dir;
            std::vector<Eigen::Vector2d> v;
            for (int i = 0; i <= 200; ++i) {
                const double a = th - span / 2 + span * i / 200;
                v.push_back(ctr + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
            }
            c.scene.addPolyline(v);
            break;
        }
        case 2: {  // corner, 75..105 deg: concave (room corner) or convex (outer corner)
            const double d = uni(3, 5), a = uni(75, 105) * M_PI / 180;
            const double sgn = U(rng) < 0.5 ? -1 : 1;  // -1: legs towards the sensor (concave)
            const double L1 = uni(1.5, 3), L2 = uni(1.5, 3);
            c.scene.addPolyline(local({{-L1 * std::sin(a / 2), sgn * L1 * std::cos(a / 2)},
                                       {0, 0},
                                       {L2 * std::sin(a / 2), sgn * L2 * std::cos(a / 2)}},
                                      d));
            break;
        }
        case 3: {  // several feet: a U seen from inside, or a wall with a recess / protrusion
            const double d = uni(3, 5), w = uni(1.0, 2.0);
            if (U(rng) < 0.5) {
                const double dep = uni(1.0, 2.0);
                c.scene.addPolyline(local({{-w, -dep}, {-w, 0}, {w, 0}, {w, -dep}}, d));
            } else {
                // A recess (a protrusion's side faces would face away from the sensor).
                const double L = w + uni(1.0, 2.0), dep = uni(0.8, 1.5);
                c.scene.addPolyline(
                    local({{-L, 0}, {-w, 0}, {-w, dep}, {w, dep}, {w, 0}, {L, 0}}, d));
            }
            break;
        }
        case 4: {  // round column
            c.scene.columns.push_back({uni(1.5, 4) * dir, uni(0.3, 0.5), 3});
            break;
        }
        case 5: {  // square column, a corner towards the sensor (faces at 25..65 deg)
            const double side = uni(0.5, 0.7), d = uni(2, 4);
            const double yaw = th + uni(25, 65) * M_PI / 180;
            c.scene.addBox(d * dir, side, side, yaw);
            break;
        }
        default:
            break;
    }
    return c;
}

}  // namespace coopmap::features::test
