// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/registration/icp_2d.h>
#include <coopmap/test/room2d.h>
#include <gtest/gtest.h>

#include <random>

namespace {
using coopmap::registration::alignPointToLine;
using coopmap::registration::Icp2DSettings;
using coopmap::registration::LineMap2D;
using mrpt::poses::CPose2D;

/// Two walls along x at y = +-1.5: the map's from x = -10 to 10 (5 cm spacing), the scan's from
/// -8 to 8 (7 cm), with the given noise on y.
void addCorridor(std::vector<Eigen::Vector2d>& walls,
                 std::vector<Eigen::Vector2d>& scan,
                 std::mt19937& rng,
                 std::normal_distribution<double>& noise) {
    for (double x = -10; x <= 10; x += 0.05) {
        walls.emplace_back(x, 1.5 + noise(rng));
        walls.emplace_back(x, -1.5 + noise(rng));
    }
    for (double x = -8; x <= 8; x += 0.07) {
        scan.emplace_back(x, 1.5 + noise(rng));
        scan.emplace_back(x, -1.5 + noise(rng));
    }
}

std::vector<Eigen::Vector2d> scanPoints(const CPose2D& T_world_sensor, double sigma, int seed) {
    std::mt19937 rng(static_cast<unsigned>(seed));
    return coopmap::test::castScan2d(coopmap::test::room2d(), T_world_sensor, sigma, rng).points();
}

class AlignPointToLineNoise : public testing::TestWithParam<double> {};

TEST_P(AlignPointToLineNoise, RecoversAKnownOffset) {
    const double sigma = GetParam();
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    const CPose2D T_world_a(2, 1.0, 0.3);
    const LineMap2D map(scanPoints(T_world_a, sigma, 1));
    for (int trial = 0; trial < 20; ++trial) {
        const CPose2D T_a_b(0.3 * u(rng), 0.3 * u(rng), 0.1 * u(rng));  // up to 0.3 m, 6 deg
        const auto scan = scanPoints(T_world_a + T_a_b, sigma, 100 + trial);
        const auto r = alignPointToLine(map, scan, CPose2D(), Icp2DSettings{});
        EXPECT_LT(r.pose.distanceTo(T_a_b), 0.01 + 0.5 * sigma) << "trial " << trial;
        EXPECT_LT(std::abs(r.pose.phi() - T_a_b.phi()), 0.005 + 0.1 * sigma) << "trial " << trial;
        EXPECT_GT(r.inlier_fraction, 0.9);
        EXPECT_TRUE(r.converged);
    }
}
INSTANTIATE_TEST_SUITE_P(Sigmas, AlignPointToLineNoise, testing::Values(0.0, 0.01, 0.03));

TEST(AlignPointToLine, PointOrderDoesNotMatter) {
    const LineMap2D map(scanPoints(CPose2D(2, 1, 0.3), 0.01, 1));
    auto scan = scanPoints(CPose2D(2.2, 1.1, 0.35), 0.01, 2);
    const auto r1 = alignPointToLine(map, scan, CPose2D(), Icp2DSettings{});
    std::reverse(scan.begin(), scan.end());
    const auto r2 = alignPointToLine(map, scan, CPose2D(), Icp2DSettings{});
    EXPECT_LT(r1.pose.distanceTo(r2.pose), 1e-6);
}

TEST(AlignPointToLine, EmptyInputsKeepTheInitialPose) {
    const LineMap2D empty({});
    const auto scan = scanPoints(CPose2D(2, 1, 0.3), 0.0, 1);
    const auto r = alignPointToLine(empty, scan, CPose2D(1, 2, 3), Icp2DSettings{});
    EXPECT_EQ(r.pose, CPose2D(1, 2, 3));
    EXPECT_FALSE(r.converged);
    const LineMap2D map(scan);
    EXPECT_EQ(alignPointToLine(map, {}, CPose2D(1, 2, 0.5), Icp2DSettings{}).pose,
              CPose2D(1, 2, 0.5));
}

TEST(ScoreAlignment, IsZeroAtTheTruthAndGrowsWithTheError) {
    const auto pts = scanPoints(CPose2D(2, 1, 0.3), 0.0, 1);
    const LineMap2D map(pts);
    const auto at_truth = coopmap::registration::scoreAlignment(map, pts, CPose2D(), 1.0);
    EXPECT_NEAR(at_truth.mean_squared, 0.0, 1e-12);
    EXPECT_EQ(at_truth.matched_fraction, 1.0);
    const auto off = coopmap::registration::scoreAlignment(map, pts, CPose2D(0.2, 0, 0), 1.0);
    EXPECT_GT(off.mean_squared, 1e-3);
    const auto far = coopmap::registration::scoreAlignment(map, pts, CPose2D(50, 0, 0), 1.0);
    EXPECT_EQ(far.matched, 0u);
}

}  // namespace

