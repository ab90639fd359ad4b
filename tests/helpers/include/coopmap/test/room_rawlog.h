// SPDX-License-Identifier: BSD-3-Clause
// A drive through room2d() as a rawlog, for tests that need a real local map quickly.
#pragma once

#include <mrpt/poses/CPose2D.h>

#include <filesystem>
#include <vector>

#include "coopmap/test/room2d.h"

namespace coopmap::test {

/// Writes a drive through the synthetic room as a rawlog (scans + biased wheel odometry) and its
/// ground truth (sensor poses, the first at the origin).
void writeRoomRawlog(const std::filesystem::path& rawlog,
                     const std::filesystem::path& gt_tum,
                     const std::vector<mrpt::poses::CPose2D>& path = loopPath2d(),
                     unsigned seed = 3);

}  // namespace coopmap::test
