// SPDX-License-Identifier: BSD-3-Clause
// Progress on stderr for the command-line tools (only when stderr is a terminal).
#pragma once

#include <coopmap/core/progress.h>

#include <string>

namespace coopmap::apps {

/// A ProgressFn that redraws one status line on stderr, at most ~10 times a second, when stderr is
/// a terminal; otherwise it does nothing (logs and CI stay clean). `prefix` is e.g. "coopmap sim".
[[nodiscard]] core::ProgressFn terminalProgress(const std::string& prefix);

/// Clears the status line (if one was drawn) before a final summary is printed.
void clearTerminalProgress();

}  // namespace coopmap::apps
