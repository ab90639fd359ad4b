// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/features/extraction.h>
#include <coopmap/features/keyframe_features.h>
#include <coopmap/similarity/match.h>
#include <coopmap/test/room2d.h>
#include <gtest/gtest.h>
#include <mrpt/math/wrap2pi.h>

namespace {
using namespace coopmap::similarity;
using mrpt::poses::CPose2D;

KeyframeDescriptor describe(int index, const CPose2D& T_world_sensor, std::mt19937& rng) {
    const auto scan = coopmap::test::castScan2d(coopmap::test::room2d(), T_world_sensor, 0.01, rng);
    const coopmap::features::ExtractionParams ep;
    const coopmap::features::FittingParams fp;
    const auto pts = scan.points();
    const auto ex = coopmap::features::extractClusters2D(pts, ep);
    const auto kf = coopmap::features::fitFeatures(ex.clusters, fp);
    return describeKeyframe(index, kf, ex.clusters, fp.canonical_size);
}

struct TwoRobots {
    std::vector<CPose2D> pa, pb;
    std::vector<KeyframeDescriptor> a, b;
};

/// Robot A drives along y = 0 from x = 0 to 8; robot B along y = 0.4 from x = 3 to 9.5, a little
/// turned. Keyframes every 0.5 m.
TwoRobots twoRobots() {
    std::mt19937 rng(21);
    TwoRobots t;
    for (double x = 0; x <= 8.0; x += 0.5) t.pa.emplace_back(x, 0.0, 0.05);
    for (double x = 3; x <= 9.5; x += 0.5) t.pb.emplace_back(x, 0.4, -0.15);
    for (std::size_t i = 0; i < t.pa.size(); ++i)
        t.a.push_back(describe(static_cast<int>(i), t.pa[i], rng));
    for (std::size_t j = 0; j < t.pb.size(); ++j)
        t.b.push_back(describe(static_cast<int>(j), t.pb[j], rng));
    return t;
}

TEST(MatchKeyframes, BestPairIsATrueOverlapWithTheRightTransform) {
    const auto t = twoRobots();
    MatchParams p;
    p.attribute.keep_fraction = 0.5;  // a tiny sequence: keep more than the paper's 15 %
    const auto r = matchKeyframes(t.a, t.b, p, /*full_distribution=*/true);
    EXPECT_EQ(r.funnel.pairs, t.a.size() * t.b.size());
    EXPECT_LE(r.funnel.attribute, r.funnel.pairs);
    EXPECT_LE(r.funnel.direction, r.funnel.attribute);
    EXPECT_LE(r.funnel.distribution, 10u);
    EXPECT_LE(r.funnel.icp, r.funnel.distribution);
    ASSERT_TRUE(r.best.has_value()) << "no accepted pair";
    const auto& best = *r.best;
    const CPose2D truth =
        t.pb[static_cast<std::size_t>(best.b)] - t.pa[static_cast<std::size_t>(best.a)];
    EXPECT_LT(
        t.pa[static_cast<std::size_t>(best.a)].distanceTo(t.pb[static_cast<std::size_t>(best.b)]),
        1.0)
        << "best pair " << best.a << "," << best.b << " is not an overlap";
    EXPECT_LT(best.T_a_b.distanceTo(truth), 0.05);
    EXPECT_LT(std::abs(mrpt::math::wrapToPi(best.T_a_b.phi() - truth.phi())), 0.02);
    EXPECT_LT(best.icp_score, 0.1);  // two-way, unmatched points count at the 1 m gate
    // Every matrix entry is filled when the full distribution matrix is asked for.
    EXPECT_FALSE(r.P_dv.hasNaN());
    EXPECT_EQ(r.P_av.rows(), static_cast<Eigen::Index>(t.a.size()));
}

// The widened ICP stage goes down the P_dv ranking in doubling steps, stops as soon as the
// caller's test holds, and evaluates exactly what one stage of that many pairs would.
TEST(MatchKeyframes, WideningDoublesUntilEnoughAndEqualsOneWideStage) {
    const auto t = twoRobots();
    MatchParams p;
    p.attribute.keep_fraction = 1.0;  // every pair on to the topology stage
    p.topology.keep_best = 2;
    const auto paper = matchKeyframes(t.a, t.b, p);
    ASSERT_GT(paper.funnel.direction, 16u) << "too few direction survivors to widen";
    ASSERT_EQ(paper.candidates.size(), 2u);

    std::vector<std::size_t> seen;
    Widening w;
    w.max_pairs = 16;
    w.score_share = 0.5;
    w.enough = [&](const MatchResult& r) {
        seen.push_back(r.candidates.size());
        return false;
    };
    const auto wide = matchKeyframes(t.a, t.b, p, false, &w);
    EXPECT_EQ(seen, (std::vector<std::size_t>{2, 4, 8, 16}));
    ASSERT_TRUE(wide.best.has_value());
    EXPECT_EQ(wide.widened_to, 16);
    EXPECT_EQ(wide.funnel.distribution, 16u);

    // One stage of 16 pairs at the stricter score: the same candidates, scores and verdicts.
    auto p16 = p;
    p16.topology.keep_best = 16;
    p16.icp.accept_score *= 0.5;
    const auto one = matchKeyframes(t.a, t.b, p16);
    ASSERT_EQ(one.candidates.size(), wide.candidates.size());
    for (std::size_t n = 0; n < one.candidates.size(); ++n) {
        const auto &x = one.candidates[n], &y = wide.candidates[n];
        EXPECT_EQ(x.a, y.a);
        EXPECT_EQ(x.b, y.b);
        EXPECT_DOUBLE_EQ(x.icp_score, y.icp_score);
        EXPECT_EQ(x.accepted, y.accepted);
    }
    EXPECT_EQ(one.funnel.icp, wide.funnel.icp);
    ASSERT_TRUE(one.best.has_value());
    EXPECT_EQ(one.best->a, wide.best->a);
    EXPECT_EQ(one.best->b, wide.best->b);
    EXPECT_EQ(one.stage, wide.stage);

    // Enough after the second step: 4 pairs evaluated, no more.
    seen.clear();
    w.enough = [&](const MatchResult& r) {
        seen.push_back(r.candidates.size());
        return r.candidates.size() >= 4 && r.best.has_value();
    };
    const auto four = matchKeyframes(t.a, t.b, p, false, &w);
    EXPECT_EQ(seen, (std::vector<std::size_t>{2, 4}));
    EXPECT_EQ(four.widened_to, 4);
    EXPECT_EQ(four.candidates.size(), 4u);

    // A widened stage that accepts nothing leaves the paper's result.
    w.score_share = 1e-12;
    w.enough = [](const MatchResult&) { return false; };
    const auto none = matchKeyframes(t.a, t.b, p, false, &w);
    EXPECT_EQ(none.widened_to, 0);
    EXPECT_EQ(none.candidates.size(), 2u);
    EXPECT_EQ(none.best.has_value(), paper.best.has_value());
    EXPECT_EQ(none.funnel.icp, paper.funnel.icp);
}

TEST(MatchKeyframes, HypothesisOfIdenticalFramesIsTheIdentity) {
    std::mt19937 rng(1);
    const auto d = describe(0, CPose2D(2, 0.5, 0.3), rng);
    const auto h = hypothesis(d, d, 0, 0, 0);
    EXPECT_LT(h.norm(), 1e-12);
    EXPECT_LT(std::abs(h.phi()), 1e-12);
}

TEST(MatchKeyframes, EmptySequencesGiveNoPairs) {
    const auto r = matchKeyframes({}, {}, MatchParams{});
    EXPECT_EQ(r.funnel.pairs, 0u);
    EXPECT_FALSE(r.best.has_value());
}

}  // namespace

