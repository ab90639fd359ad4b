// SPDX-License-Identifier: BSD-3-Clause
// How far the merge's (and coopmap match's) ICP stage is widened (matchWidening). The widening
// itself: libs/similarity/tests/match_test.cpp; that coopmap match reports the merge's overlap:
// tests/merge_cli_test.cpp.
#include <coopmap/apps/all_params.h>
#include <coopmap/apps/match_job.h>
#include <gtest/gtest.h>

namespace {

TEST(MatchWidening, UpToTheFallbackWithTheAcceptScoreKept) {
    coopmap::apps::AllParams p;
    p.merge.fallback_keep_best = 120;
    const auto w = coopmap::apps::matchWidening(p);
    EXPECT_EQ(w.max_pairs, 120);
    EXPECT_DOUBLE_EQ(w.score_share, 1.0);
    EXPECT_FALSE(w.enough);  // the caller's test (matchAndMerge: the pair merges)
}

}  // namespace
