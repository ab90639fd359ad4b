// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/review_data.h"

#include <coopmap/apps/merge_job.h>
#include <coopmap/test/helpers.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "review_fixture.h"

namespace {
namespace fs = std::filesystem;
using namespace coopmap::viewer;

TEST(LoadCsvMatrix, EmptyCellsAreNaN) {
    const auto dir = coopmap::test::scratchDir("viewer_csv");
    std::ofstream(dir / "m.csv") << "1,,3\n,0.5,\n";
    const auto m = loadCsvMatrix(dir / "m.csv");
    ASSERT_EQ(m.rows(), 2);
    ASSERT_EQ(m.cols(), 3);
    EXPECT_FLOAT_EQ(m(0, 0), 1.f);
    EXPECT_TRUE(std::isnan(m(0, 1)));
    EXPECT_FLOAT_EQ(m(0, 2), 3.f);
    EXPECT_TRUE(std::isnan(m(1, 0)));
    EXPECT_FLOAT_EQ(m(1, 1), 0.5f);
    EXPECT_TRUE(std::isnan(m(1, 2)));
}

TEST(LoadCsvMatrix, RaggedOrBadCellNamesFileAndLine) {
    const auto dir = coopmap::test::scratchDir("viewer_csv_bad");
    std::ofstream(dir / "ragged.csv") << "1,2\n1,2,3\n";
    std::ofstream(dir / "word.csv") << "1,2\n1,x\n";
    for (const char* f : {"ragged.csv", "word.csv"}) {
        try {
            (void)loadCsvMatrix(dir / f);
            FAIL() << f;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(std::string(f) + ":2"), std::string::npos)
                << e.what();
        }
    }
}

TEST(LoadMatchSummary, ReadsARealMatchFolder) {
    const auto dir = test::reviewFixture();
    const auto s = loadMatchSummary(dir / "match");
    std::ifstream in(dir / "match" / "match.json");
    const auto j = nlohmann::json::parse(in);
    EXPECT_EQ(s.localmap_a, fs::absolute(dir / "a.localmap"));
    EXPECT_EQ(s.P_av.rows(), j["keyframes"]["a"].get<int>());
    EXPECT_EQ(s.P_av.cols(), j["keyframes"]["b"].get<int>());
    EXPECT_EQ(s.P_dv.rows(), s.P_av.rows());
    EXPECT_EQ(s.stage.cols(), s.P_av.cols());
    EXPECT_EQ(s.funnel.pairs, j["funnel"]["pairs"].get<std::size_t>());
    // The best pair (recentred on the closest keyframe pair) may be missing from the list: the
    // summary then adds it.
    bool listed = false;
    for (const auto& c : j["candidates"])
        listed |= c["a"] == j["best"]["a"] && c["b"] == j["best"]["b"];
    ASSERT_EQ(s.candidates.size(), j["candidates"].size() + (listed ? 0 : 1));
    ASSERT_GE(s.best, 0);
    const auto& best = s.candidates[static_cast<std::size_t>(s.best)];
    EXPECT_EQ(best.a, j["best"]["a"].get<int>());
    EXPECT_EQ(best.b, j["best"]["b"].get<int>());
    EXPECT_NEAR(best.T_a_b.x(), j["best"]["T_a_b"]["x"].get<double>(), 1e-12);
    EXPECT_NEAR(best.T_a_b.phi() * 180 / M_PI, j["best"]["T_a_b"]["yaw_deg"].get<double>(), 1e-9);
    EXPECT_EQ(s.findCandidate(best.a, best.b), s.best);
    EXPECT_EQ(s.findCandidate(-5, 3), -1);
}

TEST(LoadMatchSummary, MissingOrBrokenMatchJsonNamesTheFile) {
    const auto dir = coopmap::test::scratchDir("viewer_match_bad");
    EXPECT_THROW(
        {
            try {
                (void)loadMatchSummary(dir);
            } catch (const std::runtime_error& e) {
                EXPECT_NE(std::string(e.what()).find("match.json"), std::string::npos);
                throw;
            }
        },
        std::runtime_error);
    std::ofstream(dir / "match.json") << "{\"a\": \"x\"";
    EXPECT_THROW((void)loadMatchSummary(dir), std::runtime_error);
    std::ofstream(dir / "match.json") << "{\"a\": \"x\"}";  // no "b"
    EXPECT_THROW((void)loadMatchSummary(dir), std::runtime_error);
}

