// SPDX-License-Identifier: BSD-3-Clause
// coopmap match's widened ICP stage: when it is widened (hasConfidentCandidate) and to what
// (widenedMatchParams).
#include <coopmap/apps/all_params.h>
#include <coopmap/apps/match_job.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {
using coopmap::apps::AllParams;
using coopmap::apps::hasConfidentCandidate;
using coopmap::apps::widenedMatchParams;
using coopmap::similarity::Candidate;
using coopmap::similarity::MatchParams;
using coopmap::similarity::MatchResult;

MatchParams matchParams(const AllParams& p) { return {p.attribute, p.topology, p.icp}; }

MatchResult withDirectionSurvivors(std::size_t n) {
    MatchResult r;
    r.funnel.direction = n;
    return r;
}

TEST(WidenedMatchParams, WidensTheIcpStageToTheFallbackWithAStricterScore) {
    AllParams p;
    p.topology.keep_best = 10;
    p.merge.fallback_keep_best = 200;
    p.icp.accept_score = 0.5;
    const auto mp = matchParams(p);
    const auto w = widenedMatchParams(mp, withDirectionSurvivors(2004), p, 0.5);
    ASSERT_TRUE(w.has_value());
    EXPECT_EQ(w->topology.keep_best, 200);
    EXPECT_DOUBLE_EQ(w->icp.accept_score, 0.25);
    // Nothing else changes: the same funnel, only wider and stricter at its end.
    EXPECT_DOUBLE_EQ(w->attribute.keep_fraction, mp.attribute.keep_fraction);
    EXPECT_DOUBLE_EQ(w->icp.max_conflict, mp.icp.max_conflict);
    EXPECT_EQ(w->icp.context_radius, mp.icp.context_radius);
    // The merge's retry keeps the score (its own checks judge the candidates).
    const auto w1 = widenedMatchParams(mp, withDirectionSurvivors(2004), p, 1.0);
    ASSERT_TRUE(w1.has_value());
    EXPECT_DOUBLE_EQ(w1->icp.accept_score, 0.5);
}

TEST(WidenedMatchParams, NotWidenedWhenTheWiderStageWouldSeeNoNewPair) {
    AllParams p;
    p.topology.keep_best = 10;
    p.merge.fallback_keep_best = 200;
    const auto mp = matchParams(p);
    // Every direction survivor already went through the ICP stage.
    EXPECT_FALSE(widenedMatchParams(mp, withDirectionSurvivors(10), p, 0.5).has_value());
    EXPECT_FALSE(widenedMatchParams(mp, withDirectionSurvivors(3), p, 0.5).has_value());
    EXPECT_TRUE(widenedMatchParams(mp, withDirectionSurvivors(11), p, 0.5).has_value());
    // The fallback is off (0) or not wider than the paper's stage.
    p.merge.fallback_keep_best = 0;
    EXPECT_FALSE(widenedMatchParams(mp, withDirectionSurvivors(2004), p, 0.5).has_value());
    p.merge.fallback_keep_best = 10;
    EXPECT_FALSE(widenedMatchParams(mp, withDirectionSurvivors(2004), p, 0.5).has_value());
}

Candidate candidate(bool accepted, double conflict) {
    Candidate c;
    c.accepted = accepted;
    c.context_conflict = conflict;
    return c;
}

TEST(HasConfidentCandidate, OnlyAnAcceptedCandidateUnderTheMergesConflictBoundCounts) {
    MatchResult r;
    EXPECT_FALSE(hasConfidentCandidate(r, 0.05));  // no candidate at all
    r.candidates = {candidate(false, 0.0), candidate(false, 0.01)};
    EXPECT_FALSE(hasConfidentCandidate(r, 0.05));  // none accepted
    // The fr079 split's case: one accepted, but with a conflict the merge refuses.
    r.candidates.push_back(candidate(true, 0.08));
    EXPECT_FALSE(hasConfidentCandidate(r, 0.05));
    EXPECT_TRUE(hasConfidentCandidate(r, 0.1));
    r.candidates.push_back(candidate(true, 0.02));
    EXPECT_TRUE(hasConfidentCandidate(r, 0.05));
    // Without verification (context_radius = 0) the conflict is NaN: accepted is enough.
    MatchResult u;
    u.candidates = {candidate(true, std::numeric_limits<double>::quiet_NaN())};
    EXPECT_TRUE(hasConfidentCandidate(u, 0.05));
}

}  // namespace
