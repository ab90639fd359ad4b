// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/apps/cli.h"

#include <coopmap/core/version.h>

#include <cstring>
#include <iostream>

#include "commands.h"

namespace coopmap::apps {

const std::vector<Command>& commands() {
    static const std::vector<Command> table = {
        {"simulate",
         "simulate robots with VLP-16 and IMU in a built-in or given scene",
         3,
         cmdSimulate},
        {"info", "summarise a rawlog or recording: sensors, rates, duration", 4, cmdInfo},
        {"convert",
         "convert pcap, ROS bag, KITTI or CARMEN recordings to an MRPT rawlog",
         4,
         cmdConvert},
        {"split", "split a rawlog into robots (ranges of frames), with ground truth", 4, cmdSplit},
        {"localmap",
         "build a robot's local map (LiDAR-inertial or 2D ICP odometry)",
         5,
         cmdLocalmap},
        {"features", "fit the six geometric feature types of every keyframe", 6, cmdFeatures},
        {"match", "find the most similar keyframe pair of two local maps", 7, cmdMatch},
        {"merge", "merge local maps into one global map", 8, cmdMerge},
        {"run", "rawlogs to a merged global map: localmap, features, match, merge", 8, cmdRun},
        {"eval", "score trajectories, matches and merges against ground truth", 5, cmdEval},
        {"params", "print the default parameters as INI (--dump), or check a config", 2, cmdParams},
    };
    return table;
}

namespace {
void printUsage(std::ostream& os) {
    os << "coopmap " << core::version()
       << " - indoor multi-robot cooperative LiDAR mapping from geometric features\n\n"
       << "usage: coopmap <command> [options]   (coopmap <command> --help for its options)\n\n"
       << "commands:\n";
    for (const auto& c : commands()) {
        os << "  " << c.name << std::string(10 - std::strlen(c.name), ' ') << c.summary
           << (c.run ? "" : "  [not built yet]") << '\n';
    }
    os << "\noptions:\n  -h, --help      this text\n  --version       print the version\n";
}
}  // namespace

int runCoopmap(int argc, char** argv) {
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") ||
        !std::strcmp(argv[1], "help")) {
        printUsage(std::cout);
        return argc < 2 ? 2 : 0;
    }
    if (!std::strcmp(argv[1], "--version")) {
        std::cout << "coopmap " << core::version() << '\n';
        return 0;
    }
    for (const auto& c : commands()) {
        if (std::strcmp(argv[1], c.name) != 0) continue;
        if (!c.run) {
            std::cerr << "coopmap " << c.name << ": not implemented yet (issue #" << c.issue << ": "
                      << c.summary << ")\n";
            return 2;
        }
        std::string name = std::string("coopmap ") + c.name;
        std::vector<char*> args(argv + 1, argv + argc);
        args[0] = name.data();
        try {
            return c.run(static_cast<int>(args.size()), args.data());
        } catch (const TCLAP::ArgException& e) {
            std::cerr << name << ": " << e.error() << " (" << e.argId() << ")\n";
            return 2;
        } catch (const TCLAP::ExitException& e) {
            return e.getExitStatus();
        } catch (const std::exception& e) {
            std::cerr << name << ": error: " << e.what() << '\n';
            return 1;
        }
    }
    std::cerr << "coopmap: unknown command '" << argv[1] << "' (coopmap --help lists them)\n";
    return 2;
}

}  // namespace coopmap::apps