TEST(ResolveReviewInput, MatchFolderRunFolderOrNeither) {
    const auto dir = coopmap::test::scratchDir("viewer_resolve");
    fs::create_directories(dir / "run" / "match_1_2");
    fs::create_directories(dir / "run" / "robot_1.localmap");
    std::ofstream(dir / "run" / "match_1_2" / "match.json") << "{}";
    std::ofstream(dir / "run" / "merge.json") << "{}";
    const auto m = resolveReviewInput(dir / "run" / "match_1_2");
    EXPECT_EQ(m.match_dir, fs::absolute(dir / "run" / "match_1_2"));
    EXPECT_FALSE(m.merge_json);
    const auto r = resolveReviewInput(dir / "run");
    EXPECT_EQ(r.match_dir, fs::absolute(dir / "run" / "match_1_2"));
    ASSERT_TRUE(r.merge_json);
    EXPECT_EQ(*r.merge_json, fs::absolute(dir / "run" / "merge.json"));
    fs::create_directories(dir / "empty");
    EXPECT_THROW((void)resolveReviewInput(dir / "empty"), std::runtime_error);
    EXPECT_THROW((void)resolveReviewInput(dir / "nope"), std::runtime_error);
}

TEST(LoadMergeSummary, ReadsTheRobotsGlobalPoses) {
    const auto dir = coopmap::test::scratchDir("viewer_merge_json");
    std::ofstream(dir / "merge.json")
        << R"({"robots": [{"localmap": "a.localmap", "T_global_robot": {"x": 1, "y": 2,
              "yaw_deg": 90}}, {"localmap": "b.localmap"},
              {"localmap": "c.localmap", "T_global_robot": null}]})";
    const auto m = loadMergeSummary(dir / "merge.json");
    ASSERT_TRUE(m);
    ASSERT_EQ(m->T_global_map.size(), 1u);
    const auto& T = m->T_global_map.begin()->second;
    EXPECT_DOUBLE_EQ(T.x(), 1);
    EXPECT_NEAR(T.yaw(), M_PI / 2, 1e-12);
    EXPECT_FALSE(loadMergeSummary(dir / "none.json"));
}

TEST(LoadRobot, KeyframesTrajectoryAndMapOfALocalMap) {
    const auto dir = test::reviewFixture();
    const auto r = loadRobot(dir / "a.localmap", 10);
    std::ifstream in(dir / "a.localmap" / "stats.json");
    const auto st = nlohmann::json::parse(in);
    EXPECT_EQ(r.keyframes.size(), st["keyframes"].get<std::size_t>());
    EXPECT_EQ(r.trajectory.size(), st["frames"].get<std::size_t>());
    EXPECT_FALSE(r.map.empty());
    ASSERT_TRUE(r.rawlog);
    for (std::size_t i = 0; i < r.keyframes.size(); ++i)
        EXPECT_EQ(r.positionOf(r.keyframes[i].index), static_cast<int>(i));
    EXPECT_EQ(r.positionOf(100000), -1);
    EXPECT_THROW((void)loadRobot(dir / "missing.localmap", 10), std::runtime_error);
}

}  // namespace

namespace {
TEST(ResolveReviewInput, ARealMergeFolderGivesItsMatchAndTheRobotsGlobalPoses) {
    const auto fixture = coopmap::viewer::test::reviewFixture();
    const auto out = coopmap::test::scratchDir("viewer_run_folder");
    coopmap::apps::AllParams params;
    params.attribute.keep_fraction = 1;  // as the fixture's match
    (void)coopmap::apps::runMerge({fixture / "a.localmap", fixture / "b.localmap"}, out, params);
    const auto in = coopmap::viewer::resolveReviewInput(out);
    EXPECT_TRUE(std::filesystem::exists(in.match_dir / "match.json"));
    ASSERT_TRUE(in.merge_json);
    const auto m = coopmap::viewer::loadMergeSummary(*in.merge_json);
    ASSERT_TRUE(m);
    const auto key = std::filesystem::weakly_canonical(fixture / "b.localmap");
    ASSERT_EQ(m->T_global_map.count(key), 1u);
    // The match folder of the run names the same local maps.
    const auto s = coopmap::viewer::loadMatchSummary(in.match_dir);
    EXPECT_EQ(std::filesystem::weakly_canonical(s.localmap_b), key);
}
}  // namespace