TEST(AlignPointToLine, CovarianceIsLargeAlongACorridorAndSmallAcrossIt) {
    // Two long parallel walls along x: x is unconstrained, y and phi are well constrained.
    std::mt19937 rng(5);
    // (Noise tilts the PCA normals, which then pin x a little: at 1 cm noise on 5 cm spacing the
    // x deviation comes out ~1.4 cm, an artefact of the normals; 2 mm keeps it honest here.)
    std::normal_distribution<double> noise(0, 0.002);
    std::vector<Eigen::Vector2d> walls, scan;
    addCorridor(walls, scan, rng, noise);
    const LineMap2D map(walls);
    const auto r = alignPointToLine(map, scan, CPose2D(0, 0.05, 0.01), Icp2DSettings{});
    EXPECT_LT(std::abs(r.pose.y()), 0.005);
    EXPECT_GT(r.covariance(0, 0), 1e3 * r.covariance(1, 1));
    EXPECT_LT(std::sqrt(r.covariance(1, 1)), 0.005);
    EXPECT_GT(r.covariance(1, 1), 0.0);

    // In a room every direction is constrained: all standard deviations are small, and of the
    // order of the actual error (the covariance treats points as independent: optimistic).
    const CPose2D T_world_a(2, 1.0, 0.3);
    const LineMap2D room(scanPoints(T_world_a, 0.02, 1));
    const CPose2D T_a_b(0.2, -0.1, 0.05);
    const auto rr =
        alignPointToLine(room, scanPoints(T_world_a + T_a_b, 0.02, 2), CPose2D(), Icp2DSettings{});
    for (int k = 0; k < 3; ++k) {
        EXPECT_GT(rr.covariance(k, k), 0.0);
        EXPECT_LT(std::sqrt(rr.covariance(k, k)), 0.01) << k;
    }
    EXPECT_LT(rr.pose.distanceTo(T_a_b), 0.02);
}

TEST(AlignPointToLine, DegenerateDirectionIsLeftToThePrior) {
    // A corridor along x and one short stub across it (9 points, e.g. a person's legs), seen
    // in the map at x = 5 and in the scan at x = 5.3: that stub drags the unremapped estimate
    // 0.3 m along the corridor away from a (correct) prior at 0.
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0, 0.003);
    std::vector<Eigen::Vector2d> walls, scan;
    addCorridor(walls, scan, rng, noise);
    for (double y = -0.2; y <= 0.201; y += 0.05) {
        walls.emplace_back(5.0 + noise(rng), y);
        scan.emplace_back(5.3 + noise(rng), y);
    }
    const LineMap2D map(walls);
    Icp2DSettings s;
    s.prior_information.diagonal() << 1 / (0.05 * 0.05), 1 / (0.05 * 0.05), 1 / (0.02 * 0.02);
    const CPose2D start(0, 0.05, 0.0);
    const auto plain = alignPointToLine(map, scan, start, s);
    s.degenerate_min_points = 15;
    const auto remapped = alignPointToLine(map, scan, start, s);
    EXPECT_LT(plain.min_constraint, 15);  // only the stub and the normals' noise face x
    EXPECT_TRUE(remapped.degenerate);
    EXPECT_FALSE(plain.degenerate);
    EXPECT_LT(plain.pose.x(), -0.1);                // pulled along the corridor by the stub
    EXPECT_LT(std::abs(remapped.pose.x()), 0.01);   // x stays at the prior
    EXPECT_LT(std::abs(remapped.pose.y()), 0.005);  // y still comes from the walls
    EXPECT_LT(std::abs(plain.pose.y()), 0.005);
}

