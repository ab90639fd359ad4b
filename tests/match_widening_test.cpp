// SPDX-License-Identifier: BSD-3-Clause
// coopmap match's widened ICP stage: when it is widened (hasConfidentCandidate) and how far
// (matchWidening). The widening itself: libs/similarity/tests/match_test.cpp.
#include <coopmap/apps/all_params.h>
#include <coopmap/apps/match_job.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {
using coopmap::apps::AllParams;
using coopmap::apps::hasConfidentCandidate;
using coopmap::similarity::Candidate;
using coopmap::similarity::MatchResult;

Candidate candidate(bool accepted, double conflict);

TEST(MatchWidening, UpToTheFallbackAtHalfTheScoreUntilAConfidentCandidate) {
    AllParams p;
    p.merge.fallback_keep_best = 200;
    p.merge.max_conflict = 0.05;
    const auto w = coopmap::apps::matchWidening(p);
    EXPECT_EQ(w.max_pairs, 200);
    EXPECT_DOUBLE_EQ(w.score_share, 0.5);
    ASSERT_TRUE(w.enough);
    MatchResult r;
    r.candidates = {candidate(true, 0.08)};
    EXPECT_FALSE(w.enough(r));  // accepted, but the merge would refuse it
    r.candidates.push_back(candidate(true, 0.02));
    EXPECT_TRUE(w.enough(r));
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
