// SPDX-License-Identifier: BSD-3-Clause
// One full turn of a multi-beam LiDAR (e.g. VLP-16), points in the sensor frame.
#pragma once

#include <mrpt/poses/CPose3D.h>

#include <cstdint>
#include <string>
#include <vector>

namespace coopmap::core {

/// One LiDAR return in the sensor frame.
struct LidarPoint {
    float x = 0, y = 0, z = 0;  ///< [m] sensor frame (x forward, z up)
    float intensity = 0;        ///< reflectivity as the sensor reports it (0..255 for VLP-16)
    float time = 0;             ///< [s] offset of this return from LidarFrame::timestamp (>= 0)
    std::uint16_t ring = 0;     ///< laser index ordered by elevation, 0 = lowest beam
};

/// A full sensor turn. The points are in the sensor frame; `T_robot_sensor` places the sensor on
/// the robot (base_link). `timestamp` is the time of the first firing of the turn.
struct LidarFrame {
    double timestamp = 0;                 ///< [s] UNIX time of the first point of the turn
    std::string sensor_label;             ///< rawlog sensor label
    mrpt::poses::CPose3D T_robot_sensor;  ///< sensor pose on the robot
    int num_rings = 16;                   ///< number of lasers (rows of the range image)
    std::vector<LidarPoint> points;

    [[nodiscard]] bool empty() const { return points.empty(); }
    /// [s] time span of the turn (largest per-point time offset).
    [[nodiscard]] double duration() const;
};

}  // namespace coopmap::core
