// SPDX-License-Identifier: BSD-3-Clause
// coopmap info: what a rawlog, VLP-16 pcap or CARMEN log holds.
#include <coopmap/io/info.h>

#include <iostream>

#include "commands.h"

namespace coopmap::apps {

int cmdInfo(int argc, char** argv) {
    TCLAP::CmdLine cmd(
        "Summarise a recording (rawlog, VLP-16 pcap, CARMEN .clf/.log[.gz|.bz2]): per sensor "
        "label the class, count, rate, duration and points per frame (valid returns, decoded as "
        "coopmap decodes them), and the IMU rate.",
        ' ', "", false);
    TCLAP::UnlabeledMultiArg<std::string> files("files", "recordings", false, "FILE", cmd);
    ConfigArg config(cmd);
    TCLAP::SwitchArg help("h", "help", "this help", cmd);
    cmd.setExceptionHandling(false);
    cmd.parse(argc, argv);
    if (help.getValue()) {
        TCLAP::StdOutput().usage(cmd);
        return 0;
    }
    if (files.getValue().empty()) {
        std::cerr << argv[0] << ": give a FILE (--help for more)\n";
        return 2;
    }
    const AllParams params = config.load();
    for (const auto& f : files.getValue())
        std::cout << io::formatSummary(io::summarizeRecording(f, params.io_vlp16, params.io_carmen));
    return 0;
}

}  // namespace coopmap::apps
