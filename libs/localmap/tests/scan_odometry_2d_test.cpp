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
