// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/apps/terminal_progress.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>

namespace coopmap::apps {
namespace {
std::mutex g_mutex;
bool g_drawn = false;
}  // namespace

core::ProgressFn terminalProgress(const std::string& prefix) {
    if (!::isatty(STDERR_FILENO)) return {};
    using Clock = std::chrono::steady_clock;
    auto last = std::make_shared<Clock::time_point>();
    return [prefix, last](std::size_t done, std::size_t total, std::string_view what) {
        std::lock_guard lock(g_mutex);
        const auto now = Clock::now();
        if (now - *last < std::chrono::milliseconds(100) && done != total) return;
        *last = now;
        if (total > 0) {
            std::fprintf(stderr,
                         "\r\033[K%s: %.*s %zu/%zu (%.0f%%)",
                         prefix.c_str(),
                         static_cast<int>(what.size()),
                         what.data(),
                         done,
                         total,
                         100.0 * static_cast<double>(done) / static_cast<double>(total));
        } else {
            std::fprintf(stderr,
                         "\r\033[K%s: %.*s %zu",
                         prefix.c_str(),
                         static_cast<int>(what.size()),
                         what.data(),
                         done);
        }
        g_drawn = true;
    };
}

void clearTerminalProgress() {
    std::lock_guard lock(g_mutex);
    if (g_drawn) std::fprintf(stderr, "\r\033[K");
    g_drawn = false;
}

}  // namespace coopmap::apps