namespace {
using coopmap::registration::scoreScanMatch;

/// The room seen from several poses (the local map of a scan-to-map odometry).
std::vector<Eigen::Vector2d> roomMap() {
    std::vector<Eigen::Vector2d> all;
    int seed = 10;
    for (const CPose2D& T :
         {CPose2D(2, 1, 0.3), CPose2D(3.3, 2.8, 0.7), CPose2D(6, 4, 2.0), CPose2D(9, 2, -2.5)}) {
        for (const auto& p : scanPoints(T, 0.0, seed++)) {
            const auto q = T.composePoint(mrpt::math::TPoint2D(p.x(), p.y()));
            all.emplace_back(q.x, q.y);
        }
    }
    return all;
}

TEST(ScoreScanMatch, TightShareDropsAndSeeThroughGrowsWithAYawError) {
    const LineMap2D map(roomMap());
    const CPose2D truth(3, 3, 0.8);
    const auto scan = scanPoints(truth, 0.005, 5);
    const Eigen::Vector2d sensor(0, 0);
    const auto at = scoreScanMatch(map, scan, truth, sensor, 0.03, 0.2, 0.3, M_PI / 180);
    EXPECT_GT(at.tight_fraction, 0.9);
    EXPECT_LT(at.see_through, 0.01);
    EXPECT_GT(at.in_view, 100u);
    for (const double yaw_deg : {5.0, -5.0}) {
        const CPose2D off(truth.x(), truth.y(), truth.phi() + yaw_deg * M_PI / 180);
        const auto s = scoreScanMatch(map, scan, off, sensor, 0.03, 0.2, 0.3, M_PI / 180);
        // At ICP's usual 0.2 m gate most points still match; at 3 cm they do not.
        EXPECT_GT(coopmap::registration::scoreAlignment(map, scan, off, 0.2).matched_fraction, 0.5);
        EXPECT_LT(s.tight_fraction, at.tight_fraction - 0.3) << yaw_deg;
        EXPECT_GT(s.see_through, at.see_through + 0.02) << yaw_deg;
    }
}

TEST(ScoreScanMatch, AWallInFreeSpaceIsSeenThrough) {
    // The scan sees a wall 4 m ahead; the map has it at 4 m and another one at 2 m.
    std::vector<Eigen::Vector2d> scan, walls;
    for (double y = -1; y <= 1; y += 0.05) scan.emplace_back(4, y);
    walls = scan;
    const auto alone = scoreScanMatch(
        LineMap2D(walls), scan, CPose2D(), Eigen::Vector2d::Zero(), 0.03, 0.2, 0.3, M_PI / 180);
    EXPECT_EQ(alone.violations, 0u);
    EXPECT_NEAR(alone.tight_fraction, 1.0, 1e-12);
    for (double y = -0.5; y <= 0.5; y += 0.05) walls.emplace_back(2, y);
    const auto both = scoreScanMatch(
        LineMap2D(walls), scan, CPose2D(), Eigen::Vector2d::Zero(), 0.03, 0.2, 0.3, M_PI / 180);
    EXPECT_GE(both.violations, 20u);  // the 21 points of the near wall
    EXPECT_NEAR(both.tight_fraction, 1.0, 1e-12);
    // A wall behind the returns (the scan cannot see it) is no violation.
    std::vector<Eigen::Vector2d> behind = scan;
    for (double y = -1; y <= 1; y += 0.05) behind.emplace_back(6, y);
    const auto far = scoreScanMatch(
        LineMap2D(behind), scan, CPose2D(), Eigen::Vector2d::Zero(), 0.03, 0.2, 0.3, M_PI / 180);
    EXPECT_EQ(far.violations, 0u);
}
}  // namespace
