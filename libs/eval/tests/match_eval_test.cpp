// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/eval/match_eval.h>
#include <gtest/gtest.h>

namespace {
using namespace coopmap::eval;
using mrpt::poses::CPose3D;

/// Robot A drives along x from 0, robot B along x from 5 (both 1 m/s, keyframes every second).
struct Scenario {
    RobotTruth a, b;
    MatchOutcome m;
};

Scenario scenario() {
    Scenario s;
    for (int k = 0; k <= 10; ++k) {
        s.a.T_world_sensor.push_back(k, CPose3D(k, 0, 0, 0, 0, 0));
        s.b.T_world_sensor.push_back(k, CPose3D(5 + k, 0.2, 0, 0, 0, 0));
        s.m.times_a.push_back(k);
        s.m.times_b.push_back(k);
    }
    s.m.stage.setConstant(11, 11, 1);  // everything dropped by the attribute stage
    return s;
}

TEST(EvaluateMatch, DroppingEverythingIsRightExceptForTheOverlaps) {
    auto s = scenario();
    const auto e = evaluateMatch(s.m, s.a, s.b, EvalParams{});
    EXPECT_EQ(e.pairs_with_truth, 121u);
    // A at x = i, B at x = 5 + j: overlaps where |i - 5 - j| < ~0.98, i.e. i = j + 5 (6 pairs).
    EXPECT_EQ(e.true_overlaps, 6u);
    EXPECT_NEAR(e.attribute.accuracy, 115.0 / 121.0, 1e-12);
    EXPECT_EQ(e.direction.evaluated, 0u);
    EXPECT_FALSE(e.has_best);
}

TEST(EvaluateMatch, ScoresTheBestPairAndItsTransform) {
    auto s = scenario();
    s.m.stage(7, 2) = 5;  // accepted: A7 at x = 7, B2 at x = 7
    s.m.stage(3, 9) = 4;  // rejected by ICP: not an overlap
    s.m.best = std::pair{7, 2};
    s.m.T_a_b = CPose3D(0.1, 0.2, 0, 0.01, 0, 0);  // truth: (0, 0.2, 0)
    const auto e = evaluateMatch(s.m, s.a, s.b, EvalParams{});
    EXPECT_TRUE(e.best_is_overlap);
    EXPECT_NEAR(e.best_distance, 0.2, 1e-12);
    EXPECT_NEAR(e.best_translation_error, 0.1, 1e-6);
    EXPECT_NEAR(e.best_rotation_error_deg, 0.01 * 180 / M_PI, 1e-6);
    EXPECT_EQ(e.icp.evaluated, 2u);
    EXPECT_DOUBLE_EQ(e.icp.accuracy, 1.0);  // kept the overlap, dropped the other
}

TEST(EvaluateMatch, SaysWhereTheFunnelLostTheOverlapsAndRanksTheCandidates) {
    auto s = scenario();
    // The six overlaps are (j + 5, j): one excluded, one accepted, the rest dropped by P_av.
    s.m.stage(5, 0) = 0;
    s.m.stage(7, 2) = 5;
    s.m.stage(3, 9) = 4;  // not an overlap
    // Ranked candidates: two that are not overlaps, then the accepted overlap, then another.
    s.m.candidates = {{3, 9}, {0, 0}, {7, 2}, {10, 5}};
    const auto e = evaluateMatch(s.m, s.a, s.b, EvalParams{});
    EXPECT_EQ(e.true_overlaps_by_stage[0], 1u);
    EXPECT_EQ(e.true_overlaps_by_stage[1], 4u);
    EXPECT_EQ(e.true_overlaps_by_stage[4], 0u);
    EXPECT_EQ(e.true_overlaps_by_stage[5], 1u);
    EXPECT_EQ(e.candidates_with_truth, 4u);
    EXPECT_EQ(e.true_candidates, 2u);
    ASSERT_TRUE(e.first_true_candidate.has_value());
    EXPECT_EQ(*e.first_true_candidate, 2u);
}

TEST(TruePoseAt, CarriesASparseTruthByTheRobotsOwnMotion) {
    RobotTruth t;
    t.T_world_sensor.push_back(10.0, CPose3D(100, 50, 0, M_PI / 2, 0, 0));
    coopmap::core::Trajectory est;  // the robot's own map frame: moving along its x
    for (int k = 0; k <= 40; ++k) est.push_back(8.0 + 0.1 * k, CPose3D(0.1 * k, 0, 0, 0, 0, 0));
    EvalParams p;
    const auto q = truePoseAt(t, est, 11.0, p);  // 1 s later: 1 m further along the heading
    ASSERT_TRUE(q.has_value());
    EXPECT_NEAR(q->x(), 100, 1e-9);
    EXPECT_NEAR(q->y(), 51, 1e-9);
    p.truth_max_gap = 0.5;
    EXPECT_FALSE(truePoseAt(t, est, 11.0, p).has_value());
    EXPECT_FALSE(truePoseAt(t, {}, 11.0, EvalParams{}).has_value());
}

}  // namespace
