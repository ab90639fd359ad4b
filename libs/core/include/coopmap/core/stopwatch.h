// SPDX-License-Identifier: BSD-3-Clause
// Wall-clock seconds for the timing figures of every stage.
#pragma once

#include <chrono>

namespace coopmap::core {

/// Seconds elapsed since `t0` (steady clock).
inline double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace coopmap::core
