// SPDX-License-Identifier: BSD-3-Clause
// A planar laser scan (one horizontal ring), the 2D counterpart of LidarFrame.
#pragma once

#include <mrpt/poses/CPose3D.h>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace coopmap::core {

/// A 2D range scan. Beam i points at `angle_start + i * angleIncrement()` in the sensor frame
/// (counter-clockwise, 0 = sensor x axis); invalid beams (no return) have `valid[i] == false`.
struct ScanFrame {
    double timestamp = 0;                 ///< [s] UNIX time of the scan
    std::string sensor_label;             ///< rawlog sensor label
    mrpt::poses::CPose3D T_robot_sensor;  ///< sensor pose on the robot
    double angle_start = 0;               ///< [rad] bearing of the first beam
    double aperture = 0;                  ///< [rad] angle from the first to the last beam
    double max_range = 0;                 ///< [m] readings at or above this are no return
    std::vector<float> ranges;            ///< [m]
    std::vector<bool> valid;              ///< same size as ranges

    [[nodiscard]] double angleIncrement() const;
    /// The valid returns as points in the sensor frame.
    [[nodiscard]] std::vector<Eigen::Vector2d> points() const;
};

}  // namespace coopmap::core
