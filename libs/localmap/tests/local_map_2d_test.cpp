// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/localmap/local_map_2d.h>
#include <coopmap/test/room2d.h>
#include <gtest/gtest.h>

#include <cmath>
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
    // Regular readings every 50 ms in between (the stamp check wants a clean stretch).
    for (int k = 1; k < 18; ++k) b.addOdometry({0.05 * k, at(0.05 * k)});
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

namespace {
/// A second scan's prior and odometry weight: the first scan at t = 0 after a reading at 0 (the
/// robot at at(0)), readings every 50 ms on time up to reading `a` = (stamp, true time), the
/// scan (stamped `scan_stamp`, cast from the pose at `scan_time`), reading `b`; the scan held
/// for `b` as localmap_job does. With `burst_back` >= 0 the reading that many readings before
/// `a` is stamped 0.3 ms after the one before it (a burst there).
struct PriorCase {
    CPose2D prior;
    double weight = 0;
};
CPose2D at(double t) { return CPose2D(2 + t, 3, 0.5 * t); }
/// The reading at t = 0 and the first scan, cast at at(0).
void addFirstScan(LocalMapBuilder2D& builder,
                  const std::vector<coopmap::test::Segment2D>& world,
                  std::mt19937& rng) {
    builder.addOdometry({0.0, at(0.0)});
    auto scan = coopmap::test::castScan2d(world, at(0.0), 0.0, rng);
    scan.timestamp = 0.0;
    builder.addScan(scan);
}
PriorCase heldScanPrior(const ScanOdometry2DParams& p,
                        std::pair<double, double> a,
                        double scan_stamp,
                        double scan_time,
                        std::pair<double, double> b,
                        int burst_back = -1) {
    LocalMapBuilder2D builder(p, coopmap::localmap::MappingParams{});
    std::mt19937 rng(5);
    const auto world = coopmap::test::room2d();
    addFirstScan(builder, world, rng);
    const int n = static_cast<int>(std::lround(a.second / 0.05));  // readings before a, and 0
    for (int k = 1; k < n; ++k) {
        const bool burst = n - k == burst_back;
        builder.addOdometry({burst ? 0.05 * (k - 1) + 3e-4 : 0.05 * k, at(0.05 * k)});
    }
    builder.addOdometry({a.first, at(a.second)});
    builder.addOdometry({b.first, at(b.second)});
    auto scan = coopmap::test::castScan2d(world, at(scan_time), 0.0, rng);
    scan.timestamp = scan_stamp;
    PriorCase c;
    c.prior = builder.addScan(scan).prior;
    c.weight = builder.odometryWeight();
    return c;
}
}  // namespace

