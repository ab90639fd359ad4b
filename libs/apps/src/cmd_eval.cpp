// SPDX-License-Identifier: BSD-3-Clause
// coopmap eval: score an estimate against ground truth. Today: a trajectory (TUM) against a TUM
// ground truth; the merge issue adds `coopmap eval OUT_DIR --truth DIR`.
#include <coopmap/apps/keyframe_source.h>
#include <coopmap/core/atomic_file.h>
#include <coopmap/eval/match_eval.h>
#include <coopmap/eval/merge_eval.h>
#include <coopmap/eval/trajectory_metrics.h>
#include <coopmap/io/tum.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.h"

namespace coopmap::apps {
namespace {
namespace fs = std::filesystem;

nlohmann::json readJson(const fs::path& f) {
    std::ifstream in(f);
    if (!in) throw std::runtime_error(f.string() + ": cannot open");
    try {
        return nlohmann::json::parse(in);
    } catch (const std::exception& e) {
        throw std::runtime_error(f.string() + ": not valid JSON (" + e.what() + ")");
    }
}

/// A local map built from 2D laser scans (narrower than 360 deg: overlap also needs the heading).
bool isScanMap(const fs::path& localmap) {
    return fs::exists(localmap / "stats.json") &&
           readJson(localmap / "stats.json").value("path", "") == "2d";
}

std::vector<double> keyframeTimes(const fs::path& localmap) {
    std::vector<double> t;
    for (const auto& p : io::loadTum(localmap / "keyframes.tum")) t.push_back(p.t);
    return t;
}

Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic> loadStages(const fs::path& csv,
                                                                       std::size_t rows,
                                                                       std::size_t cols) {
    std::ifstream f(csv);
    if (!f) throw std::runtime_error(csv.string() + ": cannot open");
    Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic> m(rows, cols);
    std::string line;
    for (std::size_t r = 0; r < rows; ++r) {
        if (!std::getline(f, line))
            throw std::runtime_error(csv.string() + ": fewer rows than keyframes");
        std::istringstream is(line);
        std::string cell;
        for (std::size_t c = 0; c < cols; ++c) {
            if (!std::getline(is, cell, ','))
                throw std::runtime_error(csv.string() + ":" + std::to_string(r + 1) +
                                         ": too few columns");
            m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
                static_cast<std::uint8_t>(std::stoi(cell));
        }
    }
    return m;
}

int evalMatchDir(const fs::path& dir,
                 const fs::path& truth_dir,
                 const std::string& out,
                 const eval::EvalParams& params) {
    const auto mj = readJson(dir / "match.json");
    const fs::path lm_a = mj["a"].get<std::string>(), lm_b = mj["b"].get<std::string>();
    eval::MatchOutcome m;
    m.times_a = keyframeTimes(lm_a);
    m.times_b = keyframeTimes(lm_b);
    m.est_a = io::loadTum(lm_a / "trajectory.tum");
    m.est_b = io::loadTum(lm_b / "trajectory.tum");
    m.stage = loadStages(dir / "stages.csv", m.times_a.size(), m.times_b.size());
    if (!mj["best"].is_null()) {
        m.best = std::pair{mj["best"]["a"].get<int>(), mj["best"]["b"].get<int>()};
        const auto& t = mj["best"]["T_a_b"];
        m.T_a_b = mrpt::poses::CPose3D(t["x"].get<double>(),
                                       t["y"].get<double>(),
                                       0,
                                       t["yaw_deg"].get<double>() * M_PI / 180,
                                       0,
                                       0);
    }
    if (mj.contains("candidates"))
        for (const auto& c : mj["candidates"])
            m.candidates.emplace_back(c.at("a").get<int>(), c.at("b").get<int>());
    m.narrow_fov = isScanMap(lm_a);
    const auto truth = eval::loadGroundTruth(truth_dir);
    if (truth.size() < 2) throw std::runtime_error(truth_dir.string() + ": fewer than two robots");
    // Each local map's robot by its recording's name (a match_<a>_<b> of a merge of n robots):
    // truth.json's `rawlog`, or without one the robot's name as the file stem; the truth's
    // first two robots when neither is known.
    const auto robotOf = [&](const fs::path& lm, std::size_t fallback) -> const eval::RobotTruth& {
        const std::string name = recordingName(lm);
        const std::string stem = fs::path(name).stem().string();
        for (const auto& t : truth)
            if (!name.empty() && (t.rawlog == name || (t.rawlog.empty() && t.name == stem)))
                return t;
        return truth[fallback];
    };
    const auto e = eval::evaluateMatch(m, robotOf(lm_a, 0), robotOf(lm_b, 1), params);
    nlohmann::ordered_json j;
    j["match"] = dir.string();
    j["truth"] = truth_dir.string();
    const auto stage = [](const eval::StageAccuracy& s) {
        return nlohmann::ordered_json{{"pairs", s.evaluated}, {"accuracy", s.accuracy}};
    };
    j["pairs_with_truth"] = e.pairs_with_truth;
    j["true_overlaps"] = e.true_overlaps;
    j["stage_accuracy"] = {{"attribute", stage(e.attribute)},
                           {"direction", stage(e.direction)},
                           {"distribution", stage(e.distribution)},
                           {"icp", stage(e.icp)}};
    {
        auto& by = j["true_overlaps_by_stage"];
        const char* names[6] = {"excluded",
                                "dropped_by_attribute",
                                "dropped_by_direction",
                                "dropped_by_distribution",
                                "rejected_by_icp",
                                "accepted"};
        for (std::size_t s = 0; s < 6; ++s) by[names[s]] = e.true_overlaps_by_stage[s];
    }
    j["candidates"] = {{"ranked", m.candidates.size()},
                       {"with_truth", e.candidates_with_truth},
                       {"true_overlaps", e.true_candidates},
                       {"first_true_rank",
                        e.first_true_candidate ? nlohmann::ordered_json(*e.first_true_candidate)
                                               : nlohmann::ordered_json(nullptr)}};
    j["best"] = {{"found", e.has_best},
                 {"has_truth", e.best_has_truth},
                 {"true_overlap", e.best_is_overlap},
                 {"distance_m", e.best_distance},
                 {"heading_diff_deg", e.best_heading_deg},
                 {"translation_error_m", e.best_translation_error},
                 {"rotation_error_deg", e.best_rotation_error_deg}};
    if (!out.empty()) core::writeTextFileAtomically(out, j.dump(2) + "\n");
    std::cout << "coopmap eval: " << e.true_overlaps << " true overlaps in " << e.pairs_with_truth
              << " pairs with truth; stage accuracy attribute " << e.attribute.accuracy
              << ", direction " << e.direction.accuracy << ", distribution "
              << e.distribution.accuracy << ", icp " << e.icp.accuracy << "; best pair "
              << (!e.has_best         ? "none"
                  : !e.best_has_truth ? "without truth"
                  : e.best_is_overlap ? "IS a true overlap"
                                      : "is NOT a true overlap")
              << " (" << e.best_distance << " m, " << e.best_heading_deg
              << " deg apart; T_a_b error " << e.best_translation_error << " m, "
              << e.best_rotation_error_deg << " deg); " << e.true_candidates << " of "
              << m.candidates.size() << " ranked candidates are true overlaps\n";
    return 0;
}

int evalMergeDir(const fs::path& dir,
                 const fs::path& truth_dir,
                 const std::string& out,
                 const eval::EvalParams& params) {
    const auto mj = readJson(dir / "merge.json");
    std::vector<eval::RobotEstimate> robots;
    std::vector<std::vector<double>> kf_times;
    bool narrow_fov = false;
    for (const auto& r : mj.at("robots")) {
        const fs::path lm = r.at("localmap").get<std::string>();
        eval::RobotEstimate e;
        e.keyframe_times = keyframeTimes(lm);
        e.T_map_sensor = io::loadTum(lm / "trajectory.tum");
        if (const auto& t = r.at("T_global_robot"); !t.is_null())
            e.T_global_map = mrpt::poses::CPose3D(t.at("x").get<double>(),
                                                  t.at("y").get<double>(),
                                                  t.at("z").get<double>(),
                                                  t.at("yaw_deg").get<double>() * M_PI / 180,
                                                  t.at("pitch_deg").get<double>() * M_PI / 180,
                                                  t.at("roll_deg").get<double>() * M_PI / 180);
        narrow_fov |= isScanMap(lm);
        robots.push_back(std::move(e));
    }
    // The merge's global trajectories (a joint refinement bends them); the rigid transforms
    // alone are scored too.
    const auto rigid = robots;
    bool bent = false;
    for (std::size_t k = 0; k < robots.size(); ++k) {
        const auto f = dir / ("robot_" + std::to_string(k) + ".global.tum");
        if (robots[k].T_global_map && fs::exists(f)) {
            robots[k].T_global_sensor = io::loadTum(f);
            bent = true;
        }
    }
    std::vector<eval::MergedEdge> edges;
    for (const auto& e : mj.at("edges")) {
        eval::MergedEdge m;
        m.a = e.at("robots")[0].get<int>();
        m.b = e.at("robots")[1].get<int>();
        const auto& ta = robots.at(static_cast<std::size_t>(m.a)).keyframe_times;
        const auto& tb = robots.at(static_cast<std::size_t>(m.b)).keyframe_times;
        const auto ka = e.at("best").at("a").get<std::size_t>(),
                   kb = e.at("best").at("b").get<std::size_t>();
        if (ka < ta.size() && kb < tb.size()) {
            m.t_a = ta[ka];
            m.t_b = tb[kb];
        }
        edges.push_back(m);
    }
    const auto truth = eval::loadGroundTruth(truth_dir);
    if (truth.size() != robots.size())
        throw std::runtime_error(truth_dir.string() + ": " + std::to_string(truth.size()) +
                                 " robots in the truth, " + std::to_string(robots.size()) + " in " +
                                 (dir / "merge.json").string());
    const auto m = eval::evaluateMerge(robots, truth, edges, narrow_fov, params);
    const auto mr = eval::evaluateMerge(rigid, truth, edges, narrow_fov, params);
    nlohmann::ordered_json j;
    j["merge"] = fs::absolute(dir).string();
    j["truth"] = fs::absolute(truth_dir).string();
    // A figure that may not exist: its value, or null.
    const auto orNull = [](bool valid, double v) {
        return valid ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
    };
    auto pairs = nlohmann::ordered_json::array();
    for (const auto& p : m.pairs)
        pairs.push_back(
            {{"robots", {p.a, p.b}},
             {"merged", p.merged},
             {"edge", p.edge},
             {"true_overlaps", p.true_overlaps},
             {"translation_error_m", p.translation_error_m},
             {"rotation_error_deg", p.rotation_error_deg},
             {"horizontal_error_m", p.horizontal_error_m},
             {"vertical_error_m", p.vertical_error_m},
             {"yaw_error_deg", p.yaw_error_deg},
             {"yaw_bias_deg", p.yaw_bias_deg},
             {"tilt_error_deg", p.tilt_error_deg},
             {"origin_error_m", p.origin_error_m},
             {"origin_error_deg", p.origin_error_deg},
             {"merge_pair_error_m", orNull(p.merge_pair_valid, p.merge_pair_error_m)},
             {"merge_pair_error_deg", orNull(p.merge_pair_valid, p.merge_pair_error_deg)},
             {"merge_pair_at_nearest_overlap", p.merge_pair_at_nearest_overlap},
             {"false_merge", p.false_merge},
             {"rigid_bound_translation_m",
              orNull(p.rigid_bound_valid, p.rigid_bound_translation_m)},
             {"rigid_bound_rotation_deg",
              orNull(p.rigid_bound_valid, p.rigid_bound_rotation_deg)}});
    j["pairs"] = pairs;
    j["global_poses"] = bent ? "robot_<k>.global.tum (the merge's output, refined if merge.json "
                               "says so)"
                             : "T_global_robot x the local trajectory";
    {
        auto rp = nlohmann::ordered_json::array();
        for (const auto& p : mr.pairs)
            rp.push_back(
                {{"robots", {p.a, p.b}},
                 {"translation_error_m", p.translation_error_m},
                 {"rotation_error_deg", p.rotation_error_deg},
                 {"origin_error_m", p.origin_error_m},
                 {"origin_error_deg", p.origin_error_deg},
                 {"merge_pair_error_m", orNull(p.merge_pair_valid, p.merge_pair_error_m)},
                 {"merge_pair_error_deg", orNull(p.merge_pair_valid, p.merge_pair_error_deg)},
                 {"false_merge", p.false_merge}});
        j["rigid"] = {
            {"meaning",
             "the same figures with T_global_robot x the local trajectories "
             "(the rigid merge, before any joint refinement)"},
            {"pairs", rp},
            {"false_merges", mr.false_merges},
            {"end_point_error_m", orNull(mr.end_point_valid, mr.end_point_error_m)},
            {"relative_accuracy_pct", orNull(mr.end_point_valid, mr.relative_accuracy_pct)},
            {"ate_rmse_m", mr.ate_rmse_m}};
    }
    j["false_merges"] = m.false_merges;
    j["missed_merges"] = m.missed_merges;
    j["end_point_error_m"] = orNull(m.end_point_valid, m.end_point_error_m);
    j["path_length_m"] = m.path_length_m;
    j["relative_accuracy_pct"] = orNull(m.end_point_valid, m.relative_accuracy_pct);
    j["ate_rmse_m"] = m.ate_rmse_m;
    j["ate_poses"] = m.ate_poses;
    if (!out.empty()) core::writeTextFileAtomically(out, j.dump(2) + "\n");
    std::cout << "coopmap eval: " << m.pairs.size() << " robot pair(s):";
    for (const auto& p : m.pairs) {
        std::cout << "\n  robots " << p.a << "-" << p.b << ": "
                  << (p.merged ? "merged" : "not merged") << ", " << p.true_overlaps
                  << " true overlapping keyframe pairs";
        if (p.merged && p.true_overlaps)
            std::cout << ", error at the overlap " << p.translation_error_m << " m, "
                      << p.rotation_error_deg << " deg (in the plane " << p.horizontal_error_m
                      << " m, yaw " << p.yaw_error_deg << " deg, of which a bias of "
                      << p.yaw_bias_deg << " deg; out of it " << p.vertical_error_m << " m, tilt "
                      << p.tilt_error_deg << " deg)";
        if (p.merged)
            std::cout << ", origin error " << p.origin_error_m << " m, " << p.origin_error_deg
                      << " deg";
        if (p.merge_pair_valid)
            std::cout << ", at its own best pair " << p.merge_pair_error_m << " m, "
                      << p.merge_pair_error_deg << " deg";
        if (p.rigid_bound_valid)
            std::cout << "; no rigid merge of these local maps does better than "
                      << p.rigid_bound_translation_m << " m (at " << p.rigid_bound_rotation_deg
                      << " deg) over the overlap";
        if (p.false_merge) std::cout << "  FALSE MERGE";
    }
    if (bent) {
        std::cout << "\n  the rigid merge alone (T_global_robot):";
        for (const auto& p : mr.pairs)
            if (p.merged && p.true_overlaps)
                std::cout << " robots " << p.a << "-" << p.b << " " << p.translation_error_m
                          << " m, " << p.rotation_error_deg << " deg;";
        std::cout << " ATE " << mr.ate_rmse_m << " m";
    }
    std::cout << "\n  false merges " << m.false_merges << ", missed merges " << m.missed_merges
              << "; end point error ";
    if (m.end_point_valid)
        std::cout << m.end_point_error_m << " m over " << m.path_length_m << " m ("
                  << m.relative_accuracy_pct << " %)";
    else
        std::cout << "n/a (robot 0's start or the last robot's end has no true pose, or a robot "
                     "is not merged)";
    std::cout << "; ATE " << m.ate_rmse_m << " m over " << m.ate_poses << " keyframes\n";
    return 0;
}
}  // namespace

int cmdEval(int argc, char** argv) {
    SubcommandLine cmd(
        "Score a trajectory against ground truth: ATE RMSE after rigid alignment, relative "
        "translation error over segments of [eval] segment_length metres, and the end-point "
        "error over the path length with both trajectories started at their own origin. Or score a "
        "`coopmap match` folder against a simulate/split folder's truth (--truth DIR): each "
        "stage's accuracy (Table 11) and whether the best pair is a true overlap.");
    TCLAP::UnlabeledValueArg<std::string> est("estimate",
                                              "estimated trajectory (TUM file) or match folder",
                                              true,
                                              "",
                                              "EST.tum|MATCH_DIR",
                                              cmd);
    TCLAP::ValueArg<std::string> truth("t",
                                       "truth",
                                       "ground truth: TUM file, or simulate/split folder",
                                       true,
                                       "",
                                       "GT.tum|DIR",
                                       cmd);
    TCLAP::ValueArg<std::string> out(
        "o", "output", "write the metrics as JSON to this file", false, "", "metrics.json", cmd);
    ConfigArg config(cmd);
    cmd.parse(argc, argv);
    const auto params = config.load();
    if (std::filesystem::is_directory(est.getValue())) {
        const std::filesystem::path d = est.getValue();
        if (std::filesystem::exists(d / "merge.json"))
            return evalMergeDir(d, truth.getValue(), out.getValue(), params.eval);
        if (!std::filesystem::exists(d / "match.json"))
            throw std::runtime_error(est.getValue() +
                                     ": neither merge.json (coopmap merge / run) nor match.json "
                                     "(coopmap match) in this folder");
        return evalMatchDir(d, truth.getValue(), out.getValue(), params.eval);
    }
    const auto est_tr = io::loadTum(est.getValue());
    const auto gt_tr = io::loadTum(truth.getValue());
    eval::TrajectoryMetrics m;
    try {
        m = eval::evaluateTrajectory(est_tr, gt_tr, params.eval);
    } catch (const std::invalid_argument&) {
        throw std::runtime_error(est.getValue() + " and " + truth.getValue() +
                                 ": no poses overlap in time");
    }
    nlohmann::ordered_json j;
    j["estimate"] = est.getValue();
    j["truth"] = truth.getValue();
    j["trajectory"] = {{"matched_poses", m.matched},
                       {"ate_rmse_m", m.ate_rmse},
                       {"ate_max_m", m.ate_max},
                       {"rpe_percent", m.rpe_percent},
                       {"rpe_segment_m", params.eval.segment_length},
                       {"rpe_segments", m.rpe_segments},
                       {"path_length_m", m.path_length},
                       {"endpoint_error_m", m.endpoint_error},
                       {"endpoint_percent", m.endpoint_percent}};
    if (!out.getValue().empty()) core::writeTextFileAtomically(out.getValue(), j.dump(2) + "\n");
    std::cout << "coopmap eval: " << m.matched << " poses, ATE " << m.ate_rmse << " m, RPE "
              << m.rpe_percent << " % per " << params.eval.segment_length << " m, end point "
              << m.endpoint_error << " m = " << m.endpoint_percent << " % of " << m.path_length
              << " m" << (out.getValue().empty() ? "" : ", wrote " + out.getValue()) << '\n';
    return 0;
}

}  // namespace coopmap::apps
