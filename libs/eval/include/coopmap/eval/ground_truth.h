// SPDX-License-Identifier: BSD-3-Clause
// The ground truth of a `coopmap simulate` or `coopmap split` folder (truth.json + gt.tum files).
#pragma once

#include <coopmap/core/trajectory.h>

#include <filesystem>
#include <string>
#include <vector>

namespace coopmap::eval {

/// One robot's truth, re-expressed in the world frame.
struct RobotTruth {
    std::string name;
    std::string rawlog;  ///< file name of the robot's recording (truth.json `rawlog`), if given
    mrpt::poses::CPose3D T_world_map;  ///< the true pose of the robot's local-map frame
    core::Trajectory T_world_sensor;   ///< true sensor poses (may be sparse, e.g. Radish)
};

/// Reads truth.json and every robot's gt.tum (gt_frame "world" or "map", see
/// doc/architecture.md). Throws std::runtime_error naming the file on bad input.
[[nodiscard]] std::vector<RobotTruth> loadGroundTruth(const std::filesystem::path& truth_dir);

}  // namespace coopmap::eval
