// SPDX-License-Identifier: BSD-3-Clause
// coopmap params: print the default INI, or the effective INI of a --config file.
#include <coopmap/core/atomic_file.h>

#include <iostream>

#include "commands.h"

namespace coopmap::apps {

int cmdParams(int argc, char** argv) {
    SubcommandLine cmd(
        "Print coopmap's parameters as INI. With --dump, the defaults (this is how "
        "share/coopmap/default.ini is made); with --config, that file is checked (unknown "
        "sections or keys and bad values are errors) and the effective parameters printed.");
    TCLAP::SwitchArg dump("d", "dump", "print the full default INI", cmd);
    TCLAP::ValueArg<std::string> out(
        "o", "output", "write to this file instead of stdout", false, "", "FILE.ini", cmd);
    ConfigArg config(cmd);
    cmd.parse(argc, argv);
    if (!dump.getValue() && config.arg.getValue().empty()) {
        std::cerr << argv[0] << ": give --dump or --config FILE.ini (--help for more)\n";
        return 2;
    }
    const std::string ini = config.load().toIni();
    if (out.getValue().empty()) {
        std::cout << ini;
    } else {
        core::writeTextFileAtomically(out.getValue(), ini);
        std::cerr << argv[0] << ": wrote " << out.getValue() << '\n';
    }
    return 0;
}

}  // namespace coopmap::apps
