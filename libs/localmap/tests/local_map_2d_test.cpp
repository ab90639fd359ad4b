// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/localmap/local_map_2d.h>
#include <coopmap/test/room2d.h>
#include <gtest/gtest.h>

#include <random>

namespace {
using coopmap::localmap::LocalMapBuilder2D;
using coopmap::localmap::ScanOdometry2DParams;
using mrpt::poses::CPose2D;

/// The prior of a second scan at t = 1 s when the odometry was read at 0.9 s and 1.1 s (the
/// robot moving 1 m/s along x and turning 0.5 rad/s), the first scan at t = 0 with a reading
/// at 0 s. Readings are added before the scan they follow, as the log orders them; with
/// interpolation the scan comes after the next reading too (as localmap_job holds it back).
CPose2D secondPrior(bool interpolate) {
    ScanOdometry2DParams p;
    p.loop_closure = false;
    p.odometry_interpolate = interpolate;
    LocalMapBuilder2D b(p, coopmap::localmap::MappingParams{});
    std::mt19937 rng(3);
    const auto world = coopmap::test::room2d();
    const auto at = [](double t) { return CPose2D(2 + t, 3, 0.5 * t); };
    b.addOdometry({0.0, at(0.0)});
    auto scan = coopmap::test::castScan2d(world, at(0.0), 0.0, rng);
    scan.timestamp = 0.0;
    b.addScan(scan);
    b.addOdometry({0.9, at(0.9)});
    // The reading after the scan: with interpolation the scan is held for it (holdsScans()).
    EXPECT_EQ(b.holdsScans(), interpolate);
    if (interpolate) b.addOdometry({1.1, at(1.1)});
    scan = coopmap::test::castScan2d(world, at(1.0), 0.0, rng);
    scan.timestamp = 1.0;
    return b.addScan(scan).prior;
}

TEST(LocalMapBuilder2D, InterpolatesTheOdometryToTheScanTime) {
    // The map frame is the first robot pose: the true motion to the second scan is at(1) - at(0).
    const CPose2D truth = CPose2D(3, 3, 0.5) - CPose2D(2, 3, 0);
    const CPose2D with = secondPrior(true), without = secondPrior(false);
    // Interpolated between the readings at 0.9 and 1.1 s: the motion at 1.0 s (the odometry
    // path is an arc; linear interpolation of the increment is within 1 mm here).
    EXPECT_NEAR(with.x(), truth.x(), 2e-3);
    EXPECT_NEAR(with.y(), truth.y(), 2e-3);
    EXPECT_NEAR(with.phi(), truth.phi(), 1e-3);
    // Without: the latest reading at or before the scan (0.9 s), 0.1 s of motion short.
    const CPose2D at09 = CPose2D(2.9, 3, 0.45) - CPose2D(2, 3, 0);
    EXPECT_NEAR(without.x(), at09.x(), 1e-9);
    EXPECT_NEAR(without.phi(), at09.phi(), 1e-9);
    EXPECT_GT(with.distanceTo(without), 0.09);
}

}  // namespace