namespace coopmap_ambiguity {
using namespace coopmap::similarity;
using mrpt::poses::CPose2D;

/// Keyframes with map poses only (the test needs no clouds): A along x, B along y.
std::vector<KeyframeDescriptor> posed(int n, bool along_x) {
    std::vector<KeyframeDescriptor> s(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
        s[static_cast<std::size_t>(k)].keyframe = k;
        s[static_cast<std::size_t>(k)].T_map_sensor =
            along_x ? CPose2D(k, 0, 0) : CPose2D(0, k, M_PI / 2);
    }
    return s;
}

/// A candidate (i, j) whose T_a_b puts B's map at T_mapa_mapb.
Candidate candidate(const std::vector<KeyframeDescriptor>& a,
                    const std::vector<KeyframeDescriptor>& b,
                    int i,
                    int j,
                    const CPose2D& T_mapa_mapb,
                    double score) {
    Candidate c;
    c.a = i;
    c.b = j;
    c.icp_score = score;
    c.accepted = true;
    c.T_a_b = (-*a[static_cast<std::size_t>(i)].T_map_sensor) + T_mapa_mapb +
              *b[static_cast<std::size_t>(j)].T_map_sensor;
    return c;
}

// Two accepted candidates that place B's map 8 m apart (a garage bay, a symmetric junction) at
// comparable scores: the data cannot say which, both are rejected. With a clearly better one,
// that one stands. Candidates agreeing on one transform (within the drift tolerance) stand.
TEST(RejectAmbiguous, ComparableCandidatesOnDifferentTransformsAreBothRejected) {
    const auto a = posed(20, true), b = posed(20, false);
    IcpEvalParams p;  // 2 m, 10 deg
    p.ambiguity_ratio = 2;
    const CPose2D T(5, 3, 0.3), T_bay(13, 3, 0.3), T_turned(5, 3, 0.3 + M_PI / 2);

    std::vector<Candidate> cs{candidate(a, b, 4, 2, T, 0.10), candidate(a, b, 12, 2, T_bay, 0.15)};
    rejectAmbiguous(cs, a, b, p);
    EXPECT_TRUE(cs[0].ambiguous && cs[1].ambiguous);
    EXPECT_FALSE(cs[0].accepted || cs[1].accepted);

    // A quarter turn at the same place is a different transform too.
    cs = {candidate(a, b, 4, 2, T, 0.10), candidate(a, b, 6, 3, T_turned, 0.12)};
    rejectAmbiguous(cs, a, b, p);
    EXPECT_TRUE(cs[0].ambiguous && cs[1].ambiguous);

    // Three times the score: the better stands, the worse is rejected.
    cs = {candidate(a, b, 4, 2, T, 0.10), candidate(a, b, 12, 2, T_bay, 0.30)};
    rejectAmbiguous(cs, a, b, p);
    EXPECT_TRUE(cs[0].accepted);
    EXPECT_FALSE(cs[0].ambiguous);
    EXPECT_TRUE(cs[1].ambiguous);

    // Agreeing within 2 m / 10 deg at the B keyframe (drift between two places): both stand,
    // and a rejected (not accepted) contradicting candidate counts for nothing.
    cs = {candidate(a, b, 4, 2, T, 0.10),
          candidate(a, b, 9, 7, T + CPose2D(0.8, -0.5, 0.05), 0.11),
          candidate(a, b, 12, 2, T_bay, 0.10)};
    cs[2].accepted = false;
    rejectAmbiguous(cs, a, b, p);
    EXPECT_TRUE(cs[0].accepted && cs[1].accepted);
    EXPECT_FALSE(cs[0].ambiguous || cs[1].ambiguous || cs[2].ambiguous);

    // Off.
    p.ambiguity_ratio = 0;
    cs = {candidate(a, b, 4, 2, T, 0.10), candidate(a, b, 12, 2, T_bay, 0.15)};
    rejectAmbiguous(cs, a, b, p);
    EXPECT_TRUE(cs[0].accepted && cs[1].accepted);
}
}  // namespace coopmap_ambiguity
