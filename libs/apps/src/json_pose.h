// SPDX-License-Identifier: BSD-3-Clause
// Poses as the JSON outputs write them (match.json, merge.json).
#pragma once

#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>

#include <cmath>
#include <nlohmann/json.hpp>

namespace coopmap::apps {

/// {"x", "y", "yaw_deg"}.
inline nlohmann::ordered_json pose2dJson(const mrpt::poses::CPose2D& p) {
    return {{"x", p.x()}, {"y", p.y()}, {"yaw_deg", p.phi() * 180 / M_PI}};
}

/// {"x", "y", "z", "yaw_deg", "pitch_deg", "roll_deg"}.
inline nlohmann::ordered_json pose3dJson(const mrpt::poses::CPose3D& p) {
    return {{"x", p.x()},
            {"y", p.y()},
            {"z", p.z()},
            {"yaw_deg", p.yaw() * 180 / M_PI},
            {"pitch_deg", p.pitch() * 180 / M_PI},
            {"roll_deg", p.roll() * 180 / M_PI}};
}

}  // namespace coopmap::apps
