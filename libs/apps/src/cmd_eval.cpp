// SPDX-License-Identifier: BSD-3-Clause
// coopmap eval: score an estimate against ground truth. Today: a trajectory (TUM) against a TUM
// ground truth; the merge issue adds `coopmap eval OUT_DIR --truth DIR`.
#include <coopmap/core/atomic_file.h>
#include <coopmap/eval/trajectory_metrics.h>
#include <coopmap/io/tum.h>

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"

namespace coopmap::apps {

int cmdEval(int argc, char** argv) {
    SubcommandLine cmd(
        "Score a trajectory against ground truth: ATE RMSE after rigid alignment, relative "
        "translation error over segments of [eval] segment_length metres, and the end-point "
        "error over the path length with both trajectories started at their own origin.");
    TCLAP::UnlabeledValueArg<std::string> est("estimate", "estimated trajectory (TUM file)", true,
                                              "", "EST.tum", cmd);
    TCLAP::ValueArg<std::string> truth("t", "truth", "ground-truth trajectory (TUM file)", true, "",
                                       "GT.tum", cmd);
    TCLAP::ValueArg<std::string> out("o", "output", "write the metrics as JSON to this file",
                                     false, "", "metrics.json", cmd);
    ConfigArg config(cmd);
    cmd.parse(argc, argv);
    const auto params = config.load();
    if (std::filesystem::is_directory(est.getValue()))
        throw std::runtime_error(est.getValue() +
                                 ": evaluating a merge output folder is not built yet (issue #8)");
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
              << m.endpoint_error << " m = " << m.endpoint_percent << " % of "
              << m.path_length << " m"
              << (out.getValue().empty() ? "" : ", wrote " + out.getValue()) << '\n';
    return 0;
}

}  // namespace coopmap::apps
