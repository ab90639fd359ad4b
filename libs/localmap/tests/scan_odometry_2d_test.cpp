// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/localmap/scan_odometry_2d.h>
#include <coopmap/test/room2d.h>
#include <gtest/gtest.h>

#include <random>

namespace {
using coopmap::core::ScanFrame;
using coopmap::localmap::ScanOdometry2D;
using coopmap::localmap::ScanOdometry2DParams;
using mrpt::poses::CPose2D;

struct RunResult {
    double odom_max_error = 0, icp_max_error = 0, icp_share = 0;
};

RunResult run(double sigma, double odo_scale_error, double odo_yaw_drift, bool use_odometry) {
    std::mt19937 rng(42);
    const auto world = coopmap::test::room2d();
    const auto truth = coopmap::test::loopPath2d();
    ScanOdometry2D odo{ScanOdometry2DParams{}};
    CPose2D odom;  // corrupted wheel odometry, integrated
    RunResult r;
    int icp_used = 0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
        if (i > 0) {
            CPose2D inc = truth[i] - truth[i - 1];
            inc = CPose2D(inc.x() * (1 + odo_scale_error), inc.y(), inc.phi() + odo_yaw_drift);
            odom = odom + inc;
        }
        const auto step = odo.process(coopmap::test::castScan2d(world, truth[i], sigma, rng),
                                      use_odometry ? std::optional(odom) : std::nullopt);
        icp_used += step.icp_used;
        const CPose2D true_rel = truth[i] - truth[0];
        r.icp_max_error = std::max(r.icp_max_error, step.T_map_robot.distanceTo(true_rel));
        r.odom_max_error = std::max(r.odom_max_error, odom.distanceTo(true_rel));
    }
    r.icp_share = static_cast<double>(icp_used) / static_cast<double>(truth.size() - 1);
    return r;
}

class ScanOdometry2DNoise : public testing::TestWithParam<double> {};

TEST_P(ScanOdometry2DNoise, CorrectsBiasedWheelOdometry) {
    const double sigma = GetParam();
    // 3 % scale error and 0.4 deg of yaw drift per scan: wheel odometry alone drifts metres.
    const auto r = run(sigma, 0.03, 0.4 * M_PI / 180, true);
    EXPECT_GT(r.odom_max_error, 0.5);
    EXPECT_LT(r.icp_max_error, 0.05 + 2 * sigma) << "sigma " << sigma;
    EXPECT_GT(r.icp_share, 0.95);
}
INSTANTIATE_TEST_SUITE_P(Sigmas, ScanOdometry2DNoise, testing::Values(0.0, 0.01, 0.03));

TEST(ScanOdometry2D, WorksWithoutOdometry) {
    const auto r = run(0.01, 0.0, 0.0, false);
    EXPECT_LT(r.icp_max_error, 0.08);
}

TEST(ScanOdometry2D, FirstScanIsTheOrigin) {
    std::mt19937 rng(1);
    ScanOdometry2D odo{ScanOdometry2DParams{}};
    const auto step = odo.process(
        coopmap::test::castScan2d(coopmap::test::room2d(), CPose2D(3, 1, 0.5), 0.0, rng),
        CPose2D(7, 7, 1));
    EXPECT_EQ(step.T_map_robot, CPose2D());
    EXPECT_TRUE(step.keyscan);
    EXPECT_GT(odo.mapPoints().size(), 100u);
}

TEST(ScanOdometry2D, EmptyScansKeepThePrior) {
    ScanOdometry2D odo{ScanOdometry2DParams{}};
    ScanFrame empty;
    (void)odo.process(empty, CPose2D(0, 0, 0));
    const auto step = odo.process(empty, CPose2D(1, 0, 0));
    EXPECT_FALSE(step.icp_used);
    EXPECT_NEAR(step.T_map_robot.x(), 1.0, 1e-12);
}

}  // namespace

