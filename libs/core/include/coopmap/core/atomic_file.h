// SPDX-License-Identifier: BSD-3-Clause
// Outputs are written under a temporary name and renamed into place, so a failure never leaves a
// half-written file and never destroys a previous result.
#pragma once

#include <filesystem>
#include <functional>
#include <string_view>

namespace coopmap::core {

/// Calls `write(tmp)` to produce the file under a temporary name beside `path`, then renames it
/// to `path`. If `write` throws, the temporary is removed, `path` is untouched and the exception
/// propagates.
void writeFileAtomically(const std::filesystem::path& path,
                         const std::function<void(const std::filesystem::path& tmp)>& write);

/// Writes `content` to `path` atomically. Throws std::runtime_error naming the file on failure.
void writeTextFileAtomically(const std::filesystem::path& path, std::string_view content);

}  // namespace coopmap::core
