// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/review_data.h"

#include <coopmap/io/tum.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace coopmap::viewer {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr double kRad = M_PI / 180.0;

json readJson(const fs::path& file) {
    std::ifstream in(file);
    if (!in) throw std::runtime_error(file.string() + ": cannot open");
    try {
        return json::parse(in);
    } catch (const std::exception& e) {
        throw std::runtime_error(file.string() + ": not valid JSON (" + e.what() + ")");
    }
}

double number(const json& j, const char* key) {
    if (!j.contains(key) || j[key].is_null()) return std::nan("");
    return j[key].get<double>();
}

mrpt::poses::CPose2D pose2D(const json& j) {
    return {j.at("x").get<double>(), j.at("y").get<double>(), j.at("yaw_deg").get<double>() * kRad};
}

mrpt::poses::CPose3D pose3D(const json& j) {
    const auto get = [&](const char* k) { return j.contains(k) ? j[k].get<double>() : 0.0; };
    return {get("x"),
            get("y"),
            get("z"),
            get("yaw_deg") * kRad,
            get("pitch_deg") * kRad,
            get("roll_deg") * kRad};
}
}  // namespace

int MatchSummary::findCandidate(int a, int b) const {
    for (std::size_t i = 0; i < candidates.size(); ++i)
        if (candidates[i].a == a && candidates[i].b == b) return static_cast<int>(i);
    return -1;
}

Eigen::MatrixXf loadCsvMatrix(const fs::path& csv) {
    std::ifstream in(csv);
    if (!in) throw std::runtime_error(csv.string() + ": cannot open");
    std::vector<std::vector<float>> rows;
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
        ++line_no;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        std::vector<float> row;
        std::size_t start = 0;
        while (true) {
            const auto comma = line.find(',', start);
            const std::string cell = line.substr(start, comma - start);
            if (cell.empty()) {
                row.push_back(std::nanf(""));
            } else {
                char* end = nullptr;
                const float v = std::strtof(cell.c_str(), &end);
                if (end == cell.c_str() || *end != '\0')
                    throw std::runtime_error(csv.string() + ":" + std::to_string(line_no) +
                                             ": not a number: '" + cell + "'");
                row.push_back(v);
            }
            if (comma == std::string::npos) break;
            start = comma + 1;
        }
        if (!rows.empty() && row.size() != rows.front().size())
            throw std::runtime_error(csv.string() + ":" + std::to_string(line_no) + ": " +
                                     std::to_string(row.size()) + " cells, expected " +
                                     std::to_string(rows.front().size()));
        rows.push_back(std::move(row));
    }
    Eigen::MatrixXf m(static_cast<Eigen::Index>(rows.size()),
                      rows.empty() ? 0 : static_cast<Eigen::Index>(rows.front().size()));
    for (std::size_t r = 0; r < rows.size(); ++r)
        for (std::size_t c = 0; c < rows[r].size(); ++c)
            m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c];
    return m;
}

MatchSummary loadMatchSummary(const fs::path& dir) {
    MatchSummary s;
    s.dir = fs::absolute(dir);
    const fs::path file = dir / "match.json";
    if (!fs::exists(file))
        throw std::runtime_error(file.string() + ": missing (not a `coopmap match` output folder)");
    const json j = readJson(file);
    try {
        s.localmap_a = j.at("a").get<std::string>();
        s.localmap_b = j.at("b").get<std::string>();
        if (s.localmap_a.is_relative()) s.localmap_a = s.dir / s.localmap_a;
        if (s.localmap_b.is_relative()) s.localmap_b = s.dir / s.localmap_b;
        if (j.contains("funnel")) {
            const auto& f = j["funnel"];
            s.funnel.pairs = f.value("pairs", std::size_t{0});
            s.funnel.attribute = f.value("attribute", std::size_t{0});
            s.funnel.direction = f.value("direction", std::size_t{0});
            s.funnel.distribution = f.value("distribution", std::size_t{0});
            s.funnel.icp = f.value("icp", std::size_t{0});
        }
        for (const auto& c : j.value("candidates", json::array())) {
            CandidateInfo ci;
            ci.a = c.at("a").get<int>();
            ci.b = c.at("b").get<int>();
            ci.p_av = number(c, "p_av");
            ci.p_dv = number(c, "p_dv");
            ci.score = number(c, "score");
            ci.matched_fraction = number(c, "matched_fraction");
            ci.submap_score = number(c, "submap_score");
            ci.quarter_turns = c.value("quarter_turns", 0);
            ci.accepted = c.value("accepted", false);
            ci.T_a_b = pose2D(c.at("T_a_b"));
            s.candidates.push_back(ci);
        }
        if (j.contains("best") && !j["best"].is_null()) {
            const int a = j["best"].at("a").get<int>(), b = j["best"].at("b").get<int>();
            s.best = s.findCandidate(a, b);
            if (s.best < 0) {  // a best pair not in the list: add it
                CandidateInfo ci;
                ci.a = a;
                ci.b = b;
                ci.score = number(j["best"], "score");
                ci.accepted = true;
                ci.T_a_b = pose2D(j["best"].at("T_a_b"));
                s.candidates.insert(s.candidates.begin(), ci);
                s.best = 0;
            }
        }
        s.no_overlap_reason = j.value("no_overlap_reason", std::string());
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(file.string() + ": " + e.what());
    }
    if (fs::exists(dir / "P_av.csv")) s.P_av = loadCsvMatrix(dir / "P_av.csv");
    if (fs::exists(dir / "P_dv.csv")) s.P_dv = loadCsvMatrix(dir / "P_dv.csv");
    if (fs::exists(dir / "stages.csv")) s.stage = loadCsvMatrix(dir / "stages.csv");
    if (s.P_dv.size() && s.P_av.size() &&
        (s.P_dv.rows() != s.P_av.rows() || s.P_dv.cols() != s.P_av.cols()))
        throw std::runtime_error((dir / "P_dv.csv").string() + ": its size differs from P_av.csv");
    return s;
}

