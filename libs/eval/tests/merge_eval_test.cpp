// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/eval/merge_eval.h>
#include <gtest/gtest.h>

#include <cmath>

namespace {
using coopmap::eval::evaluateMerge;
using coopmap::eval::RobotEstimate;
using coopmap::eval::RobotTruth;
using mrpt::poses::CPose3D;

/// Two robots on the same L-shaped 20 m path (B 0.1 s later on the clock), B's local map
/// drifting by `drift_deg` of yaw per metre. Every keyframe of B truly overlaps A's.
std::pair<std::vector<RobotEstimate>, std::vector<RobotTruth>> lineScene(
    double drift_deg, const std::optional<CPose3D>& T_global_b) {
    std::vector<RobotEstimate> est(2);
    std::vector<RobotTruth> truth(2);
    const CPose3D T_world_mapb(5, 3, 0, 0.4, 0, 0);
    for (int k = 0; k <= 40; ++k) {
        const double s = 0.5 * k;
        const CPose3D world =
            k <= 20 ? CPose3D(s, 0, 0, 0, 0, 0) : CPose3D(10, s - 10, 0, M_PI / 2, 0, 0);
        for (int r = 0; r < 2; ++r) {
            const double t = k + 0.1 * r;
            truth[r].T_world_sensor.push_back(t, world);
            est[r].keyframe_times.push_back(t);
        }
        est[0].T_map_sensor.push_back(k, world);
        // B's map pose: the truth in B's map frame, turned by the accumulated drift.
        const double d = drift_deg * M_PI / 180 * s;
        const CPose3D in_mapb = world - T_world_mapb;
        est[1].T_map_sensor.push_back(k + 0.1,
                                      CPose3D(in_mapb.x() * std::cos(d) - in_mapb.y() * std::sin(d),
                                              in_mapb.x() * std::sin(d) + in_mapb.y() * std::cos(d),
                                              0,
                                              in_mapb.yaw() + d,
                                              0,
                                              0));
    }
    est[0].T_global_map = CPose3D();
    est[1].T_global_map = T_global_b;
    truth[1].T_world_map = T_world_mapb;
    return {est, truth};
}

TEST(EvaluateMerge, TheRigidBoundIsZeroWithoutDriftAndEqualsTheErrorOfTheRightTransform) {
    const CPose3D T_world_mapb(5, 3, 0, 0.4, 0, 0);
    const auto [est, truth] = lineScene(0.0, T_world_mapb);
    const auto m = evaluateMerge(est, truth, {}, false, coopmap::eval::EvalParams{});
    ASSERT_EQ(m.pairs.size(), 1u);
    const auto& p = m.pairs[0];
    EXPECT_GT(p.true_overlaps, 40u);
    ASSERT_TRUE(p.rigid_bound_valid);
    EXPECT_LT(p.rigid_bound_translation_m, 1e-6);
    EXPECT_LT(p.rigid_bound_rotation_deg, 1e-4);
    EXPECT_LT(p.translation_error_m, 1e-6);
}

// A transform turned by delta: every overlap's yaw is delta off, so the bias is the RMS. Frame
// noise of +-delta on B's map with the right transform: the same RMS, no bias.
TEST(EvaluateMerge, TheYawBiasSeparatesTheTransformFromTheFramesNoise) {
    const double delta = 0.2 * M_PI / 180;
    const CPose3D T_world_mapb(5, 3, 0, 0.4, 0, 0);
    {
        const auto [est, truth] = lineScene(0.0, CPose3D(5, 3, 0, 0.4 + delta, 0, 0));
        const auto p = evaluateMerge(est, truth, {}, false, coopmap::eval::EvalParams{}).pairs[0];
        EXPECT_NEAR(p.yaw_error_deg, 0.2, 1e-6);
        EXPECT_NEAR(p.yaw_bias_deg, 0.2, 1e-6);
    }
    auto [est, truth] = lineScene(0.0, T_world_mapb);
    coopmap::core::Trajectory noisy;
    int k = 0;
    for (const auto& sp : est[1].T_map_sensor) {
        const double e = (k++ % 2 == 0 ? 1 : -1) * delta;
        noisy.push_back(sp.t, sp.pose + CPose3D(0, 0, 0, e, 0, 0));
    }
    est[1].T_map_sensor = noisy;
    const auto p = evaluateMerge(est, truth, {}, false, coopmap::eval::EvalParams{}).pairs[0];
    EXPECT_NEAR(p.yaw_error_deg, 0.2, 1e-6);
    EXPECT_LT(std::abs(p.yaw_bias_deg), 0.2 / 5);
}

TEST(EvaluateMerge, NoRigidTransformBeatsTheBoundOnADriftingMap) {
    const double drift = 0.5;  // deg per metre of B's map
    const auto [est0, truth] = lineScene(drift, std::nullopt);
    const auto m0 = evaluateMerge(est0, truth, {}, false, coopmap::eval::EvalParams{});
    ASSERT_TRUE(m0.pairs[0].rigid_bound_valid);  // known without a merge
    const double bound = m0.pairs[0].rigid_bound_translation_m;
    EXPECT_GT(bound, 0.05);  // 10 deg over 20 m cannot be undone by one transform
    // Transforms right at one end, at the middle, and around them: none does better.
    const CPose3D T_world_mapb(5, 3, 0, 0.4, 0, 0);
    for (double s : {0.0, 5.0, 10.0, 15.0, 20.0})
        for (double dx : {-0.2, 0.0, 0.2}) {
            const double d = drift * M_PI / 180 * s;
            // The transform that puts B's keyframe at s exactly right (its drift undone there).
            const CPose3D T = CPose3D(dx, 0, 0, 0, 0, 0) + T_world_mapb +
                              CPose3D(0, 0, 0, 0, 0, 0) + CPose3D(0, 0, 0, -d, 0, 0);
            auto est = est0;
            est[1].T_global_map = T;
            const auto m = evaluateMerge(est, truth, {}, false, coopmap::eval::EvalParams{});
            EXPECT_GE(m.pairs[0].translation_error_m, bound - 1e-9) << s << " " << dx;
            EXPECT_NEAR(m.pairs[0].rigid_bound_translation_m, bound, 1e-9);
        }
}

// An edge whose best pair has no true pose is judged at the true overlap nearest to it: a
// half-turned merge is false, the right one is not.
TEST(EvaluateMerge, AnEdgeWithoutTruthAtItsPairIsJudgedAtTheNearestTrueOverlap) {
    const CPose3D T_world_mapb(5, 3, 0, 0.4, 0, 0);
    coopmap::eval::MergedEdge edge;
    edge.a = 0;
    edge.b = 1;
    edge.t_a = 10;
    edge.t_b = 1000;  // beyond both trajectories: no true pose, no estimate
    for (const bool right : {true, false}) {
        const auto T = right ? T_world_mapb : T_world_mapb + CPose3D(2, 0, 0, M_PI, 0, 0);
        const auto [est, truth] = lineScene(0.0, T);
        const auto m = evaluateMerge(est, truth, {edge}, false, coopmap::eval::EvalParams{});
        const auto& p = m.pairs[0];
        ASSERT_TRUE(p.edge);
        ASSERT_TRUE(p.merge_pair_valid);
        EXPECT_TRUE(p.merge_pair_at_nearest_overlap);
        EXPECT_EQ(p.false_merge, !right);
        EXPECT_EQ(m.false_merges, right ? 0u : 1u);
        if (right)
            EXPECT_LT(p.merge_pair_error_m, 1e-6);
        else
            EXPECT_GT(p.merge_pair_error_deg, 170.0);
    }
}

}  // namespace
