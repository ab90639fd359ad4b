// SPDX-License-Identifier: BSD-3-Clause
// The coopmap-viewer program: command line, wx application, scripted mode.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace coopmap::viewer {

/// The command line of coopmap-viewer.
struct ViewerOptions {
    std::optional<std::filesystem::path> input;  ///< a match or run folder
    std::optional<std::pair<int, int>> select;   ///< --select A,B
    std::optional<std::filesystem::path> screenshot;
    bool exit = false;  ///< --exit: quit once loaded (after the screenshot)
    std::optional<std::filesystem::path> output;  ///< --output: where Accept writes
    std::optional<bool> overwrite;                ///< --overwrite / --no-overwrite (default: ask)
    std::optional<std::filesystem::path> config;  ///< --config INI
    bool timing = false;  ///< --timing: print first-paint and load times to stderr
};

/// Parses argv (TCLAP). Throws std::invalid_argument with the message on a bad command line.
[[nodiscard]] ViewerOptions parseViewerOptions(const std::vector<std::string>& args);

/// Runs coopmap-viewer: 0 on success, 1 on an error (message on stderr), 2 on a bad command line.
int runViewer(int argc, char** argv);

}  // namespace coopmap::viewer
