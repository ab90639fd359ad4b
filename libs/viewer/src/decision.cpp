// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/decision.h"

#include <coopmap/apps/merge_job.h>
#include <coopmap/core/atomic_file.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace coopmap::viewer {
namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {
constexpr double kDeg = 180.0 / M_PI;
using mrpt::poses::CPose3D;

ordered_json pose2Json(const mrpt::poses::CPose2D& p) {
    return {{"x", p.x()}, {"y", p.y()}, {"yaw_deg", p.phi() * kDeg}};
}
ordered_json pose3Json(const mrpt::poses::CPose3D& p) {
    return {{"x", p.x()},
            {"y", p.y()},
            {"z", p.z()},
            {"yaw_deg", p.yaw() * kDeg},
            {"pitch_deg", p.pitch() * kDeg},
            {"roll_deg", p.roll() * kDeg}};
}
}  // namespace

std::string utcNow() {
    const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

std::optional<Decision> readDecision(const fs::path& dir) {
    const fs::path file = dir / "decision.json";
    if (!fs::exists(file)) return std::nullopt;
    std::ifstream in(file);
    try {
        const auto j = nlohmann::json::parse(in);
        Decision d;
        d.accepted = j.at("accepted").get<bool>();
        d.reason = j.value("reason", std::string());
        d.match_dir = j.value("match", std::string());
        d.a = j.at("pair").at("a").get<int>();
        d.b = j.at("pair").at("b").get<int>();
        const auto& t = j.at("T_a_b");
        d.T_a_b = {
            t.at("x").get<double>(), t.at("y").get<double>(), t.at("yaw_deg").get<double>() / kDeg};
        const auto& g = j.at("T_global_robot_b");
        d.T_global_b = {g.at("x").get<double>(),
                        g.at("y").get<double>(),
                        g.at("z").get<double>(),
                        g.at("yaw_deg").get<double>() / kDeg,
                        g.at("pitch_deg").get<double>() / kDeg,
                        g.at("roll_deg").get<double>() / kDeg};
        d.nudged = j.value("nudged", false);
        d.refined = j.value("refined", false);
        if (j.contains("score") && j["score"].is_number()) d.score = j["score"].get<double>();
        d.time = j.value("time", std::string());
        return d;
    } catch (const std::exception& e) {
        throw std::runtime_error(file.string() + ": " + e.what());
    }
}

RecordResult recordDecision(const fs::path& out_dir,
                            Decision d,
                            const RobotData& a,
                            const RobotData& b,
                            const apps::AllParams& params,
                            bool overwrite) {
    if (!d.accepted && d.reason.empty()) throw std::invalid_argument("a rejection needs a reason");
    if (const auto prev = readDecision(out_dir); prev && prev->accepted && !overwrite)
        return {RecordStatus::WouldOverwrite, std::nullopt};
    if (d.time.empty()) d.time = utcNow();
    fs::create_directories(out_dir);

    ordered_json j;
    j["accepted"] = d.accepted;
    j["reason"] = d.reason;
    j["time"] = d.time;
    j["match"] = d.match_dir.string();
    j["robots"] = {a.dir.string(), b.dir.string()};
    j["pair"] = {{"a", d.a}, {"b", d.b}};
    j["T_a_b"] = pose2Json(d.T_a_b);
    j["T_global_robot_b"] = pose3Json(d.T_global_b);
    j["nudged"] = d.nudged;
    j["refined"] = d.refined;
    j["score"] = d.score ? ordered_json(*d.score) : ordered_json(nullptr);
    RecordResult res;
    if (d.accepted) {
        const int pa = a.positionOf(d.a), pb = b.positionOf(d.b);
        if (pa < 0 || pb < 0)
            throw std::invalid_argument("keyframe pair " + std::to_string(d.a) + "," +
                                        std::to_string(d.b) + " is not in the local maps");
        apps::MergeOptions o;
        o.keyframe_pair = std::pair{pa, pb};
        o.initial_T_mapa_mapb = mrpt::poses::CPose2D(d.T_global_b);
        o.write_match_folders = false;
        const auto rep = apps::runMerge({a.dir, b.dir}, out_dir, params, o);
        MergeOutcome m;
        if (!rep.pairs.empty()) {
            m.joined = rep.pairs.front().merge.merged;
            m.reason = rep.pairs.front().merge.reason;
            m.score = rep.pairs.front().merge.final_score;
        }
        // B's map in A's map frame as merge.json states it (3D: the merge levels each map).
        if (const auto ms = loadMergeSummary(out_dir / "merge.json")) {
            const auto ta = ms->T_global_map.find(fs::weakly_canonical(a.dir));
            const auto tb = ms->T_global_map.find(fs::weakly_canonical(b.dir));
            if (ta != ms->T_global_map.end() && tb != ms->T_global_map.end())
                m.T_global_b = -ta->second + tb->second;
        }
        j["merge"] = {
            {"joined", m.joined},
            {"reason", m.reason},
            {"score", m.score},
            {"T_global_robot_b", m.T_global_b ? pose3Json(*m.T_global_b) : ordered_json(nullptr)},
            {"outputs",
             {"merge.json",
              "global_map.ply",
              "global_map.png",
              "robot_0.global.tum",
              "robot_1.global.tum"}}};
        res.merge = m;
    }
    // The decision last: an accepted decision.json means its outputs are complete.
    core::writeTextFileAtomically(out_dir / "decision.json", j.dump(2) + "\n");
    return res;
}

}  // namespace coopmap::viewer
