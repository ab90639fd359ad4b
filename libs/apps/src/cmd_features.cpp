// SPDX-License-Identifier: BSD-3-Clause
// coopmap features IN -o OUT [--png] [--truth SIM_DIR]
#include <coopmap/apps/features_job.h>
#include <coopmap/apps/terminal_progress.h>

#include <cmath>
#include <iostream>

#include "commands.h"

namespace coopmap::apps {

int cmdFeatures(int argc, char** argv) {
    SubcommandLine cmd(
        "Fit the six geometric feature types (paper Sec. III-B) to every keyframe of a local-map "
        "folder, or of a rawlog (every N-th LiDAR frame or scan). Writes features.json into DIR; "
        "--png adds one image per keyframe; --truth scores the fit against a `coopmap simulate` "
        "folder like the paper's Table 4 (fitting_eval.json).");
    TCLAP::UnlabeledValueArg<std::string> in(
        "input", "local-map folder or rawlog", true, "", "IN", cmd);
    TCLAP::ValueArg<std::string> out("o", "output", "output folder", true, "", "DIR", cmd);
    TCLAP::SwitchArg png("", "png", "write keyframe_NNNN.png per keyframe", cmd);
    TCLAP::ValueArg<std::string> truth("",
                                       "truth",
                                       "`coopmap simulate` output folder to score against",
                                       false,
                                       "",
                                       "SIM_DIR",
                                       cmd);
    TCLAP::ValueArg<std::string> scene("",
                                       "scene",
                                       "scene file of the simulation (default: truth.json's "
                                       "built-in scene)",
                                       false,
                                       "",
                                       "FILE.json",
                                       cmd);
    TCLAP::ValueArg<int> robot(
        "", "robot", "robot of truth.json (default: the one that recorded IN)", false, 0, "K", cmd);
    TCLAP::ValueArg<int> every("",
                               "keyframe-every",
                               "rawlog: every N-th frame is a keyframe (default [localmap.mapping] "
                               "keyframe_every)",
                               false,
                               0,
                               "N",
                               cmd);
    ConfigArg config(cmd);
    cmd.parse(argc, argv);
    FeaturesOptions o;
    o.png = png.getValue();
    if (truth.isSet()) o.truth = truth.getValue();
    if (scene.isSet()) o.scene = scene.getValue();
    o.robot = robot.getValue();
    if (every.isSet() && every.getValue() < 1)
        throw std::runtime_error("--keyframe-every must be >= 1 (got " +
                                 std::to_string(every.getValue()) + ")");
    o.keyframe_every = every.getValue();
    const auto rep = runFeatures(
        in.getValue(), out.getValue(), config.load(), o, terminalProgress("coopmap features"));
    clearTerminalProgress();
    std::cout << "coopmap features: " << rep.keyframes << " keyframes (" << rep.input_kind
              << "), G = [";
    for (std::size_t t = 0; t < 6; ++t) std::cout << (t ? " " : "") << rep.G[t];
    std::cout << "], " << rep.noise_clusters << " noise clusters, "
              << rep.seconds_per_keyframe * 1e3 << " ms/keyframe";
    if (rep.eval) {
        const char* names[6] = {"l_w", "a_w", "p_f", "p_F", "a_c", "r_c"};
        std::cout << "; accuracy";
        for (int t = 0; t < 6; ++t) {
            const double a = rep.eval->accuracy(t);
            if (!std::isnan(a)) std::cout << ' ' << names[t] << ' ' << a * 100 << '%';
        }
        std::cout << ", overall " << rep.eval->overallAccuracy() * 100 << "% over "
                  << rep.eval->keyframes_scored << " keyframes";
    }
    std::cout << "; wrote " << out.getValue() << "/\n";
    return 0;
}

}  // namespace coopmap::apps