namespace {
/// Turning on the spot in the room at `turn` per scan, the wheel odometry reading
/// `odo_share` of each turn; the largest yaw error [deg] of the estimate.
double inPlaceTurnYawError(bool multi_start,
                           double turn,
                           double odo_share,
                           int scans,
                           double prior_sigma_yaw = 2 * M_PI / 180) {
    std::mt19937 rng(7);
    const auto world = coopmap::test::room2d();
    ScanOdometry2DParams p;
    p.multi_start = multi_start;
    p.prior_sigma_yaw = prior_sigma_yaw;
    ScanOdometry2D odo{p};
    CPose2D truth(3, 3, 0.2), odom;
    double worst = 0;
    for (int i = 0; i < scans; ++i) {
        if (i > 0) {
            // Slow at first (the map is built), then the fast turn.
            const double dphi = i < 10 ? 2 * M_PI / 180 : turn;
            truth = truth + CPose2D(0, 0, dphi);
            odom = odom + CPose2D(0, 0, i < 10 ? dphi : odo_share * dphi);
        }
        const auto step = odo.process(coopmap::test::castScan2d(world, truth, 0.01, rng), odom);
        const double truth_yaw = truth.phi() - 0.2;
        worst = std::max(
            worst,
            std::abs(std::remainder(step.T_map_robot.phi() - truth_yaw, 2 * M_PI)) * 180 / M_PI);
    }
    return worst;
}
}  // namespace

TEST(ScanOdometry2D, MultiStartEscapesAWrongPriorInAFastTurn) {
    // 10 deg a scan, the odometry reading 30 % of it, and a prior so tight (0.1 deg) that the
    // ICP stays near it: 7 deg behind after one scan. The extra starts, chosen by the tight-gate
    // / see-through score, follow the true turn.
    const double tight = 0.1 * M_PI / 180;
    EXPECT_GT(inPlaceTurnYawError(false, 10 * M_PI / 180, 0.3, 30, tight), 5.0);
    EXPECT_LT(inPlaceTurnYawError(true, 10 * M_PI / 180, 0.3, 30, tight), 0.5);
    // Without any odometry turn (a wheel-slip turn of 15 deg a scan), likewise.
    EXPECT_GT(inPlaceTurnYawError(false, 15 * M_PI / 180, 0.0, 30, tight), 20.0);
    EXPECT_LT(inPlaceTurnYawError(true, 15 * M_PI / 180, 0.0, 30, tight), 0.5);
}

TEST(ScanOdometry2D, MultiStartKeepsGoodMatches) {
    // Right odometry and the default prior: the first result is kept (no replacement by a
    // margin-less neighbour), the same accuracy as without.
    const double off = inPlaceTurnYawError(false, 10 * M_PI / 180, 1.0, 30);
    const double on = inPlaceTurnYawError(true, 10 * M_PI / 180, 1.0, 30);
    EXPECT_LT(off, 0.3);
    EXPECT_LT(on, 0.3);
}

namespace {
using coopmap::test::Segment2D;

/// A 2 m wide corridor along x whose ends are out of range, and a box across it (a cart, 0.8 m
/// wide, 0.3 m deep) whose near face is at `box_x`.
std::vector<Segment2D> corridorWithBox(double box_x) {
    std::vector<Segment2D> w{{{-100, -1}, {200, -1}}, {{-100, 1}, {200, 1}}};
    const double x0 = box_x, x1 = box_x + 0.3, y0 = -0.4, y1 = 0.4;
    w.push_back({{x0, y0}, {x0, y1}});
    w.push_back({{x0, y1}, {x1, y1}});
    w.push_back({{x1, y1}, {x1, y0}});
    w.push_back({{x1, y0}, {x0, y0}});
    return w;
}

/// The robot drives along the corridor at 5 cm a scan with exact odometry; a cart stands 3 m
/// ahead while the map is built and then is pushed away at 25 cm a scan. Nothing but the cart
/// faces the corridor's axis. Returns the largest error of the estimate [m].
double corridorCartError(const ScanOdometry2DParams& p) {
    std::mt19937 rng(3);
    ScanOdometry2D odo{p};
    double worst = 0, box = 3.0;
    for (int i = 0; i < 60; ++i) {
        const CPose2D truth(0.05 * i, 0.0, 0.0);
        if (i >= 30) box += 0.25;
        const auto step =
            odo.process(coopmap::test::castScan2d(corridorWithBox(box), truth, 0.005, rng), truth);
        worst = std::max(worst, step.T_map_robot.distanceTo(truth));
    }
    return worst;
}
}  // namespace

