// SPDX-License-Identifier: BSD-3-Clause
// How long operations report progress without printing (libraries never print).
#pragma once

#include <cstddef>
#include <functional>
#include <string_view>

namespace coopmap::core {

/// Called by long operations with the work done so far out of `total` (0 if unknown) and what is
/// being done. May be empty. Apps turn it into a progress line on a terminal.
using ProgressFn = std::function<void(std::size_t done, std::size_t total, std::string_view what)>;

/// Calls `fn` if it is set.
inline void report(const ProgressFn& fn,
                   std::size_t done,
                   std::size_t total,
                   std::string_view what) {
    if (fn) fn(done, total, what);
}

}  // namespace coopmap::core
