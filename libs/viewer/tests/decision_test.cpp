// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/decision.h"

#include <coopmap/io/ply.h>
#include <coopmap/io/tum.h>
#include <coopmap/test/helpers.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "coopmap/viewer/overlay.h"
#include "review_fixture.h"

namespace {
namespace fs = std::filesystem;
using namespace coopmap::viewer;
using mrpt::poses::CPose2D;
using mrpt::poses::CPose3D;

struct Robots {
    RobotData a, b;
    MatchSummary match;
};
const Robots& robots() {
    static const Robots r = [] {
        const auto dir = test::reviewFixture();
        return Robots{loadRobot(dir / "a.localmap", 10),
                      loadRobot(dir / "b.localmap", 10),
                      loadMatchSummary(dir / "match")};
    }();
    return r;
}

/// The operator accepts match.json's best pair as proposed.
Decision acceptance() {
    const auto& r = robots();
    const auto& c = r.match.candidates.at(static_cast<std::size_t>(r.match.best));
    Decision d;
    d.accepted = true;
    d.match_dir = r.match.dir;
    d.a = c.a;
    d.b = c.b;
    d.T_a_b = c.T_a_b;
    d.T_global_b =
        mapTransform(r.a.keyframes[static_cast<std::size_t>(r.a.positionOf(c.a))].T_map_sensor,
                     r.b.keyframes[static_cast<std::size_t>(r.b.positionOf(c.b))].T_map_sensor,
                     c.T_a_b);
    d.score = c.score;
    return d;
}

TEST(RecordDecision, AcceptWritesTheMergedOutputsAndTheRecord) {
    const auto dir = coopmap::test::scratchDir("viewer_decision") / "review";
    const auto& r = robots();
    ASSERT_GE(r.match.best, 0);
    const coopmap::apps::AllParams params;
    const auto res = recordDecision(dir, acceptance(), r.a, r.b, params, false);
    ASSERT_EQ(res.status, RecordStatus::Written);
    for (const char* f : {"decision.json",
                          "merge.json",
                          "global_map.ply",
                          "global_map.png",
                          "robot_0.global.tum",
                          "robot_1.global.tum"})
        EXPECT_TRUE(fs::exists(dir / f)) << f;
    ASSERT_TRUE(res.merge);
    ASSERT_TRUE(res.merge->joined) << res.merge->reason;
    ASSERT_TRUE(res.merge->T_global_b);
    // The fixture's truth: A starts at (0, 0, 0.05), B at (3, 0.4, -0.15), both in one world.
    const CPose2D truth = CPose2D(3, 0.4, -0.15) - CPose2D(0, 0, 0.05);
    const CPose2D merged(*res.merge->T_global_b);
    EXPECT_LT(merged.distanceTo(truth), 0.1);
    EXPECT_NEAR(std::remainder(merged.phi() - truth.phi(), 2 * M_PI), 0, 0.02);
    // B's trajectory in the global frame starts where the merge put B's map.
    const auto t1 = coopmap::io::loadTum(dir / "robot_1.global.tum");
    ASSERT_EQ(t1.size(), r.b.trajectory.size());
    EXPECT_NEAR(t1[0].pose.x(), res.merge->T_global_b->x(), 1e-6);

    const auto d = readDecision(dir);
    ASSERT_TRUE(d);
    EXPECT_TRUE(d->accepted);
    EXPECT_EQ(d->a, acceptance().a);
    EXPECT_EQ(d->b, acceptance().b);
    EXPECT_NEAR(d->T_a_b.phi(), acceptance().T_a_b.phi(), 1e-12);
    EXPECT_NEAR(d->T_global_b.x(), acceptance().T_global_b.x(), 1e-9);
    ASSERT_TRUE(d->score);
    EXPECT_EQ(d->time.size(), 20u) << d->time;  // 2026-01-02T03:04:05Z
    EXPECT_EQ(d->time.back(), 'Z');
    std::ifstream in(dir / "decision.json");
    const auto j = nlohmann::json::parse(in);
    EXPECT_TRUE(j["merge"]["joined"].get<bool>());
}

TEST(RecordDecision, NeverReplacesAnAcceptedResultUnlessAllowed) {
    const auto dir = coopmap::test::scratchDir("viewer_decision_again");
    const auto& r = robots();
    const coopmap::apps::AllParams params;
    ASSERT_EQ(recordDecision(dir, acceptance(), r.a, r.b, params, false).status,
              RecordStatus::Written);
    const auto before = fs::last_write_time(dir / "global_map.ply");
    auto second = acceptance();
    second.T_global_b = CPose3D(
        second.T_global_b.x() + 0.1, second.T_global_b.y(), 0, second.T_global_b.yaw(), 0, 0);
    second.nudged = true;
    EXPECT_EQ(recordDecision(dir, second, r.a, r.b, params, false).status,
              RecordStatus::WouldOverwrite);
    Decision rej = acceptance();
    rej.accepted = false;
    rej.reason = "walls do not line up";
    EXPECT_EQ(recordDecision(dir, rej, r.a, r.b, params, false).status,
              RecordStatus::WouldOverwrite);
    EXPECT_FALSE(readDecision(dir)->nudged);
    EXPECT_EQ(fs::last_write_time(dir / "global_map.ply"), before);
    EXPECT_EQ(recordDecision(dir, second, r.a, r.b, params, true).status, RecordStatus::Written);
    EXPECT_TRUE(readDecision(dir)->nudged);
}

TEST(RecordDecision, RejectionRecordsTheReasonAndWritesNoMap) {
    const auto dir = coopmap::test::scratchDir("viewer_decision_reject");
    const auto& r = robots();
    const coopmap::apps::AllParams params;
    Decision d = acceptance();
    d.accepted = false;
    EXPECT_THROW((void)recordDecision(dir, d, r.a, r.b, params, false), std::invalid_argument);
    d.reason = "the corridor is ambiguous";
    ASSERT_EQ(recordDecision(dir, d, r.a, r.b, params, false).status, RecordStatus::Written);
    EXPECT_FALSE(fs::exists(dir / "global_map.ply"));
    EXPECT_FALSE(fs::exists(dir / "merge.json"));
    const auto rd = readDecision(dir);
    ASSERT_TRUE(rd);
    EXPECT_FALSE(rd->accepted);
    EXPECT_EQ(rd->reason, "the corridor is ambiguous");
    // A rejection may be replaced by a later decision.
    EXPECT_EQ(recordDecision(dir, acceptance(), r.a, r.b, params, false).status,
              RecordStatus::Written);
}

TEST(ReadDecision, BrokenFileNamesIt) {
    const auto dir = coopmap::test::scratchDir("viewer_decision_broken");
    std::ofstream(dir / "decision.json") << "{\"accepted\": true}";
    try {
        (void)readDecision(dir);
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("decision.json"), std::string::npos);
    }
}

}  // namespace
