// SPDX-License-Identifier: BSD-3-Clause
// coopmap split: one recording -> several robots with their own data and ground truth.
#include <coopmap/io/split.h>

#include <cstdio>
#include <iostream>

#include "commands.h"

namespace coopmap::apps {

int cmdSplit(int argc, char** argv) {
    SubcommandLine cmd(
        "Cut one recording (rawlog or CARMEN log) into robots: DIR/robot_<k>.rawlog holds only "
        "robot k's frames, IMU and odometry (re-expressed from its own first reading), "
        "robot_<k>.gt.tum its true poses from its own first pose, and truth.json each robot's "
        "T_world_robot. Truth comes from --truth (TUM by time, or a corrected CARMEN log matched "
        "by identical readings) or from the input itself; each start snaps forward to a frame "
        "with a true pose.");
    TCLAP::UnlabeledValueArg<std::string> input(
        "input", "recording to split", false, "", "IN", cmd);
    TCLAP::ValueArg<std::string> ranges("r",
                                        "ranges",
                                        "frame index ranges A:B,C:D (half-open; 's' suffix = "
                                        "seconds from the first frame; empty B = to the end)",
                                        false,
                                        "",
                                        "A:B,C:D",
                                        cmd);
    TCLAP::ValueArg<std::string> truth(
        "t", "truth", "ground truth (TUM or corrected CARMEN log)", false, "", "GT", cmd);
    TCLAP::ValueArg<std::string> label("l",
                                       "label",
                                       "primary sensor label (default: the first "
                                       "LiDAR/scan label)",
                                       false,
                                       "",
                                       "LABEL",
                                       cmd);
    TCLAP::ValueArg<std::string> out("o", "output", "output folder", false, "", "DIR", cmd);
    ConfigArg config(cmd);
    cmd.parse(argc, argv);
    if (input.getValue().empty() || ranges.getValue().empty() || out.getValue().empty()) {
        std::cerr << argv[0] << ": give IN, --ranges and -o DIR (--help for more)\n";
        return 2;
    }
    const AllParams params = config.load();
    io::SplitOptions opt;
    opt.ranges = io::parseRanges(ranges.getValue());
    opt.truth = truth.getValue();
    opt.label = label.getValue();
    opt.carmen = params.io_carmen;
    const auto r = io::splitRecording(input.getValue(), out.getValue(), opt);
    for (const auto& robot : r.robots)
        std::printf(
            "%s: frames %zu-%zu (asked from %zu), %zu frames, %zu odometry, %zu IMU, "
            "%zu true poses, %.1f m, %.1f s\n",
            robot.name.c_str(),
            robot.first_frame,
            robot.end_frame,
            robot.requested_first,
            robot.frames,
            robot.odometry,
            robot.imu,
            robot.truth_poses,
            robot.distance,
            robot.t_end - robot.t_start);
    std::printf("split %s (%zu '%s' frames, %zu with truth from %s) into %zu robots -> %s\n",
                input.getValue().c_str(),
                r.frames_total,
                r.primary_label.c_str(),
                r.frames_with_truth,
                r.truth_source.empty() ? "nowhere" : r.truth_source.c_str(),
                r.robots.size(),
                r.truth_json.c_str());
    return 0;
}

}  // namespace coopmap::apps
