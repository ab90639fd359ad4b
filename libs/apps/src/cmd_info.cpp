// SPDX-License-Identifier: BSD-3-Clause
// coopmap info: what a rawlog, VLP-16 pcap or CARMEN log holds.
#include <coopmap/io/convert.h>
#include <coopmap/io/info.h>
#include <coopmap/io/rosbag.h>

#include <cstdio>
#include <iostream>

#include "commands.h"

namespace coopmap::apps {

int cmdInfo(int argc, char** argv) {
    SubcommandLine cmd(
        "Summarise a recording (rawlog, VLP-16 pcap, CARMEN .clf/.log[.gz|.bz2]): per sensor "
        "label the class, count, rate, duration and points per frame (valid returns, decoded as "
        "coopmap decodes them), and the IMU rate.");
    TCLAP::UnlabeledMultiArg<std::string> files("files", "recordings", false, "FILE", cmd);
    ConfigArg config(cmd);
    cmd.parse(argc, argv);
    if (files.getValue().empty()) {
        std::cerr << argv[0] << ": give a FILE (--help for more)\n";
        return 2;
    }
    const AllParams params = config.load();
    for (const auto& f : files.getValue()) {
        if (io::detectFormat(f) == io::InputFormat::kBag) {
            std::printf("%s: ROS 1 bag\n  %-28s %-28s %8s %9s %10s  %s\n",
                        f.c_str(),
                        "topic",
                        "type",
                        "count",
                        "rate[Hz]",
                        "duration[s]",
                        "points/frame min/median/max");
            for (const auto& t : io::summarizeBag(f)) {
                const double d = t.t_last - t.t_first;
                const double rate =
                    t.count > 1 && d > 0 ? static_cast<double>(t.count - 1) / d : 0.0;
                std::string pts = "-";
                if (t.points_max > 0)
                    pts = std::to_string(t.points_min) + " / " + std::to_string(t.points_median) +
                          " / " + std::to_string(t.points_max);
                std::printf("  %-28s %-28s %8zu %9.3f %10.3f  %s\n",
                            t.topic.c_str(),
                            t.type.c_str(),
                            t.count,
                            rate,
                            d,
                            pts.c_str());
            }
            continue;
        }
        std::cout << io::formatSummary(
            io::summarizeRecording(f, params.io_vlp16, params.io_carmen));
    }
    return 0;
}

}  // namespace coopmap::apps