std::optional<MergeSummary> loadMergeSummary(const fs::path& file) {
    if (!fs::exists(file)) return std::nullopt;
    const json j = readJson(file);
    MergeSummary m;
    m.file = file;
    try {
        // "robots": [{"localmap": DIR, "T_global_robot": {x, y, z, yaw_deg, ...}}, ...]
        for (const auto& r : j.value("robots", json::array())) {
            if (!r.contains("T_global_robot") || r["T_global_robot"].is_null() ||
                !r.contains("localmap"))
                continue;
            fs::path dir = r["localmap"].get<std::string>();
            if (dir.is_relative()) dir = file.parent_path() / dir;
            m.T_global_map[fs::weakly_canonical(dir)] = pose3D(r["T_global_robot"]);
        }
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(file.string() + ": " + e.what());
    }
    return m;
}

ReviewInput resolveReviewInput(const fs::path& folder) {
    if (!fs::is_directory(folder)) throw std::runtime_error(folder.string() + ": not a folder");
    ReviewInput in;
    in.root = fs::absolute(folder);
    if (fs::exists(folder / "merge.json")) in.merge_json = in.root / "merge.json";
    if (fs::exists(folder / "match.json")) {
        in.match_dir = in.root;
        return in;
    }
    std::vector<fs::path> found;
    for (const auto& e : fs::recursive_directory_iterator(folder)) {
        if (e.is_regular_file() && e.path().filename() == "match.json")
            found.push_back(e.path().parent_path());
    }
    if (found.empty())
        throw std::runtime_error(folder.string() +
                                 ": no match.json in it or below (open a `coopmap match` or "
                                 "`coopmap run` output folder)");
    std::sort(found.begin(), found.end());
    in.match_dir = fs::absolute(found.front());
    return in;
}

int RobotData::positionOf(int index) const {
    if (index >= 0 && static_cast<std::size_t>(index) < keyframes.size() &&
        keyframes[static_cast<std::size_t>(index)].index == index)
        return index;
    for (std::size_t i = 0; i < keyframes.size(); ++i)
        if (keyframes[i].index == index) return static_cast<int>(i);
    return -1;
}

RobotData loadRobot(const fs::path& dir, int keyframe_every, const core::ProgressFn& progress) {
    if (!fs::is_directory(dir)) throw std::runtime_error(dir.string() + ": not a local-map folder");
    RobotData r;
    r.dir = fs::absolute(dir);
    r.name = r.dir.filename().string();
    if (fs::exists(dir / "stats.json")) {
        const json st = readJson(dir / "stats.json");
        std::size_t total = 0;
        if (st.contains("keyframes") && st["keyframes"].is_number_unsigned())
            total = st["keyframes"].get<std::size_t>();
        if (st.contains("input") && st["input"].is_string()) {
            const fs::path raw = st["input"].get<std::string>();
            if (fs::exists(raw)) r.rawlog = raw;
        }
        r.source = apps::forEachKeyframe(dir, keyframe_every, [&](core::Keyframe&& kf) {
            r.keyframes.push_back(std::move(kf));
            core::report(progress, r.keyframes.size(), total, r.name);
        });
    } else {
        r.source = apps::forEachKeyframe(dir, keyframe_every, [&](core::Keyframe&& kf) {
            r.keyframes.push_back(std::move(kf));
            core::report(progress, r.keyframes.size(), 0, r.name);
        });
    }
    if (fs::exists(dir / "trajectory.tum")) r.trajectory = io::loadTum(dir / "trajectory.tum");
    if (fs::exists(dir / "map.ply")) r.map = io::loadPly(dir / "map.ply");
    return r;
}

}  // namespace coopmap::viewer
