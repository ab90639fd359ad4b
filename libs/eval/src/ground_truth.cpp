// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/eval/ground_truth.h"

#include <coopmap/io/tum.h>
#include <mrpt/poses/CPose3DQuat.h>

#include <fstream>
#include <nlohmann/json.hpp>

namespace coopmap::eval {
namespace fs = std::filesystem;
using mrpt::poses::CPose3D;

namespace {
CPose3D poseFromJson(const nlohmann::json& j, const fs::path& file, const std::string& key) {
    if (!j.is_array() || j.size() != 7)
        throw std::runtime_error(file.string() + ": " + key + " is not [x y z qx qy qz qw]");
    const mrpt::math::CQuaternionDouble q(
        j[6].get<double>(), j[3].get<double>(), j[4].get<double>(), j[5].get<double>());
    return CPose3D(
        mrpt::poses::CPose3DQuat(j[0].get<double>(), j[1].get<double>(), j[2].get<double>(), q));
}
}  // namespace

std::vector<RobotTruth> loadGroundTruth(const fs::path& dir) {
    const fs::path file = dir / "truth.json";
    std::ifstream f(file);
    if (!f)
        throw std::runtime_error(file.string() + ": cannot open (not a simulate or split output?)");
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(f);
    } catch (const std::exception& e) {
        throw std::runtime_error(file.string() + ": not valid JSON: " + e.what());
    }
    if (!j.contains("robots") || !j["robots"].is_array())
        throw std::runtime_error(file.string() + ": no 'robots' list");
    std::vector<RobotTruth> out;
    for (const auto& r : j["robots"]) {
        RobotTruth t;
        t.name = r.value("name", "robot_" + std::to_string(out.size() + 1));
        t.rawlog = r.value("rawlog", "");
        if (!r.contains("gt_tum") || !r.contains("T_world_map"))
            throw std::runtime_error(file.string() + ": robot '" + t.name +
                                     "' has no gt_tum / T_world_map (ground truth missing)");
        t.T_world_map = poseFromJson(r["T_world_map"], file, "T_world_map");
        const auto gt = io::loadTum(dir / r["gt_tum"].get<std::string>());
        const std::string frame = r.value("gt_frame", "world");
        if (frame == "world") {
            t.T_world_sensor = gt;
        } else if (frame == "map") {
            t.T_world_sensor = gt.transformed(t.T_world_map);
        } else {
            throw std::runtime_error(file.string() + ": robot '" + t.name +
                                     "': unknown gt_frame '" + frame + "'");
        }
        out.push_back(std::move(t));
    }
    return out;
}

}  // namespace coopmap::eval
