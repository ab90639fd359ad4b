// SPDX-License-Identifier: BSD-3-Clause
// coopmap simulate: robots with VLP-16 and IMU in a built-in or given scene, with ground truth.
#include <coopmap/sim/simulate.h>
#include <unistd.h>

#include <chrono>
#include <iomanip>
#include <iostream>

#include "commands.h"

namespace coopmap::apps {

int cmdSimulate(int argc, char** argv) {
    SubcommandLine cmd(
        "Simulate robots driving through an indoor scene with a VLP-16 and an IMU. Writes "
        "robot_<k>.rawlog, robot_<k>.gt.tum, truth.json and top_view.png into --out.");
    TCLAP::ValueArg<std::string> scene(
        "s",
        "scene",
        "built-in scene (lab, teaching, parking, parking3, parking4, "
        "lab_disjoint) or a scene .json file",
        false,
        "lab",
        "NAME|FILE",
        cmd);
    TCLAP::ValueArg<std::string> out("o", "out", "output folder (required)", false, "", "DIR", cmd);
    TCLAP::ValueArg<std::uint64_t> seed(
        "", "seed", "random seed (same seed, same output)", false, 1, "N", cmd);
    TCLAP::ValueArg<int> robots("r",
                                "robots",
                                "number of the scene's robots to simulate (default: the scene's)",
                                false,
                                0,
                                "K",
                                cmd);
    TCLAP::SwitchArg single(
        "", "single", "one robot from robot 1's start to robot 2's end (baseline)", cmd);
    TCLAP::ValueArg<std::string> format("",
                                        "lidar-format",
                                        "packets (CObservationVelodyneScan) or pointcloud",
                                        false,
                                        "packets",
                                        "packets|pointcloud",
                                        cmd);
    TCLAP::ValueArg<int> max_turns(
        "", "max-turns", "stop each robot after N LiDAR turns (0: whole run)", false, 0, "N", cmd);
    TCLAP::SwitchArg no_png("", "no-top-view", "do not write top_view.png", cmd);
    ConfigArg config(cmd);
    cmd.parse(argc, argv);
    if (out.getValue().empty()) {
        std::cerr << argv[0] << ": give the output folder with --out DIR (--help for more)\n";
        return 2;
    }

    const AllParams params = config.load();
    sim::SimulateOptions opt;
    opt.out_dir = out.getValue();
    opt.seed = seed.getValue();
    opt.robots = robots.getValue();
    opt.single = single.getValue();
    opt.max_turns = max_turns.getValue();
    opt.top_view = !no_png.getValue();
    opt.lidar = params.sim_lidar;
    opt.imu = params.sim_imu;
    opt.motion = params.sim_motion;
    opt.truth = params.sim_truth;
    if (format.getValue() == "packets") {
        opt.lidar_format = sim::LidarFormat::Packets;
    } else if (format.getValue() == "pointcloud") {
        opt.lidar_format = sim::LidarFormat::PointCloud;
    } else {
        std::cerr << argv[0] << ": --lidar-format must be packets or pointcloud, not '"
                  << format.getValue() << "'\n";
        return 2;
    }
    if (opt.robots < 0 || opt.max_turns < 0) {
        std::cerr << argv[0] << ": --robots and --max-turns must be >= 0\n";
        return 2;
    }
    const sim::Scene s = sim::findScene(scene.getValue());
    const bool tty = ::isatty(STDERR_FILENO);
    std::size_t last_decile = 0;
    const auto progress = [&](std::size_t done, std::size_t total, std::string_view what) {
        if (!tty || total == 0) return;
        const std::size_t decile = done * 10 / total;
        if (decile == last_decile && done != total) return;
        last_decile = decile;
        std::cerr << "\r" << argv[0] << ": " << what << " turn " << done << "/" << total
                  << std::flush;
        if (done == total) std::cerr << '\n';
    };
    const auto t_start = std::chrono::steady_clock::now();
    const sim::SimulateResult r = sim::simulate(s, opt, progress);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    int total_turns = 0;
    std::cout << argv[0] << ": scene '" << s.name << "' seed " << opt.seed << " -> "
              << opt.out_dir.string() << ":";
    for (const auto& rr : r.robots) {
        total_turns += rr.turns;
        std::cout << " " << rr.name << " " << rr.turns << " turns " << std::fixed
                  << std::setprecision(1) << rr.distance << " m;";
    }
    std::cout << " " << r.overlap_pairs << " overlapping keyframe pairs; " << std::setprecision(1)
              << total_turns / std::max(secs, 1e-9) << " turns/s\n";
    return 0;
}

}  // namespace coopmap::apps
