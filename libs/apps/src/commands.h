// SPDX-License-Identifier: BSD-3-Clause
// Private: the subcommand entry points and what they share.
#pragma once

#include <tclap/CmdLine.h>

#include <string>

#include "coopmap/apps/all_params.h"
#include "coopmap/core/version.h"

namespace coopmap::apps {

int cmdParams(int argc, char** argv);
int cmdEval(int argc, char** argv);
int cmdLocalmap(int argc, char** argv);
int cmdMatch(int argc, char** argv);
int cmdFeatures(int argc, char** argv);
int cmdConvert(int argc, char** argv);
int cmdInfo(int argc, char** argv);
int cmdSplit(int argc, char** argv);
int cmdSimulate(int argc, char** argv);
int cmdMerge(int argc, char** argv);
int cmdRun(int argc, char** argv);

/// A subcommand's command line: TCLAP with its own -h/--help and --version; errors are thrown
/// (runCoopmap prints them and exits 2) instead of exiting inside TCLAP.
struct SubcommandLine : TCLAP::CmdLine {
    explicit SubcommandLine(const std::string& description)
        : TCLAP::CmdLine(description, ' ', core::version(), true) {
        setExceptionHandling(false);
    }
};

/// The `--config FILE.ini` option every subcommand accepts.
struct ConfigArg {
    TCLAP::ValueArg<std::string> arg{
        "c",
        "config",
        "INI file overriding the default parameters (see `coopmap params --dump`)",
        false,
        "",
        "FILE.ini"};
    explicit ConfigArg(TCLAP::CmdLine& cmd) { cmd.add(arg); }
    /// The defaults, overridden by the file if one was given.
    [[nodiscard]] AllParams load() const;
};

}  // namespace coopmap::apps
