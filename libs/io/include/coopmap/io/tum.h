// SPDX-License-Identifier: BSD-3-Clause
// TUM trajectory files: one pose a line, "t x y z qx qy qz qw" (MRPT has no TUM reader/writer).
#pragma once

#include <coopmap/core/trajectory.h>

#include <filesystem>

namespace coopmap::io {

/// Reads a TUM file. Lines starting with '#' and blank lines are skipped. Throws
/// std::runtime_error naming the file and line on a missing file or malformed line.
[[nodiscard]] core::Trajectory loadTum(const std::filesystem::path& path);

/// Writes a TUM file atomically (full double precision, quaternion with qw >= 0).
void saveTum(const std::filesystem::path& path, const core::Trajectory& trajectory);

}  // namespace coopmap::io
