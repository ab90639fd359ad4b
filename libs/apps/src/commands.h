// SPDX-License-Identifier: BSD-3-Clause
// Private: the subcommand entry points and what they share.
#pragma once

#include <tclap/CmdLine.h>

#include <string>

#include "coopmap/apps/all_params.h"

namespace coopmap::apps {

int cmdParams(int argc, char** argv);
int cmdSimulate(int argc, char** argv);

/// The `--config FILE.ini` option every subcommand accepts.
struct ConfigArg {
    TCLAP::ValueArg<std::string> arg{
        "c", "config", "INI file overriding the default parameters (see `coopmap params --dump`)",
        false, "", "FILE.ini"};
    explicit ConfigArg(TCLAP::CmdLine& cmd) { cmd.add(arg); }
    /// The defaults, overridden by the file if one was given.
    [[nodiscard]] AllParams load() const;
};

}  // namespace coopmap::apps