TEST(ScanOdometry2D, WeakGateHoldsACorridorSlideAgainstTheOdometry) {
    // The cart drags the scans back along the axis (its moved face matches its older copies in
    // the map); the walls cannot stop it. The gate holds the axis at the odometry.
    ScanOdometry2DParams p;  // the defaults: gate on
    const double on = corridorCartError(p);
    p.weak_gate_min_points = 0;
    const double off = corridorCartError(p);
    EXPECT_GT(off, 0.3);
    EXPECT_LT(on, 0.05);
}

TEST(ScanOdometry2D, WeakGateLeavesWellConstrainedCorrections) {
    // In the room every direction is constrained: a 0.3 m wheel slip (the odometry jumps
    // sideways in one scan) is still corrected by the ICP with the gate on.
    std::mt19937 rng(5);
    const auto world = coopmap::test::room2d();
    const auto truth = coopmap::test::loopPath2d();
    ScanOdometry2D odo{ScanOdometry2DParams{}};
    double worst = 0;
    for (std::size_t i = 0; i < 60; ++i) {
        CPose2D odom = truth[i] - truth[0];
        if (i >= 30) odom = CPose2D(0, 0.3, 0) + odom;
        const auto step = odo.process(coopmap::test::castScan2d(world, truth[i], 0.01, rng), odom);
        worst = std::max(worst, step.T_map_robot.distanceTo(truth[i] - truth[0]));
    }
    EXPECT_LT(worst, 0.05);
}

TEST(ScanOdometry2D, WeakGateAgainstTheWheelsHoldsTheCartOfAWholeMatch) {
    // The cart's slide is matched at over 0.9 of the scan, so weak_gate_doubtful_only alone lets
    // it pass; it drives the robot backwards against forward odometry steps, which
    // weak_gate_against_wheels holds.
    ScanOdometry2DParams p;
    p.weak_gate_doubtful_only = true;
    const double doubtful_only = corridorCartError(p);
    p.weak_gate_against_wheels = true;
    const double against_wheels = corridorCartError(p);
    EXPECT_GT(doubtful_only, 0.3);
    EXPECT_LT(against_wheels, 0.05);
}

namespace {
/// The corridor with a fixed recess in its left wall at x = 3 m (0.6 m of wall facing the
/// axis), the only thing that fixes the position along it: a weak but true constraint. The
/// robot drives at 5 cm a scan; from scan 30 the odometry is 0.15 m ahead (a wheel slip). The
/// constant-velocity start, which would take such a single step, is off to isolate the gate.
/// Returns the largest error of the estimate over the last 20 scans [m].
double corridorSlipError(const ScanOdometry2DParams& p) {
    std::mt19937 rng(7);
    const std::vector<Segment2D> w{{{-100, -1}, {200, -1}},
                                   {{-100, 1}, {3, 1}},
                                   {{3, 1}, {3, 0.4}},
                                   {{3, 0.4}, {3.3, 0.4}},
                                   {{3.3, 0.4}, {3.3, 1}},
                                   {{3.3, 1}, {200, 1}}};
    ScanOdometry2D odo{p};
    double worst = 0;
    for (int i = 0; i < 60; ++i) {
        const CPose2D truth(0.05 * i, 0.0, 0.0);
        const CPose2D odom(0.05 * i + (i >= 30 ? 0.15 : 0.0), 0.0, 0.0);
        const auto step = odo.process(coopmap::test::castScan2d(w, truth, 0.005, rng), odom);
        if (i >= 40) worst = std::max(worst, step.T_map_robot.distanceTo(truth));
    }
    return worst;
}
}  // namespace

TEST(ScanOdometry2D, WeakGateDoubtfulOnlyLeavesAWeakButCleanCorrection) {
    // The recess matches tightly and the scan is matched whole: with weak_gate_doubtful_only
    // the ICP's correction of the slip stands; the gate on every weak match holds the axis at
    // the slipped odometry.
    ScanOdometry2DParams p;
    p.constant_velocity_hypothesis = false;
    p.weak_gate_doubtful_only = true;
    const double doubtful_only = corridorSlipError(p);
    p.weak_gate_doubtful_only = false;
    const double every = corridorSlipError(p);
    EXPECT_LT(doubtful_only, 0.05);
    EXPECT_GT(every, 0.1);
    // The slip made the odometry over-read: the correction moves the robot less far than its
    // wheels, towards standing still, which weak_gate_against_wheels leaves alone.
    p.weak_gate_doubtful_only = true;
    p.weak_gate_against_wheels = true;
    EXPECT_LT(corridorSlipError(p), 0.05);
}
