// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/localmap/loop_closure_2d.h>
#include <coopmap/test/room2d.h>
#include <gtest/gtest.h>

#include <random>

namespace {
using coopmap::localmap::LoopClosure2D;
using coopmap::localmap::ScanOdometry2DParams;
using coopmap::test::Segment2D;
using mrpt::poses::CPose2D;

/// A 4 m wide corridor around a 26 m x 16 m block (centre line: the rectangle (0,0)-(30,20)),
/// with small pillars at irregular places so that each stretch is constrained along its axis.
std::vector<Segment2D> corridorLoop() {
    std::vector<Segment2D> s;
    const auto poly = [&s](std::vector<Eigen::Vector2d> v) {
        for (std::size_t i = 0; i < v.size(); ++i) s.push_back({v[i], v[(i + 1) % v.size()]});
    };
    poly({{-2, -2}, {32, -2}, {32, 22}, {-2, 22}});
    poly({{2, 2}, {28, 2}, {28, 18}, {2, 18}});
    const std::vector<Eigen::Vector2d> pillars{{5, -1.4},
                                               {12, -1.2},
                                               {21, -1.5},
                                               {31.4, 6},
                                               {31.3, 13},
                                               {25, 21.4},
                                               {14, 21.3},
                                               {6, 21.5},
                                               {-1.4, 15},
                                               {-1.3, 7}};
    for (const auto& c : pillars) {
        const double h = 0.2;
        poly({c + Eigen::Vector2d(-h, -h),
              c + Eigen::Vector2d(h, -h),
              c + Eigen::Vector2d(h, h),
              c + Eigen::Vector2d(-h, h)});
    }
    return s;
}

/// Straight legs at 0.1 m a step, turning on the spot at each corner (9 deg a step).
std::vector<CPose2D> legs(const std::vector<Eigen::Vector2d>& corners) {
    std::vector<CPose2D> p;
    double phi = std::atan2(corners[1].y() - corners[0].y(), corners[1].x() - corners[0].x());
    for (std::size_t i = 0; i + 1 < corners.size(); ++i) {
        const Eigen::Vector2d a = corners[i], b = corners[i + 1];
        const double target = std::atan2(b.y() - a.y(), b.x() - a.x());
        const double turn = std::remainder(target - phi, 2 * M_PI);
        const int n = static_cast<int>(std::ceil(std::abs(turn) / (9 * M_PI / 180)));
        for (int k = 1; k <= n; ++k) p.emplace_back(a.x(), a.y(), phi + turn * k / n);
        phi = target;
        const double len = (b - a).norm();
        for (double t = 0; t < len; t += 0.1) {
            const Eigen::Vector2d q = a + (b - a) * (t / len);
            p.emplace_back(q.x(), q.y(), phi);
        }
    }
    return p;
}

struct LoopRun {
    double end_error = 0, max_error = 0;
    LoopClosure2D::Stats stats;
};

/// Dead reckoning with a scale error and a yaw drift per metre, fed to the loop closure at
/// every step; the estimate follows each optimisation (as the scan-to-map odometry does).
LoopRun runLoop(const std::vector<Segment2D>& world,
                const std::vector<CPose2D>& truth,
                double scale_error,
                double yaw_per_m,
                bool closure,
                ScanOdometry2DParams params = {}) {
    std::mt19937 rng(7);
    params.loop_closure = closure;
    LoopClosure2D loop(params);
    CPose2D est = truth.front();
    double path = 0;
    LoopRun r;
    for (std::size_t i = 0; i < truth.size(); ++i) {
        if (i > 0) {
            const CPose2D inc = truth[i] - truth[i - 1];
            const double len = inc.norm();
            est = est + CPose2D(inc.x() * (1 + scale_error), inc.y(), inc.phi() + yaw_per_m * len);
            path += len * (1 + scale_error);
        }
        if (closure) {
            const auto scan = coopmap::test::castScan2d(world, truth[i], 0.01, rng);
            if (loop.addKeyscan(est, scan.points(), path, Eigen::Matrix3d::Identity() * 1e-4))
                est = loop.correct(est, path);
        }
        r.max_error = std::max(r.max_error, est.distanceTo(truth[i]));
    }
    r.end_error = est.distanceTo(truth.back());
    r.stats = loop.stats();
    return r;
}

TEST(LoopClosure2D, ClosingTheLoopRemovesMostOfTheDrift) {
    const auto world = corridorLoop();
    // 1.3 rounds of the 100 m loop.
    const auto truth = legs({{0, 0}, {30, 0}, {30, 20}, {0, 20}, {0, 0}, {30, 0}, {30, 10}});
    const auto before = runLoop(world, truth, 0.01, 0.05 * M_PI / 180, false);
    const auto after = runLoop(world, truth, 0.01, 0.05 * M_PI / 180, true);
    EXPECT_GT(before.end_error, 1.0);
    EXPECT_LT(after.end_error, 0.25 * before.end_error)
        << "before " << before.end_error << " after " << after.end_error;
    EXPECT_GE(after.stats.accepted, 2);
    EXPECT_GE(after.stats.optimisations, 1);
}

TEST(LoopClosure2D, RejectsAClosureAlongAFeaturelessCorridor) {
    // Two parallel walls 2 m apart, 200 m long: on the way back the old submap fits at any
    // offset along the axis, so an ICP "closure" there would pin an along-axis position that
    // nothing measured (the 5 % odometry error, metres by now, or any other); it must be refused.
    const std::vector<Segment2D> world{{{-100, -1}, {100, -1}}, {{-100, 1}, {100, 1}}};
    const auto truth = legs({{0, 0}, {35, 0}, {0, 0}});
    const auto before = runLoop(world, truth, 0.05, 0.0, false);
    const auto after = runLoop(world, truth, 0.05, 0.0, true);
    EXPECT_GT(after.stats.candidates, 0);
    EXPECT_EQ(after.stats.accepted, 0);
    EXPECT_EQ(after.stats.optimisations, 0);
    EXPECT_NEAR(after.end_error, before.end_error, 1e-9);
    // What refuses them is the constraint check: without it the same closures pass.
    ScanOdometry2DParams unchecked;
    unchecked.loop_min_constraint = 0;
    const auto loose = runLoop(world, truth, 0.05, 0.0, true, unchecked);
    EXPECT_GT(loose.stats.verified, 0);
}

}  // namespace
