// SPDX-License-Identifier: BSD-3-Clause
// Test helper: a VLP-16 turn ray-cast in a box room with a rectangular column, from a sensor that
// may move during the turn (each firing cast from the pose at its own time).
#pragma once

#include <coopmap/core/imu_sample.h>
#include <coopmap/core/lidar_frame.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

namespace coopmap::localmap::test {

struct Box {
    Eigen::Vector3d lo, hi;
};

/// Room [-6, 10] x [-3, 4] x [0, 3] with a column [2, 2.6] x [1, 1.6] and another [-3, -2.5] x
/// [-2, -1.4] (floor at z = 0).
inline const Box kRoom{{-6, -3, 0}, {10, 4, 3}};
inline const Box kColumns[2] = {{{2, 1, 0}, {2.6, 1.6, 3}}, {{-3, -2, 0}, {-2.5, -1.4, 3}}};

/// A room (its walls are the box's faces) and the boxes standing in it.
struct World {
    Box room;
    std::vector<Box> columns;
};
/// kRoom with kColumns.
inline const World& boxRoom() {
    static const World w{kRoom, {kColumns[0], kColumns[1]}};
    return w;
}

/// Distance along the unit ray (o, d) to the first surface.
inline double castRay(const Eigen::Vector3d& o,
                      const Eigen::Vector3d& d,
                      const World& world = boxRoom()) {
    double best = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {  // room: exit through the nearest wall
        if (std::abs(d[a]) < 1e-12) continue;
        const double t = ((d[a] > 0 ? world.room.hi[a] : world.room.lo[a]) - o[a]) / d[a];
        if (t > 0) best = std::min(best, t);
    }
    for (const auto& b : world.columns) {  // slab test
        double t0 = 0, t1 = std::numeric_limits<double>::infinity();
        bool hit = true;
        for (int a = 0; a < 3 && hit; ++a) {
            if (std::abs(d[a]) < 1e-12) {
                hit = o[a] > b.lo[a] && o[a] < b.hi[a];
                continue;
            }
            double ta = (b.lo[a] - o[a]) / d[a], tb = (b.hi[a] - o[a]) / d[a];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta);
            t1 = std::min(t1, tb);
            hit = t0 <= t1;
        }
        if (hit && t0 > 0) best = std::min(best, t0);
    }
    return best;
}

/// T_world_sensor at time offset t within the turn.
using PoseAt = std::function<Eigen::Isometry3d(double)>;

/// A 16 x 1800 turn (10 Hz, head turning clockwise from +x) with Gaussian range noise.
inline core::LidarFrame castTurn(const PoseAt& pose,
                                 double timestamp,
                                 double sigma = 0.0,
                                 unsigned seed = 1,
                                 const World& world = boxRoom()) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, sigma > 0 ? sigma : 1.0);
    core::LidarFrame f;
    f.timestamp = timestamp;
    f.sensor_label = "VLP16";
    f.T_robot_sensor = mrpt::poses::CPose3D(0, 0, 0.85, 0, 0, 0);
    for (int col = 0; col < 1800; ++col) {
        const double t = col * 0.1 / 1800;
        const Eigen::Isometry3d T = pose(t);
        const double az = -col * 2 * M_PI / 1800;
        for (int ring = 0; ring < 16; ++ring) {
            const double el = (-15.0 + 2.0 * ring) * M_PI / 180;
            const Eigen::Vector3d d(
                std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
            double r = castRay(T.translation(), T.linear() * d, world);
            if (!std::isfinite(r) || r > 100) continue;
            if (sigma > 0) r += noise(rng);
            core::LidarPoint p;
            p.x = static_cast<float>(r * d.x());
            p.y = static_cast<float>(r * d.y());
            p.z = static_cast<float>(r * d.z());
            p.time = static_cast<float>(t);
            p.ring = static_cast<std::uint16_t>(ring);
            f.points.push_back(p);
        }
    }
    return f;
}

/// Planar motion: start (x0, y0, yaw0) at sensor height 0.85, speed v along the heading, yaw
/// rate w; returns T_world_sensor at absolute time t (seconds from the start).
inline Eigen::Isometry3d planarPose(
    double t, double x0, double y0, double yaw0, double v, double w) {
    double x = x0, y = y0, yaw = yaw0;
    if (std::abs(w) < 1e-9) {
        x += v * t * std::cos(yaw0);
        y += v * t * std::sin(yaw0);
    } else {
        yaw = yaw0 + w * t;
        x += v / w * (std::sin(yaw) - std::sin(yaw0));
        y -= v / w * (std::cos(yaw) - std::cos(yaw0));
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(x, y, 0.85);
    T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    if (std::abs(w) < 1e-9)
        T.linear() = Eigen::AngleAxisd(yaw0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return T;
}

/// Ideal 200 Hz gyro samples (sensor frame = IMU frame) of a constant yaw rate.
inline std::vector<core::ImuSample> constantGyro(double t0, double t1, double w) {
    std::vector<core::ImuSample> out;
    for (double t = t0; t <= t1 + 1e-9; t += 0.005) {
        core::ImuSample s;
        s.timestamp = t;
        s.gyro = Eigen::Vector3d(0, 0, w);
        s.accel = Eigen::Vector3d(0, 0, 9.80665);
        s.T_robot_imu = mrpt::poses::CPose3D(0, 0, 0.85, 0, 0, 0);
        out.push_back(s);
    }
    return out;
}

}  // namespace coopmap::localmap::test

namespace coopmap::localmap::test {
/// [m] distance from a world point to the nearest surface of the room or its columns.
inline double surfaceDistance(const Eigen::Vector3d& p) {
    double d = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a)
        d = std::min({d, std::abs(p[a] - kRoom.lo[a]), std::abs(p[a] - kRoom.hi[a])});
    for (const auto& b : kColumns) {
        const Eigen::Vector3d c = p.cwiseMax(b.lo).cwiseMin(b.hi);
        if ((c - p).norm() > 0) {
            d = std::min(d, (c - p).norm());
        } else {
            for (int a = 0; a < 3; ++a) d = std::min({d, p[a] - b.lo[a], b.hi[a] - p[a]});
        }
    }
    return d;
}
}  // namespace coopmap::localmap::test
