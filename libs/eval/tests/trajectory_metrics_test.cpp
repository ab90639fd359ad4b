// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/eval/trajectory_metrics.h>
#include <gtest/gtest.h>

#include <random>

namespace {
using coopmap::core::Trajectory;
using coopmap::eval::EvalParams;
using coopmap::eval::evaluateTrajectory;
using mrpt::poses::CPose3D;

/// A 2 m x 1 m/s lawn-mower-like loop: straight runs and turns, 0.1 s steps.
Trajectory groundTruth(int n = 600) {
    Trajectory gt;
    double x = 0, y = 0, yaw = 0;
    for (int i = 0; i < n; ++i) {
        const double t = 0.1 * i;
        gt.push_back(t, CPose3D(x, y, 0.0, yaw, 0, 0));
        const double w = (i / 100) % 2 ? 0.0 : 0.3;  // alternate straight and turning
        yaw += w * 0.1;
        x += 0.1 * std::cos(yaw);
        y += 0.1 * std::sin(yaw);
    }
    return gt;
}

TEST(EvaluateTrajectory, PerfectEstimateHasZeroErrors) {
    const auto gt = groundTruth();
    const auto m = evaluateTrajectory(gt, gt, EvalParams{});
    EXPECT_EQ(m.matched, gt.size());
    EXPECT_LT(m.ate_rmse, 1e-9);
    EXPECT_LT(m.endpoint_error, 1e-9);
    EXPECT_LT(m.rpe_percent, 1e-9);
    EXPECT_GT(m.rpe_segments, 400u);
    EXPECT_NEAR(m.path_length, gt.pathLength(), 1e-9);
}

TEST(EvaluateTrajectory, RigidOffsetOfTheWholeEstimateIsNotAnError) {
    const auto gt = groundTruth();
    const auto est = gt.transformed(CPose3D(5, -3, 0.2, 1.0, 0, 0));
    const auto m = evaluateTrajectory(est, gt, EvalParams{});
    EXPECT_LT(m.ate_rmse, 1e-6);
    EXPECT_LT(m.endpoint_error, 1e-6);
    EXPECT_LT(m.rpe_percent, 1e-6);
}

TEST(EvaluateTrajectory, ScaleDriftGivesItsPercentage) {
    // Every step 2 % too long: end point and relative errors are both 2 % of the path.
    Trajectory gt, est;
    for (int i = 0; i <= 300; ++i) {
        gt.push_back(0.1 * i, CPose3D(0.1 * i, 0, 0, 0, 0, 0));
        est.push_back(0.1 * i, CPose3D(0.102 * i, 0, 0, 0, 0, 0));
    }
    const auto m = evaluateTrajectory(est, gt, EvalParams{});
    EXPECT_NEAR(m.endpoint_percent, 2.0, 1e-6);
    EXPECT_NEAR(m.rpe_percent, 2.0, 1e-6);
    EXPECT_NEAR(m.path_length, 30.0, 1e-9);
    // Aligned, a 2 % stretch of a 30 m line leaves a residual of +-0.3 m at the ends: RMS
    // 0.6/sqrt(12).
    EXPECT_NEAR(m.ate_rmse, 0.6 / std::sqrt(12.0), 0.01);
}

class AteNoise : public testing::TestWithParam<double> {};

TEST_P(AteNoise, TracksPositionNoise) {
    const double sigma = GetParam();
    std::mt19937 rng(7);
    std::normal_distribution<double> n(0.0, sigma);
    const auto gt = groundTruth(2000);
    Trajectory est;
    for (const auto& p : gt)
        est.push_back(
            p.t,
            CPose3D(
                p.pose.x() + n(rng), p.pose.y() + n(rng), p.pose.z() + n(rng), p.pose.yaw(), 0, 0));
    const auto m = evaluateTrajectory(est, gt, EvalParams{});
    EXPECT_NEAR(m.ate_rmse, sigma * std::sqrt(3.0), 0.1 * sigma * std::sqrt(3.0));
}
INSTANTIATE_TEST_SUITE_P(Sigmas, AteNoise, testing::Values(0.01, 0.05, 0.2));

TEST(Associate, SparseTruthIsMetAtItsOwnTimes) {
    const auto dense = groundTruth(600);
    Trajectory sparse;
    for (std::size_t i = 5; i < dense.size(); i += 10)
        sparse.push_back(dense[i].t + 0.03, dense[i].pose);
    const auto pairs = coopmap::eval::associate(dense, sparse, 0.25);
    ASSERT_EQ(pairs.size(), sparse.size());
    EXPECT_DOUBLE_EQ(pairs[0].t, sparse[0].t);
    EXPECT_TRUE(pairs[0].gt == sparse[0].pose);
    // Nothing is interpolated across a gap longer than max_gap.
    EXPECT_TRUE(coopmap::eval::associate(sparse, sparse.transformed(CPose3D()), 0.25).size() ==
                sparse.size());
    EXPECT_EQ(coopmap::eval::associate(dense, sparse, 0.01).size(), 0u);
}

TEST(EvaluateTrajectory, DisjointInTimeThrows) {
    Trajectory a, b;
    a.push_back(0, CPose3D());
    a.push_back(1, CPose3D());
    b.push_back(10, CPose3D());
    b.push_back(11, CPose3D());
    EXPECT_THROW((void)evaluateTrajectory(a, b, EvalParams{}), std::invalid_argument);
}

}  // namespace
