// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/merge/pair_merge.h>
#include <coopmap/merge/robot_graph.h>
#include <coopmap/test/room2d.h>
#include <gtest/gtest.h>

#include <random>

namespace {
using coopmap::merge::mergePairFrom;
using coopmap::merge::MergeParams;
using coopmap::similarity::KeyframeDescriptor;
using mrpt::poses::CPose2D;

/// Keyframes of a robot driving `path` (world poses) whose map frame is `T_world_map`.
std::vector<KeyframeDescriptor> robot(
    const std::vector<CPose2D>& path,
    const CPose2D& T_world_map,
    double sigma,
    int seed,
    const std::vector<coopmap::test::Segment2D>& world = coopmap::test::room2d()) {
    std::mt19937 rng(static_cast<unsigned>(seed));
    std::vector<KeyframeDescriptor> out;
    for (std::size_t k = 0; k < path.size(); ++k) {
        KeyframeDescriptor d;
        d.keyframe = static_cast<int>(k);
        const auto scan = coopmap::test::castScan2d(world, path[k], sigma, rng);
        d.points = scan.points();
        d.T_map_sensor = path[k] - T_world_map;
        out.push_back(std::move(d));
    }
    return out;
}

std::vector<CPose2D> everyNth(const std::vector<CPose2D>& v, std::size_t from, std::size_t n) {
    std::vector<CPose2D> out;
    for (std::size_t k = from; k < v.size(); k += n) out.push_back(v[k]);
    return out;
}

TEST(MergePair, RecoversTheMapTransformFromAPerturbedStart) {
    const auto loop = coopmap::test::loopPath2d();
    // Two robots drive the same loop (different scans: other noise, offset keyframes), each
    // with its own map frame.
    const CPose2D T_world_mapa(0.5, -0.2, 0.1), T_world_mapb(3.0, 2.0, 1.2);
    const auto a = robot(everyNth(loop, 0, 10), T_world_mapa, 0.01, 1);
    const auto b = robot(everyNth(loop, 5, 10), T_world_mapb, 0.01, 2);
    const CPose2D T_true = T_world_mapb - T_world_mapa;  // B's map in A's
    const int ia = static_cast<int>(a.size() / 2), jb = ia;
    const CPose2D T_start = T_true + CPose2D(0.2, -0.15, 0.04);  // 25 cm, 2.3 deg off

    const MergeParams params;
    coopmap::similarity::IcpEvalParams icp;
    const auto m = mergePairFrom(a, b, {}, ia, jb, T_start, params, icp);
    ASSERT_TRUE(m.merged) << m.reason;
    EXPECT_LT(m.T_mapa_mapb.distanceTo(T_true), 0.02);
    EXPECT_LT(std::abs(std::remainder(m.T_mapa_mapb.phi() - T_true.phi(), 2 * M_PI)), 0.003);
    EXPECT_GE(m.pairs.size(), 5u);
    EXPECT_GE(m.consistent_pairs, 2u);
    ASSERT_GE(m.pairs_used, 1u);
    EXPECT_EQ(m.error_by_count.size(), std::min<std::size_t>(m.pairs.size(), 10));
    // The chosen count minimises the matching error of the submap pair.
    for (const double e : m.error_by_count) EXPECT_GE(e, m.error_by_count[m.pairs_used - 1]);
    // Pairs sorted best first, each one's transform near the truth.
    for (std::size_t k = 1; k < m.pairs.size(); ++k)
        EXPECT_LE(m.pairs[k - 1].score, m.pairs[k].score);
    for (int k = 0; k < 3; ++k) {
        EXPECT_GT(m.covariance(k, k), 0.0);
        EXPECT_LT(m.covariance(k, k), 1e-2);
    }
}

TEST(MergePair, TheOverlapFitSpreadsADriftingMapsErrorOverTheWholeOverlap) {
    const auto loop = coopmap::test::loopPath2d();
    const CPose2D T_world_mapa(0.5, -0.2, 0.1), T_world_mapb(3.0, 2.0, 1.2);
    const auto a = robot(everyNth(loop, 0, 5), T_world_mapa, 0.01, 1);
    auto b = robot(everyNth(loop, 2, 5), T_world_mapb, 0.01, 2);
    // B's local map drifts: keyframe k's map pose is off by 0.1 deg and 1 cm more per keyframe.
    std::vector<CPose2D> truth_b;  // B's true sensor poses in B's map frame
    for (std::size_t k = 0; k < b.size(); ++k) {
        truth_b.push_back(*b[k].T_map_sensor);
        const double s = static_cast<double>(k) - static_cast<double>(b.size() / 2);
        b[k].T_map_sensor = CPose2D(0.01 * s, 0, 0.1 * M_PI / 180 * s) + *b[k].T_map_sensor;
    }
    const CPose2D T_true = T_world_mapb - T_world_mapa;
    // Where the merge puts B's keyframes in A's map against the truth, RMS over all of them.
    const auto rmsError = [&](const CPose2D& T) {
        double se = 0;
        for (std::size_t k = 0; k < b.size(); ++k)
            se += std::pow((T + *b[k].T_map_sensor).distanceTo(T_true + truth_b[k]), 2);
        return std::sqrt(se / static_cast<double>(b.size()));
    };
    // The best pair near one end of the path, so that its neighbourhood sees only that end.
    const int ia = 3, jb = 3;
    const CPose2D T_start = T_true + CPose2D(0.1, -0.05, 0.02);
    coopmap::similarity::IcpEvalParams icp;
    MergeParams off;
    off.overlap_fit = false;
    const auto m_off = mergePairFrom(a, b, {}, ia, jb, T_start, off, icp);
    const auto m_on = mergePairFrom(a, b, {}, ia, jb, T_start, MergeParams{}, icp);
    ASSERT_TRUE(m_off.merged) << m_off.reason;
    ASSERT_TRUE(m_on.merged) << m_on.reason;
    EXPECT_FALSE(m_off.overlap_fitted);
    ASSERT_TRUE(m_on.overlap_fitted) << m_on.overlap_note;
    // The fit used pairs over the whole loop, not only the best pair's neighbourhood ...
    int farthest = 0;
    for (const auto& p : m_on.overlap_pairs) farthest = std::max(farthest, std::abs(p.b - jb));
    EXPECT_GT(farthest, 2 * MergeParams{}.neighbourhood);
    EXPECT_GT(m_on.overlap_pairs.size(), b.size() / 2);
    EXPECT_GE(m_on.overlap_inliers, m_on.overlap_pairs.size() * 3 / 4);
    // ... the final ICP's transform is kept for the record ...
    EXPECT_LT(m_on.T_submap.distanceTo(m_off.T_mapa_mapb), 1e-9);
    // ... and the error over all of B's keyframes is much smaller.
    const double e_off = rmsError(m_off.T_mapa_mapb), e_on = rmsError(m_on.T_mapa_mapb);
    EXPECT_LT(e_on, 0.6 * e_off) << "fit " << e_on << " m, one neighbourhood " << e_off << " m";
}

// B's second half is driven in another building (the same rooms 1.5 m to the side): near the
// best pair everything fits, as at an alias of a repeating building, but where the transform
// puts B's other keyframes next to A's the scans differ. The merge is refused, and taken with
// the check off (overlap_min_agreement 0).
TEST(MergePair, RefusesATransformTheRestOfTheOverlapDoesNotConfirm) {
    const auto loop = coopmap::test::loopPath2d();
    const CPose2D T_world_mapa(0.5, -0.2, 0.1), T_world_mapb(3.0, 2.0, 1.2);
    const auto a = robot(everyNth(loop, 0, 5), T_world_mapa, 0.01, 1);
    const auto path_b = everyNth(loop, 2, 5);
    auto other = coopmap::test::room2d();
    for (auto& seg : other) {
        seg.a.y() -= 1.5;
        seg.b.y() -= 1.5;
    }
    const std::size_t half = path_b.size() / 2;
    auto b =
        robot({path_b.begin(), path_b.begin() + static_cast<long>(half)}, T_world_mapb, 0.01, 2);
    const auto b2 = robot(
        {path_b.begin() + static_cast<long>(half), path_b.end()}, T_world_mapb, 0.01, 3, other);
    for (auto d : b2) {
        d.keyframe = static_cast<int>(b.size());
        b.push_back(std::move(d));
    }
    const CPose2D T_true = T_world_mapb - T_world_mapa;
    const CPose2D T_start = T_true + CPose2D(0.1, -0.05, 0.02);
    const coopmap::similarity::IcpEvalParams icp;
    // The free-space check (20 keyframes around the best pair) would see the other building
    // here; the real aliases passed it (doc/merge.md), so it is off for this test.
    MergeParams on;
    on.max_conflict = 1.0;
    const auto m = mergePairFrom(a, b, {}, 3, 3, T_start, on, icp);
    EXPECT_FALSE(m.merged);
    EXPECT_NE(m.reason.find("confirm"), std::string::npos) << m.reason;
    const auto& n = m.overlap_counts;
    EXPECT_GT(n.candidates, static_cast<int>(b.size() / 2));
    EXPECT_GE(n.icp_failed + n.moved, 3);
    EXPECT_LT(static_cast<double>(m.overlap_inliers), on.overlap_min_agreement * n.candidates);
    MergeParams off = on;
    off.overlap_min_agreement = 0;
    const auto m_off = mergePairFrom(a, b, {}, 3, 3, T_start, off, icp);
    ASSERT_TRUE(m_off.merged) << m_off.reason;
    EXPECT_LT(m_off.T_mapa_mapb.distanceTo(T_true), 0.05);
}

// Two candidates of the match imply the same (true) transform. Around the first, both robots'
// other keyframes saw nothing (their scans emptied), so its submap pair holds one frame pair:
// too little support, not evidence against the transform. The second candidate, in the rest
// of the loop, merges. With retry_unsupported off the transform counted as failed and the
// second candidate was skipped.
TEST(MergePair, ACandidateThatLacksSupportDoesNotRuleOutItsTransform) {
    const auto loop = coopmap::test::loopPath2d();
    const CPose2D T_world_mapa(0.5, -0.2, 0.1), T_world_mapb(3.0, 2.0, 1.2);
    auto a = robot(everyNth(loop, 0, 5), T_world_mapa, 0.01, 1);
    auto b = robot(everyNth(loop, 2, 5), T_world_mapb, 0.01, 2);
    ASSERT_GE(a.size(), 35u);
    ASSERT_GE(b.size(), 35u);
    const int k1 = 5, k2 = 30;
    for (int k = 0; k <= k1 + MergeParams{}.neighbourhood; ++k) {
        if (k == k1) continue;
        a[static_cast<std::size_t>(k)].points.clear();
        b[static_cast<std::size_t>(k)].points.clear();
    }
    const CPose2D T_true = T_world_mapb - T_world_mapa;
    coopmap::similarity::MatchResult match;
    for (const int k : {k1, k2}) {
        coopmap::similarity::Candidate c;
        c.a = c.b = k;
        c.accepted = true;
        c.icp_score = k == k1 ? 0.01 : 0.02;
        c.T_a_b = (-*a[static_cast<std::size_t>(k)].T_map_sensor) + T_true +
                  *b[static_cast<std::size_t>(k)].T_map_sensor;
        match.candidates.push_back(c);
    }
    const coopmap::similarity::IcpEvalParams icp;
    const auto m = coopmap::merge::mergePair(a, b, match, MergeParams{}, icp);
    ASSERT_TRUE(m.merged) << m.reason;
    EXPECT_EQ(m.best_a, k2);
    EXPECT_EQ(m.candidates_tried, 2);
    EXPECT_LT(m.T_mapa_mapb.distanceTo(T_true), 0.05);
    // The first alone fails for want of support, and is not refuted.
    const auto first = mergePairFrom(a, b, {}, k1, k1, T_true, MergeParams{}, icp);
    EXPECT_FALSE(first.merged);
    EXPECT_FALSE(first.refuted) << first.reason;
    MergeParams once;
    once.retry_unsupported = false;
    EXPECT_FALSE(coopmap::merge::mergePair(a, b, match, once, icp).merged);
}

TEST(MergePair, RefusesAStartThatDoesNotOverlap) {
    const auto loop = coopmap::test::loopPath2d();
    const CPose2D T_world_mapa(0, 0, 0), T_world_mapb(3.0, 2.0, 1.2);
    const auto a = robot(everyNth(loop, 0, 10), T_world_mapa, 0.01, 1);
    const auto b = robot(everyNth(loop, 5, 10), T_world_mapb, 0.01, 2);
    // 4 m and 90 deg off: ICP cannot recover it, and nothing must be merged.
    const CPose2D T_wrong = (T_world_mapb - T_world_mapa) + CPose2D(4.0, 0.0, M_PI / 2);
    const auto m = mergePairFrom(a, b, {}, 3, 3, T_wrong, MergeParams{}, {});
    EXPECT_FALSE(m.merged);
    EXPECT_FALSE(m.reason.empty());
}

TEST(FreeSpaceConflict, IsSmallAtTheTruthAndLargeForAShiftedMap) {
    const auto loop = coopmap::test::loopPath2d();
    const CPose2D T_world_mapa(0.5, -0.2, 0.1), T_world_mapb(3.0, 2.0, 1.2);
    const auto a = robot(everyNth(loop, 0, 10), T_world_mapa, 0.01, 1);
    const auto b = robot(everyNth(loop, 5, 10), T_world_mapb, 0.01, 2);
    const CPose2D T_true = T_world_mapb - T_world_mapa;
    const auto conflict = [&](const CPose2D& T) {
        return coopmap::merge::freeSpaceConflict(a, a.size() / 2, b, b.size() / 2, 20, T, 0.2, 0.3);
    };
    EXPECT_LT(conflict(T_true), 0.02);
    // A map shifted by 1.5 m or turned by 10 deg puts walls inside the room A saw empty.
    EXPECT_GT(conflict(CPose2D(1.5, 0, 0) + T_true), 0.1);
    EXPECT_GT(conflict(T_true + CPose2D(0, 0, 10 * M_PI / 180)), 0.1);
}

/// A room symmetric under a half turn about (4, 1.5): the outline, a central pillar and two
/// boxes, each the other's image. loopPath2d() runs inside it.
std::vector<coopmap::test::Segment2D> symmetricRoom() {
    std::vector<coopmap::test::Segment2D> s;
    const auto box = [&s](double x0, double y0, double x1, double y1) {
        s.push_back({{x0, y0}, {x1, y0}});
        s.push_back({{x1, y0}, {x1, y1}});
        s.push_back({{x1, y1}, {x0, y1}});
        s.push_back({{x0, y1}, {x0, y0}});
    };
    box(-2, -2, 10, 5);
    box(3.5, 1, 4.5, 2);
    box(0, -1.5, 1, -1);
    box(7, 4, 8, 4.5);
    return s;
}

// In a room symmetric under a half turn, B's map fits A's both at the truth and turned about the
// room's centre: two transforms of about the same score both pass every check of the merge. The
// pair is then ambiguous and not merged; with one of the two clearly worse, the better merges.
TEST(MergePair, TwoDifferentTransformsThatBothMergeMakeThePairAmbiguous) {
    const auto loop = coopmap::test::loopPath2d();
    const auto room = symmetricRoom();
    const CPose2D T_world_mapa(0.5, -0.2, 0.1), T_world_mapb(3.0, 2.0, 1.2);
    const auto a = robot(everyNth(loop, 0, 10), T_world_mapa, 0.01, 1, room);
    const auto b = robot(everyNth(loop, 5, 10), T_world_mapb, 0.01, 2, room);
    const CPose2D T_true = T_world_mapb - T_world_mapa;
    const CPose2D half_turn(8.0, 3.0, M_PI);  // p -> (8, 3) - p: the room onto itself
    const CPose2D T_alias = (-T_world_mapa) + half_turn + T_world_mapb;
    // B's keyframe 3 (x = 3.5 on the lower leg): A's keyframe 3 sees the same place; under the
    // half turn it lands on the upper leg near A's keyframe 15.
    const auto candidate = [&](int i, int j, const CPose2D& T, double score) {
        coopmap::similarity::Candidate c;
        c.a = i;
        c.b = j;
        c.icp_score = score;
        c.accepted = true;
        c.T_a_b = (-*a[static_cast<std::size_t>(i)].T_map_sensor) + T +
                  *b[static_cast<std::size_t>(j)].T_map_sensor;
        return c;
    };
    coopmap::similarity::MatchResult match;
    match.candidates = {candidate(3, 3, T_true, 0.10), candidate(15, 3, T_alias, 0.12)};
    MergeParams params;
    const coopmap::similarity::IcpEvalParams icp;

    // Each transform alone merges.
    for (const auto& c : match.candidates) {
        coopmap::similarity::MatchResult one;
        one.candidates = {c};
        const auto m = coopmap::merge::mergePair(a, b, one, params, icp);
        ASSERT_TRUE(m.merged) << "candidate " << c.a << "/" << c.b << ": " << m.reason;
    }
    const auto both = coopmap::merge::mergePair(a, b, match, params, icp);
    EXPECT_FALSE(both.merged);
    EXPECT_TRUE(both.ambiguous);
    EXPECT_NE(both.reason.find("ambiguous"), std::string::npos) << both.reason;
    EXPECT_EQ(both.candidates_tried, 2);

    // The alias three times worse: the truth merges.
    match.candidates[1].icp_score = 0.30;
    const auto clear = coopmap::merge::mergePair(a, b, match, params, icp);
    ASSERT_TRUE(clear.merged) << clear.reason;
    EXPECT_FALSE(clear.ambiguous);
    EXPECT_LT(clear.T_mapa_mapb.distanceTo(T_true), 0.05);

    // The test off: the first that merges is taken.
    match.candidates[1].icp_score = 0.12;
    params.ambiguity_ratio = 0;
    const auto off = coopmap::merge::mergePair(a, b, match, params, icp);
    ASSERT_TRUE(off.merged) << off.reason;
    EXPECT_EQ(off.candidates_tried, 1);
}

using coopmap::merge::joinRobots;
using coopmap::merge::RobotEdge;

RobotEdge edge(int a, int b, const CPose2D& T, double score) {
    RobotEdge e;
    e.a = a;
    e.b = b;
    e.accepted = true;
    e.T_mapa_mapb = T;
    e.covariance = Eigen::Matrix3d::Identity() * 1e-4;
    e.score = score;
    return e;
}

// A 2 m corridor, 80 m long (its ends beyond the 30 m range), with a side corridor. B's last
// keyframes have passed the junction and, facing on, see two parallel walls only: aligned
// alone, their ICP cannot tell where along the corridor they are and keeps the start's error;
// aligned on the submaps (pair_submap_radius), the neighbours that saw the side corridor pin
// them.
TEST(OverlapFramePairs, SubmapsPinAPairThatSeesOnlyACorridor) {
    using coopmap::test::Segment2D;
    const std::vector<Segment2D> corridor = {{{-40, -1}, {40, -1}},
                                             {{-40, 1}, {-1, 1}},
                                             {{-1, 1}, {-1, 12}},
                                             {{1, 1}, {1, 12}},
                                             {{1, 1}, {40, 1}}};
    std::vector<CPose2D> path_a, path_b;
    for (int k = 0; k < 10; ++k) {
        path_a.emplace_back(-2.2 + 0.4 * k, 0.1, 0.0);
        path_b.emplace_back(-2.1 + 0.4 * k, -0.2, 0.05);
    }
    const CPose2D T_world_mapa(0.5, -0.2, 0.1), T_world_mapb(3.0, 2.0, 1.2);
    const auto a = robot(path_a, T_world_mapa, 0.01, 1, corridor);
    const auto b = robot(path_b, T_world_mapb, 0.01, 2, corridor);
    const CPose2D T_true = T_world_mapb - T_world_mapa;
    // Start 0.3 m off along the corridor (the world's x).
    const CPose2D T_start = (-T_world_mapa) + CPose2D(0.3, 0, 0) + T_world_mapb;
    std::vector<std::optional<CPose2D>> pose_a, pose_b;
    for (const auto& d : a) pose_a.emplace_back(*d.T_map_sensor);
    for (const auto& d : b) pose_b.emplace_back(T_start + *d.T_map_sensor);
    // The error of the pair of each of B's keyframes 8 and 9 (x 1.1 and 1.5, past the side
    // corridor's wall at x = 1).
    const auto errors = [&](int radius) {
        MergeParams p;
        p.pair_submap_radius = radius;
        const auto pairs = coopmap::merge::overlapFramePairs(a, b, pose_a, pose_b, p, {});
        std::vector<double> e(2, -1.0);
        for (const auto& pt : pairs)
            if (pt.b >= 8)
                e[static_cast<std::size_t>(pt.b - 8)] = pt.T_mapa_mapb.distanceTo(T_true);
        return e;
    };
    const auto alone = errors(0), submaps = errors(2);
    for (std::size_t k = 0; k < 2; ++k) {
        ASSERT_GE(alone[k], 0) << "keyframe " << 8 + k << ": the lone pair failed the ICP check";
        ASSERT_GE(submaps[k], 0) << "keyframe " << 8 + k << ": the submaps' pair failed";
        EXPECT_GT(alone[k], 0.2) << "keyframe " << 8 + k << ": the corridor alone pins it?";
        EXPECT_LT(submaps[k], 0.05) << "keyframe " << 8 + k;
    }
}

TEST(JoinRobots, ChainsATreeAndReportsUnconnectedRobots) {
    const CPose2D T01(5, 0, 0.5), T12(2, 3, -0.2);
    std::vector<RobotEdge> edges{edge(0, 1, T01, 0.01), edge(2, 1, -T12, 0.02)};
    const auto g = joinRobots(4, edges, MergeParams{});
    EXPECT_EQ(g.root, 0);
    ASSERT_TRUE(g.T_global_robot[2].has_value());
    EXPECT_LT(g.T_global_robot[2]->distanceTo(T01 + T12), 1e-9);
    EXPECT_FALSE(g.T_global_robot[3].has_value());
    EXPECT_NE(g.component[3], 0);
    EXPECT_TRUE(edges[0].accepted && edges[1].accepted);
}

TEST(JoinRobots, RejectsTheEdgeThatBreaksALoopAndAveragesAConsistentLoop) {
    const CPose2D T01(5, 0, 0.5), T12(2, 3, -0.2);
    // A consistent loop with 2 cm of disagreement: the graph spreads it.
    {
        std::vector<RobotEdge> edges{edge(0, 1, T01, 0.01),
                                     edge(1, 2, T12, 0.01),
                                     edge(0, 2, (T01 + T12) + CPose2D(0.02, 0, 0), 0.01)};
        const auto g = joinRobots(3, edges, MergeParams{});
        for (const auto& e : edges) EXPECT_TRUE(e.accepted) << e.reason;
        const double d = g.T_global_robot[2]->distanceTo(T01 + T12);
        EXPECT_GT(d, 0.003);  // moved towards the third edge ...
        EXPECT_LT(d, 0.017);  // ... but not all the way
    }
    // A loop that disagrees by 3 m: the worst-scored edge is rejected with the reason.
    {
        std::vector<RobotEdge> edges{edge(0, 1, T01, 0.01),
                                     edge(1, 2, T12, 0.02),
                                     edge(0, 2, (T01 + T12) + CPose2D(3, 0, 0), 0.3)};
        const auto g = joinRobots(3, edges, MergeParams{});
        EXPECT_TRUE(edges[0].accepted && edges[1].accepted);
        EXPECT_FALSE(edges[2].accepted);
        EXPECT_NE(edges[2].reason.find("inconsistent"), std::string::npos);
        EXPECT_LT(g.T_global_robot[2]->distanceTo(T01 + T12), 1e-9);
    }
}

}  // namespace