TEST(LocalMapBuilder2D, InterpolatesOnlyBetweenReadingsWhoseStampsFitTheirMotion) {
    ScanOdometry2DParams gated;
    gated.loop_closure = false;
    gated.odometry_interpolate = true;
    ScanOdometry2DParams plain = gated;  // the interpolation without the stamp check
    plain.interpolate_max_speed = plain.interpolate_max_turn_rate = 1e9;
    plain.interpolate_clean_readings = 0;
    const auto motion = [](double t) { return at(t) - at(0.0); };  // the map frame: robot 0
    const auto err = [](const CPose2D& p, const CPose2D& q) {
        return std::pair(p.distanceTo(q), std::abs(std::remainder(p.phi() - q.phi(), 2 * M_PI)));
    };

    // A burst (as in the raw intel log, where each scan carries the pose of the reading logged
    // just before it): the scan was taken at reading a's pose (1.0 s) and a, the scan and
    // reading b (measured at 1.1 s) were delivered and stamped within 0.6 ms:
    // 0.1 m and 2.9 deg between stamps 0.6 ms apart (167 m/s). Plain interpolation puts the
    // scan half way to b; the check keeps reading a.
    {
        const auto p = heldScanPrior(plain, {1.0, 1.0}, 1.0003, 1.0, {1.0006, 1.1});
        const auto g = heldScanPrior(gated, {1.0, 1.0}, 1.0003, 1.0, {1.0006, 1.1});
        EXPECT_NEAR(p.weight, 0.5, 1e-3);
        EXPECT_GT(err(p.prior, motion(1.0)).first, 0.04);
        EXPECT_GT(err(p.prior, motion(1.0)).second, 1.2 * M_PI / 180);
        EXPECT_EQ(g.weight, -2);  // the latest reading, the stamps not trusted
        EXPECT_LT(err(g.prior, motion(1.0)).first, 1e-9);
        EXPECT_LT(err(g.prior, motion(1.0)).second, 1e-9);
    }
    // A gap (as in aces at 542.75 s: 2.95 s without a message, the odometry turned 61 deg):
    // readings 2 s apart whose motion (2 m, 57 deg) fits the interval, the scan stamped near
    // its end. The stamps are trusted and the scan interpolated; the latest reading would be
    // 1.9 m off.
    {
        const auto p = heldScanPrior(plain, {1.0, 1.0}, 2.9, 2.9, {3.0, 3.0});
        const auto g = heldScanPrior(gated, {1.0, 1.0}, 2.9, 2.9, {3.0, 3.0});
        EXPECT_NEAR(g.weight, 0.95, 1e-6);
        EXPECT_LT(g.prior.distanceTo(p.prior), 1e-9);
        EXPECT_LT(err(g.prior, motion(2.9)).first, 0.05);
        EXPECT_GT(err(at(1.0) - at(0.0), motion(2.9)).first, 1.5);
    }
    // Regular stamps (0.2 s apart, 1 m/s, 29 deg/s): interpolated to the scan's time either way.
    {
        const auto p = heldScanPrior(plain, {0.9, 0.9}, 1.0, 1.0, {1.1, 1.1});
        const auto g = heldScanPrior(gated, {0.9, 0.9}, 1.0, 1.0, {1.1, 1.1});
        EXPECT_NEAR(g.weight, 0.5, 1e-6);
        EXPECT_LT(g.prior.distanceTo(p.prior), 1e-9);
        EXPECT_LT(err(g.prior, motion(1.0)).first, 2e-3);
        EXPECT_LT(err(g.prior, motion(1.0)).second, 1e-3);
        EXPECT_GT(err(at(0.9) - at(0.0), motion(1.0)).first, 0.09);  // the latest reading's error
    }
    // A burst 5 readings before the scan: the stamps around the scan look regular (0.2 s),
    // but the stretch is not clean for 16 readings yet, so the latest reading again; once 16
    // clean intervals have passed (the burst 17 readings back), interpolated.
    {
        const auto g5 = heldScanPrior(gated, {0.9, 0.9}, 1.0, 1.0, {1.1, 1.1}, 5);
        const auto g17 = heldScanPrior(gated, {0.9, 0.9}, 1.0, 1.0, {1.1, 1.1}, 17);
        ScanOdometry2DParams any = gated;
        any.interpolate_clean_readings = 0;
        const auto a5 = heldScanPrior(any, {0.9, 0.9}, 1.0, 1.0, {1.1, 1.1}, 5);
        EXPECT_EQ(g5.weight, -2);
        EXPECT_LT(err(g5.prior, at(0.9) - at(0.0)).first, 1e-9);
        EXPECT_NEAR(g17.weight, 0.5, 1e-6);
        EXPECT_NEAR(a5.weight, 0.5, 1e-6);
        EXPECT_LT(err(g17.prior, motion(1.0)).first, 2e-3);
    }
    // A repeated reading (same stamp, same pose, as aces has one) 5 readings back, with jitter
    // on: the check uses the readings as given, and a repeat neither breaks nor extends the run.
    {
        ScanOdometry2DParams j = gated;
        j.jitter_xy = 0.001;
        j.jitter_yaw = 0.01 * M_PI / 180;
        LocalMapBuilder2D builder(j, coopmap::localmap::MappingParams{});
        std::mt19937 rng(5);
        const auto world = coopmap::test::room2d();
        addFirstScan(builder, world, rng);
        for (int k = 1; k <= 18; ++k) {
            builder.addOdometry({0.05 * k, at(0.05 * k)});
            if (k == 13) builder.addOdometry({0.05 * k, at(0.05 * k)});
        }
        builder.addOdometry({1.1, at(1.1)});
        auto scan = coopmap::test::castScan2d(world, at(1.0), 0.0, rng);
        scan.timestamp = 1.0;
        builder.addScan(scan);
        EXPECT_NEAR(builder.odometryWeight(), 0.5, 1e-6);
    }
    // Too fast a turn between regular stamps (0.2 s, 100 deg: 500 deg/s) is not trusted either.
    {
        ScanOdometry2DParams p = gated;
        EXPECT_FALSE(coopmap::localmap::interpolationTrusted(p, 0.2, CPose2D(0.1, 0, 1.745)));
        EXPECT_TRUE(coopmap::localmap::interpolationTrusted(p, 0.2, CPose2D(0.1, 0, 0.5)));
        EXPECT_FALSE(coopmap::localmap::interpolationTrusted(p, 0.2, CPose2D(0.5, 0, 0)));
        EXPECT_FALSE(coopmap::localmap::interpolationTrusted(p, 0.0, CPose2D(0, 0, 0)));
    }
}
