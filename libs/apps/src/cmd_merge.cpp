// SPDX-License-Identifier: BSD-3-Clause
// coopmap merge A.localmap B.localmap [...] -o OUT, and coopmap run IN0.rawlog IN1.rawlog [...]
#include <coopmap/apps/localmap_job.h>
#include <coopmap/apps/merge_job.h>
#include <coopmap/core/stopwatch.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <iostream>
#include <mutex>
#include <thread>

#include "commands.h"

namespace coopmap::apps {
namespace {
namespace fs = std::filesystem;

void printSummary(const MergeReport& rep, const fs::path& out) {
    std::size_t accepted = 0;
    for (const auto& e : rep.edges) accepted += e.accepted;
    std::size_t connected = 0;
    for (const auto& t : rep.frames.T_global_robot) connected += t.has_value();
    std::cout << "coopmap merge: " << rep.edges.size() << " robot pair(s) tried, " << accepted
              << " accepted; " << connected << " of " << rep.frames.T_global_robot.size()
              << " robots in the global map (frame of robot " << rep.frames.root << ")\n";
    for (std::size_t k = 0; k < rep.edges.size(); ++k) {
        const auto& e = rep.edges[k];
        const auto& m = rep.pairs[k].merge;
        std::cout << "  robots " << e.a << "-" << e.b << ": ";
        if (e.accepted)
            std::cout << "merged with " << m.pairs_used << " pair(s), score " << m.final_score
                      << " m^2, T_a_b (" << e.T_mapa_mapb.x() << ", " << e.T_mapa_mapb.y() << ", "
                      << e.T_mapa_mapb.phi() * 180 / M_PI << " deg)\n";
        else
            std::cout << "not merged: " << e.reason << "\n";
    }
    std::cout << "wrote " << (out / "merge.json").string() << ", global_map.ply, global_map.png, "
              << "report.html\n";
}

std::vector<std::pair<int, int>> pairsArg(const TCLAP::ValueArg<std::string>& arg, int n) {
    return arg.getValue().empty() ? std::vector<std::pair<int, int>>{}
                                  : parseRobotPairs(arg.getValue(), n);
}
}  // namespace

int cmdMerge(int argc, char** argv) {
    SubcommandLine cmd(
        "Merge robots' local maps into one global map (paper Sec. III-D): per robot pair the "
        "similarity funnel, the submap pair around the best keyframe pair, a weighted SE(2) mean "
        "of its frame pairs' transforms and a final ICP; the accepted pairs joined in a pose "
        "graph. "
        "Writes merge.json, global_map.ply, global_map.png, robot_<k>.global.tum (k = 0, 1, ... in "
        "argument order), timing.json, report.html and match_<a>_<b>/ into OUT.");
    TCLAP::UnlabeledMultiArg<std::string> maps(
        "localmaps", "local-map folders (coopmap localmap), two or more", true, "DIR", cmd);
    TCLAP::ValueArg<std::string> out("o", "output", "output folder", true, "", "OUT", cmd);
    TCLAP::ValueArg<std::string> pairs(
        "",
        "pairs",
        "case 1: the robot pairs known to overlap, e.g. 0-1,1-2 (default: case 2, all pairs)",
        false,
        "",
        "A-B,...",
        cmd);
    ConfigArg config(cmd);
    cmd.parse(argc, argv);
    std::vector<fs::path> dirs(maps.getValue().begin(), maps.getValue().end());
    if (dirs.size() < 2) throw std::runtime_error("merge: give at least two local-map folders");
    MergeOptions opt;
    opt.pairs = pairsArg(pairs, static_cast<int>(dirs.size()));
    const auto rep = runMerge(dirs, out.getValue(), config.load(), opt);
    printSummary(rep, out.getValue());
    return 0;
}

int cmdRun(int argc, char** argv) {
    SubcommandLine cmd(
        "From rawlogs to the global map: each robot's local map (in parallel), features, match "
        "and merge. Writes robot_<k>.localmap/ per input and everything `coopmap merge` writes "
        "into OUT. A single rawlog gives the single-robot baseline (its local map as the global "
        "map).");
    TCLAP::UnlabeledMultiArg<std::string> logs(
        "rawlogs", "one rawlog per robot", true, "IN.rawlog", cmd);
    TCLAP::ValueArg<std::string> out("o", "output", "output folder", true, "", "OUT", cmd);
    TCLAP::ValueArg<std::string> pairs("",
                                       "pairs",
                                       "case 1: robot pairs known to overlap, e.g. 0-1,1-2",
                                       false,
                                       "",
                                       "A-B,...",
                                       cmd);
    TCLAP::ValueArg<int> jobs(
        "j", "jobs", "local maps built at once (default: the number of cores)", false, 0, "N", cmd);
    ConfigArg config(cmd);
    cmd.parse(argc, argv);
    const auto params = config.load();
    const fs::path out_dir = out.getValue();
    const auto& ins = logs.getValue();
    const int n = static_cast<int>(ins.size());
    for (const auto& f : ins)
        if (!fs::exists(f)) throw std::runtime_error(f + ": no such file");
    MergeOptions opt;
    opt.pairs = pairsArg(pairs, n);
    opt.wall_start = std::chrono::steady_clock::now();
    fs::create_directories(out_dir);

    // The local maps, in parallel: robots are independent.
    std::vector<fs::path> dirs;
    for (int k = 0; k < n; ++k)
        dirs.push_back(out_dir / ("robot_" + std::to_string(k) + ".localmap"));
    std::vector<LocalMapReport> reports(static_cast<std::size_t>(n));
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(n));
    std::atomic<int> next{0};
    const int workers = std::max(
        1,
        std::min(n,
                 jobs.getValue() > 0 ? jobs.getValue()
                                     : static_cast<int>(std::thread::hardware_concurrency())));
    const auto t0 = std::chrono::steady_clock::now();
    {
        std::vector<std::thread> pool;
        for (int w = 0; w < workers; ++w)
            pool.emplace_back([&] {
                for (int k; (k = next++) < n;) {
                    try {
                        reports[static_cast<std::size_t>(k)] =
                            runLocalMap(ins[static_cast<std::size_t>(k)],
                                        dirs[static_cast<std::size_t>(k)],
                                        params);
                    } catch (...) {
                        errors[static_cast<std::size_t>(k)] = std::current_exception();
                    }
                }
            });
        for (auto& t : pool) t.join();
    }
    for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
    const double localmap_wall = core::secondsSince(t0);
    std::vector<std::pair<std::string, double>> timing{{"localmap_wall", localmap_wall}};
    for (int k = 0; k < n; ++k) {
        const auto& r = reports[static_cast<std::size_t>(k)];
        std::cout << "coopmap run: robot " << k << ": " << r.frames << " frames, " << r.keyframes
                  << " keyframes, " << r.path_length << " m, " << r.frames_per_second
                  << " frames/s\n";
        timing.emplace_back("localmap_robot_" + std::to_string(k), r.processing_time);
    }
    const auto rep = runMerge(dirs, out_dir, params, opt, timing);
    printSummary(rep, out_dir);
    return 0;
}

}  // namespace coopmap::apps
