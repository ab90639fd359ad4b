// SPDX-License-Identifier: BSD-3-Clause
// coopmap match A.localmap B.localmap -o DIR
#include <coopmap/apps/match_job.h>

#include <iostream>

#include "commands.h"

namespace coopmap::apps {

int cmdMatch(int argc, char** argv) {
    SubcommandLine cmd(
        "Find the most similar keyframe pair of two robots' local maps (paper Sec. III-C): "
        "attribute similarity, direction filter, distribution similarity, ICP. Writes match.json, "
        "P_av.csv, P_dv.csv and their heatmaps P_av.png, P_dv.png into DIR.");
    TCLAP::UnlabeledValueArg<std::string> a(
        "A", "robot A's local-map folder", true, "", "A.localmap", cmd);
    TCLAP::UnlabeledValueArg<std::string> b(
        "B", "robot B's local-map folder", true, "", "B.localmap", cmd);
    TCLAP::ValueArg<std::string> out("o", "output", "output folder", true, "", "DIR", cmd);
    ConfigArg config(cmd);
    cmd.parse(argc, argv);
    const auto rep = runMatch(a.getValue(), b.getValue(), out.getValue(), config.load());
    const auto& f = rep.result.funnel;
    const auto& t = rep.result.timing;
    std::cout << "coopmap match: " << rep.keyframes_a << " x " << rep.keyframes_b << " keyframes; "
              << f.pairs << " pairs -> attribute " << f.attribute << " -> direction " << f.direction
              << " -> distribution " << f.distribution << " -> icp " << f.icp << " ("
              << (t.attribute + t.topology + t.icp) * 1e3 << " ms; features " << rep.features_time
              << " s); ";
    if (const auto& best = rep.result.best) {
        std::cout << "best pair A" << best->a << " B" << best->b << " score " << best->icp_score;
    } else {
        std::cout << "no overlap found";
    }
    std::cout << "; wrote " << out.getValue() << "/\n";
    return 0;
}

}  // namespace coopmap::apps
