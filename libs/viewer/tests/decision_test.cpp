// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/decision.h"

#include <coopmap/io/ply.h>
#include <coopmap/io/tum.h>
#include <coopmap/test/helpers.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

namespace {
namespace fs = std::filesystem;
using namespace coopmap::viewer;
using mrpt::poses::CPose3D;

RobotData robot(const std::string& name, float x0) {
    RobotData r;
    r.dir = "/robots/" + name;
    r.name = name;
    for (int i = 0; i < 10; ++i) {
        r.map.push_back({Eigen::Vector3f(x0 + float(i), 0, 0), {}});
        r.trajectory.push_back(100.0 + i, CPose3D(0.1 * i, 0, 0, 0, 0, 0));
    }
    return r;
}

Decision acceptance() {
    Decision d;
    d.accepted = true;
    d.a = 3;
    d.b = 7;
    d.T_a_b = mrpt::poses::CPose2D(0.5, 0.1, 0.2);
    d.T_global_b = CPose3D(10, 0, 0, M_PI / 2, 0, 0);
    d.score = 0.01;
    return d;
}

TEST(RecordDecision, AcceptWritesTheMergedOutputsAndTheRecord) {
    const auto dir = coopmap::test::scratchDir("viewer_decision") / "review";
    const auto a = robot("a", 0), b = robot("b", 100);
    ASSERT_EQ(recordDecision(dir, acceptance(), a, b, false), RecordStatus::Written);
    for (const char* f : {"decision.json", "global_map.ply", "robot_1.global.tum", "robot_2.global.tum"})
        EXPECT_TRUE(fs::exists(dir / f)) << f;
    const auto map = coopmap::io::loadPly(dir / "global_map.ply");
    ASSERT_EQ(map.size(), 20u);
    EXPECT_NEAR(map[10].p.x(), 10, 1e-4);  // B's (100, 0, 0) turned by 90 deg and moved by 10
    EXPECT_NEAR(map[10].p.y(), 100, 1e-4);
    EXPECT_NE(map[0].rgb, map[10].rgb);  // one colour per robot
    const auto t2 = coopmap::io::loadTum(dir / "robot_2.global.tum");
    ASSERT_EQ(t2.size(), 10u);
    EXPECT_NEAR(t2[5].pose.x(), 10, 1e-9);
    EXPECT_NEAR(t2[5].pose.y(), 0.5, 1e-9);
    EXPECT_NEAR(coopmap::io::loadTum(dir / "robot_1.global.tum")[5].pose.x(), 0.5, 1e-9);

    const auto d = readDecision(dir);
    ASSERT_TRUE(d);
    EXPECT_TRUE(d->accepted);
    EXPECT_EQ(d->a, 3);
    EXPECT_EQ(d->b, 7);
    EXPECT_NEAR(d->T_a_b.phi(), 0.2, 1e-12);
    EXPECT_NEAR(d->T_global_b.yaw(), M_PI / 2, 1e-12);
    ASSERT_TRUE(d->score);
    EXPECT_DOUBLE_EQ(*d->score, 0.01);
    EXPECT_EQ(d->time.size(), 20u) << d->time;  // 2026-01-02T03:04:05Z
    EXPECT_EQ(d->time.back(), 'Z');
}

TEST(RecordDecision, NeverReplacesAnAcceptedResultUnlessAllowed) {
    const auto dir = coopmap::test::scratchDir("viewer_decision_again");
    const auto a = robot("a", 0), b = robot("b", 100);
    ASSERT_EQ(recordDecision(dir, acceptance(), a, b, false), RecordStatus::Written);
    const auto before = fs::last_write_time(dir / "global_map.ply");
    auto second = acceptance();
    second.a = 4;
    EXPECT_EQ(recordDecision(dir, second, a, b, false), RecordStatus::WouldOverwrite);
    Decision rej;
    rej.reason = "walls do not line up";
    EXPECT_EQ(recordDecision(dir, rej, a, b, false), RecordStatus::WouldOverwrite);
    EXPECT_EQ(readDecision(dir)->a, 3);
    EXPECT_EQ(fs::last_write_time(dir / "global_map.ply"), before);
    EXPECT_EQ(recordDecision(dir, second, a, b, true), RecordStatus::Written);
    EXPECT_EQ(readDecision(dir)->a, 4);
}

TEST(RecordDecision, RejectionRecordsTheReasonAndWritesNoMap) {
    const auto dir = coopmap::test::scratchDir("viewer_decision_reject");
    const auto a = robot("a", 0), b = robot("b", 100);
    Decision d;
    EXPECT_THROW((void)recordDecision(dir, d, a, b, false), std::invalid_argument);
    d.reason = "the corridor is ambiguous";
    ASSERT_EQ(recordDecision(dir, d, a, b, false), RecordStatus::Written);
    EXPECT_FALSE(fs::exists(dir / "global_map.ply"));
    const auto r = readDecision(dir);
    ASSERT_TRUE(r);
    EXPECT_FALSE(r->accepted);
    EXPECT_EQ(r->reason, "the corridor is ambiguous");
    // A rejection may be replaced by a later decision.
    EXPECT_EQ(recordDecision(dir, acceptance(), a, b, false), RecordStatus::Written);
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
