// SPDX-License-Identifier: BSD-3-Clause
// A small synthetic 2D world for tests: a room with a pillar, a ray-cast laser and a loop path.
#pragma once

#include <coopmap/core/scan_frame.h>
#include <mrpt/poses/CPose2D.h>

#include <random>
#include <vector>

namespace coopmap::test {

struct Segment2D {
    Eigen::Vector2d a, b;
};

/// A 12 m x 8 m room with a 1 m pillar at (4..5, 1..2), an alcove and a slanted wall.
std::vector<Segment2D> room2d();

/// A 180-beam, 180 deg scan (like the Radish logs) from `T_world_sensor`, range noise `sigma`.
core::ScanFrame castScan2d(const std::vector<Segment2D>& world,
                           const mrpt::poses::CPose2D& T_world_sensor,
                           double sigma,
                           std::mt19937& rng);

/// A loop through room2d() at ~0.1 m per scan, around the pillar.
std::vector<mrpt::poses::CPose2D> loopPath2d();

}  // namespace coopmap::test
