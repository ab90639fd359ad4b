// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/localmap/scan_odometry_2d.h>
#include <gtest/gtest.h>

#include <random>

namespace {
using coopmap::core::ScanFrame;
using coopmap::localmap::ScanOdometry2D;
using coopmap::localmap::ScanOdometry2DParams;
using mrpt::poses::CPose2D;

struct Segment {
    Eigen::Vector2d a, b;
};

/// A 12 m x 8 m room with a 1 m pillar, an alcove and a slanted wall: enough structure to
/// constrain all three degrees of freedom everywhere.
std::vector<Segment> room() {
    const auto poly = [](std::vector<Eigen::Vector2d> v, std::vector<Segment>& out) {
        for (std::size_t i = 0; i < v.size(); ++i) out.push_back({v[i], v[(i + 1) % v.size()]});
    };
    std::vector<Segment> s;
    poly({{-2, -2}, {10, -2}, {10, 1}, {11.5, 1}, {11.5, 3}, {10, 3}, {10, 6}, {3, 6}, {-2, 4}}, s);
    poly({{4, 1}, {5, 1}, {5, 2}, {4, 2}}, s);
    return s;
}

/// A 180-beam, 180 deg scan (like the Radish logs) from `T_world_robot`, range noise `sigma`.
ScanFrame castScan(const std::vector<Segment>& world, const CPose2D& T_world_robot, double sigma,
                   std::mt19937& rng) {
    std::normal_distribution<double> noise(0.0, sigma);
    ScanFrame scan;
    scan.angle_start = -M_PI / 2;
    scan.aperture = M_PI;
    scan.max_range = 30;
    const int n = 180;
    for (int i = 0; i < n; ++i) {
        const double a = T_world_robot.phi() + scan.angle_start + scan.aperture * i / (n - 1);
        const Eigen::Vector2d o(T_world_robot.x(), T_world_robot.y()), d(std::cos(a), std::sin(a));
        double best = scan.max_range;
        for (const auto& seg : world) {
            const Eigen::Vector2d e = seg.b - seg.a;
            const double den = d.x() * e.y() - d.y() * e.x();
            if (std::abs(den) < 1e-12) continue;
            const Eigen::Vector2d w = seg.a - o;
            const double t = (w.x() * e.y() - w.y() * e.x()) / den;
            const double u = (w.x() * d.y() - w.y() * d.x()) / den;
            if (t > 0 && u >= 0 && u <= 1) best = std::min(best, t);
        }
        const bool valid = best < scan.max_range;
        scan.ranges.push_back(static_cast<float>(valid ? best + noise(rng) : scan.max_range));
        scan.valid.push_back(valid);
    }
    return scan;
}

/// A loop through the room at ~0.1 m per scan, around the pillar, turning at the far end.
std::vector<CPose2D> path() {
    std::vector<CPose2D> p;
    for (double x = 0; x < 8; x += 0.1) p.emplace_back(x, 0.0, 0.02 * x);
    for (double a = 0.16; a < M_PI; a += 0.08) p.emplace_back(8.0, 3.0 * (a / M_PI), a);
    for (double x = 8; x > 0; x -= 0.1) p.emplace_back(x, 3.0 + 0.25 * std::sin(x), M_PI);
    return p;
}

struct RunResult {
    double odom_max_error = 0, icp_max_error = 0, icp_share = 0;
};

RunResult run(double sigma, double odo_scale_error, double odo_yaw_drift, bool use_odometry) {
    std::mt19937 rng(42);
    const auto world = room();
    const auto truth = path();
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
        const auto step = odo.process(castScan(world, truth[i], sigma, rng),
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
    const auto step = odo.process(castScan(room(), CPose2D(3, 1, 0.5), 0.0, rng), CPose2D(7, 7, 1));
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
