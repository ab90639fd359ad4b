// SPDX-License-Identifier: BSD-3-Clause
// coopmap localmap IN.rawlog -o DIR
#include <coopmap/apps/localmap_job.h>
#include <coopmap/apps/terminal_progress.h>

#include <iostream>
#include <sstream>

#include "commands.h"

namespace coopmap::apps {

int cmdLocalmap(int argc, char** argv) {
    SubcommandLine cmd(
        "Build one robot's local map from its rawlog (paper Sec. III-A). Writes trajectory.tum "
        "(every frame), keyframes.tum, keyframes.simplemap, map.ply and stats.json into DIR.");
    TCLAP::UnlabeledValueArg<std::string> in(
        "rawlog", "the robot's rawlog", true, "", "IN.rawlog", cmd);
    TCLAP::ValueArg<std::string> out("o", "output", "output folder", true, "", "DIR", cmd);
    TCLAP::MultiArg<std::string> label(
        "l", "label", "sensor label to use (repeatable)", false, "LABEL", cmd);
    ConfigArg config(cmd);
    cmd.parse(argc, argv);
    const auto params = config.load();
    const auto rep = runLocalMap(in.getValue(),
                                 out.getValue(),
                                 params,
                                 label.getValue(),
                                 terminalProgress("coopmap localmap"));
    clearTerminalProgress();
    std::cout << "coopmap localmap: " << rep.frames << " frames (" << rep.path_kind << "), "
              << rep.keyframes << " keyframes, " << rep.path_length << " m, "
              << rep.frames_per_second << " frames/s (" << rep.odometry_frames_per_second
              << " in the odometry alone); " << rep.prior_only_frames
              << " frames kept the odometry prior; wrote " << out.getValue() << "/\n";
    return 0;
}

}  // namespace coopmap::apps
