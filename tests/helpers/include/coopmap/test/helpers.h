// SPDX-License-Identifier: BSD-3-Clause
// Shared by all tests: where the data is, scratch folders, running the coopmap binary.
#pragma once

#include <filesystem>
#include <initializer_list>
#include <string>

namespace coopmap::test {

/// tests/data of the source tree (small golden files).
std::filesystem::path dataDir();
/// ../shared/data beside the checkout (real recordings; never copied into the repo).
/// Overridden by the environment variable COOPMAP_SHARED_DATA.
std::filesystem::path sharedDataDir();
/// share/coopmap of the source tree.
std::filesystem::path shareDir();
/// A fresh, empty folder for this test (under the build tree), removed at the next call's start.
std::filesystem::path scratchDir(const std::string& name);

/// Result of running a program.
struct RunResult {
    int exit_code = -1;
    std::string out;  ///< stdout
    std::string err;  ///< stderr
};
/// Runs the built `coopmap` binary with `args` (a shell-quoted string), capturing its output.
RunResult runCoopmap(const std::string& args);

/// A path in single quotes, for runCoopmap's shell line.
std::string quoted(const std::filesystem::path& p);
/// Joins words with spaces (append, not operator+: GCC 12 -Wrestrict false positive).
std::string joinArgs(std::initializer_list<std::string> words);

}  // namespace coopmap::test
