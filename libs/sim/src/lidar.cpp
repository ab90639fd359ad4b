// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/sim/lidar.h"

#include <coopmap/io/vlp16.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/system/datetime.h>

#include <algorithm>
#include <cmath>

namespace coopmap::sim {

Vlp16Simulator::Vlp16Simulator(const SceneGeometry& geometry, const LidarModelParams& params)
    : geometry_(geometry), params_(params) {
    params_.validate();
    columns_ = Vlp16::columns(params_.rotation_rate);
    column_period_ = 1.0 / (params_.rotation_rate * columns_);
    dirs_.resize(static_cast<std::size_t>(columns_) * Vlp16::kLasers);
    const double omega = 2 * M_PI * params_.rotation_rate;  // [rad/s]
    const auto manual = io::vlp16::Calibration::vlp16();
    for (int k = 0; k < Vlp16::kLasers; ++k)
        origins_[static_cast<std::size_t>(k)] = Eigen::Vector3d(
            0,
            0,
            params_.vertical_offsets ? manual.vertical_offset[static_cast<std::size_t>(k)] : 0);
    for (int c = 0; c < columns_; ++c) {
        for (int k = 0; k < Vlp16::kLasers; ++k) {
            // The head turns clockwise seen from above (as the real sensor): the bearing in the
            // sensor frame (counter-clockwise from +x) decreases with time.
            const double t = c * column_period_ + k * Vlp16::kLaserInterval;
            const double bearing = -omega * t;
            const double e = Vlp16::elevation(k);
            dirs_[static_cast<std::size_t>(c) * Vlp16::kLasers + k] = Eigen::Vector3d(
                std::cos(e) * std::cos(bearing), std::cos(e) * std::sin(bearing), std::sin(e));
        }
    }
}

LidarTurn Vlp16Simulator::simulateTurn(const RobotMotion& motion,
                                       const Eigen::Isometry3d& T_robot_sensor,
                                       double t,
                                       double t0,
                                       std::mt19937_64& rng) const {
    LidarTurn turn;
    turn.timestamp = t0 + t;
    turn.columns = columns_;
    turn.returns.reserve(static_cast<std::size_t>(columns_) * Vlp16::kLasers);
    std::normal_distribution<double> noise(0, params_.range_noise);
    std::normal_distribution<double> inoise(0, 2.0);
    std::uniform_real_distribution<double> u01(0, 1);
    for (int c = 0; c < columns_; ++c) {
        // One pose per firing sequence (55 us: the robot moves < 0.1 mm within it).
        const double tc = c * column_period_;
        const Eigen::Isometry3d T_ws = motion.isoWorldRobot(t + tc) * T_robot_sensor;
        const Eigen::Vector3d o = T_ws.translation();
        for (int k = 0; k < Vlp16::kLasers; ++k) {
            const Eigen::Vector3d& ds = dirs_[static_cast<std::size_t>(c) * Vlp16::kLasers + k];
            const Eigen::Vector3d& os = origins_[static_cast<std::size_t>(k)];
            const Eigen::Vector3d dw = T_ws.linear() * ds;
            const Eigen::Vector3d ow = o + T_ws.linear() * os;  // the laser's own origin
            const auto hit = geometry_.castRay(ow, dw, params_.max_range);
            // Draw every random number whether or not it is used, so that one change in the
            // scene does not reshuffle the noise of every later return.
            const double n = noise(rng), in = inoise(rng), drop = u01(rng);
            if (!hit || drop < params_.dropout) continue;
            const double r = hit->range + n;
            if (r < params_.min_range || r > params_.max_range) continue;
            LidarReturn ret;
            ret.column = static_cast<std::uint16_t>(c);
            ret.laser = static_cast<std::uint8_t>(k);
            ret.range = static_cast<float>(r);
            ret.time = static_cast<float>(tc + k * Vlp16::kLaserInterval);
            ret.primitive = hit->primitive;
            ret.face = static_cast<std::int8_t>(hit->face);
            const double incidence = std::abs(hit->normal.dot(dw));
            const double refl = geometry_.reflectivity(*hit) * (0.35 + 0.65 * incidence) + in;
            ret.intensity = static_cast<float>(std::clamp(std::round(refl), 1.0, 255.0));
            ret.point = (os + ds * r).cast<float>();
            ret.world = (ow + dw * hit->range).cast<float>();
            turn.returns.push_back(ret);
        }
    }
    return turn;
}

core::LidarFrame toLidarFrame(const LidarTurn& turn,
                              const std::string& label,
                              const mrpt::poses::CPose3D& T_robot_sensor) {
    core::LidarFrame f;
    f.timestamp = turn.timestamp;
    f.sensor_label = label;
    f.T_robot_sensor = T_robot_sensor;
    f.num_rings = Vlp16::kLasers;
    f.points.reserve(turn.returns.size());
    for (const auto& r : turn.returns) {
        core::LidarPoint p;
        p.x = r.point.x();
        p.y = r.point.y();
        p.z = r.point.z();
        p.intensity = r.intensity;
        p.time = r.time;
        p.ring = static_cast<std::uint16_t>(Vlp16::ring(r.laser));
        f.points.push_back(p);
    }
    return f;
}

mrpt::obs::CObservationPointCloud::Ptr toPointCloudObservation(
    const LidarTurn& turn, const std::string& label, const mrpt::poses::CPose3D& T_robot_sensor) {
    auto obs = mrpt::obs::CObservationPointCloud::Create();
    obs->sensorLabel = label;
    obs->timestamp = mrpt::Clock::fromDouble(turn.timestamp);
    obs->sensorPose = T_robot_sensor;
    auto map = mrpt::maps::CPointsMapXYZI::Create();
    map->reserve(turn.returns.size());
    for (const auto& r : turn.returns)
        map->insertPointRGB(r.point.x(), r.point.y(), r.point.z(), r.intensity / 255.0f, 0, 0);
    obs->pointcloud = map;
    return obs;
}

}  // namespace coopmap::sim
