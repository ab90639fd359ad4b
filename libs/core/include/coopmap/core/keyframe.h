// SPDX-License-Identifier: BSD-3-Clause
// A keyframe: one frame in ten (by default) kept for feature extraction and matching.
#pragma once

#include <mrpt/poses/CPose3D.h>

#include <variant>

#include "coopmap/core/lidar_frame.h"
#include "coopmap/core/scan_frame.h"

namespace coopmap::core {

/// A keyframe of a robot's local map: the frame's data (a 3D turn or a 2D scan, deskewed, in the
/// sensor frame) and the sensor pose in the robot's local map frame.
struct Keyframe {
    int index = 0;                      ///< keyframe number within the robot's sequence
    int frame_index = 0;                ///< frame number within the robot's sequence
    double timestamp = 0;               ///< [s]
    mrpt::poses::CPose3D T_map_sensor;  ///< sensor pose in the local map frame
    std::variant<LidarFrame, ScanFrame> data;

    [[nodiscard]] bool is3D() const { return std::holds_alternative<LidarFrame>(data); }
};

}  // namespace coopmap::core
