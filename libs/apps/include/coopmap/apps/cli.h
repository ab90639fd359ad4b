// SPDX-License-Identifier: BSD-3-Clause
// The `coopmap` command line: git-style subcommands, each with its own --help.
#pragma once

#include <string>
#include <vector>

namespace coopmap::apps {

/// A subcommand: `run` is null until the issue that builds it lands.
struct Command {
    const char* name;
    const char* summary;
    int issue;                          ///< the issue that builds it
    int (*run)(int argc, char** argv);  ///< argv[0] is "coopmap <name>"
};

/// Every subcommand, in the order `coopmap --help` lists them.
const std::vector<Command>& commands();

/// Entry point of the `coopmap` program; returns the process exit code.
int runCoopmap(int argc, char** argv);

}  // namespace coopmap::apps
