// SPDX-License-Identifier: BSD-3-Clause
// Black-box tests of `coopmap features`: a tiny simulated run scored against its truth, a 2D
// local map, and bad input.
#include <coopmap/test/helpers.h>
#include <coopmap/test/room2d.h>
#include <coopmap/test/room_rawlog.h>
#include <coopmap/test/shared_data.h>
#include <gtest/gtest.h>
#include <mrpt/poses/CPose2D.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

namespace {
namespace fs = std::filesystem;
using coopmap::test::runCoopmap;

nlohmann::json readJson(const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
}

/// A tiny simulation (30 turns of the lab's robot 1: keyframes 0, 10, 20), one per test: ctest
/// runs the tests in parallel processes.
fs::path tinyLab(const std::string& test) {
    const auto d = coopmap::test::scratchDir("features_sim_" + test);
    const auto r = runCoopmap("simulate --scene lab --out " + d.string() +
                              " --robots 1 --max-turns 30 --no-top-view");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return d;
}

TEST(CoopmapFeatures, RawlogKeyframesAreEveryTenthFrameAndMatchTheSimulatorsNumbering) {
    const auto sim = tinyLab("raw");
    const auto out = coopmap::test::scratchDir("features_raw") / "out";
    const auto r = runCoopmap("features " + (sim / "robot_1.rawlog").string() + " -o " +
                              out.string() + " --truth " + sim.string() + " --png");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("3 keyframes (rawlog)"), std::string::npos) << r.out;
    const auto j = readJson(out / "features.json");
    const auto truth = readJson(sim / "truth.json");
    const auto& tk = truth["robots"][0]["keyframes"];
    ASSERT_EQ(j["keyframes"].size(), 3u);
    ASSERT_EQ(tk.size(), 3u);
    int fitted = 0;
    for (std::size_t k = 0; k < 3; ++k) {
        const auto& kf = j["keyframes"][k];
        EXPECT_EQ(kf["index"], k);
        EXPECT_EQ(kf["frame"], 10 * k);
        EXPECT_EQ(kf["frame"], tk[k]["frame"]);
        EXPECT_NEAR(kf["timestamp"].get<double>(), tk[k]["t"].get<double>(), 1e-4);
        fitted += kf["ground_status"] == "fitted" ? 1 : 0;
        int n = 0;
        for (const auto& f : kf["features"]) {
            const std::string t = f["type"];
            EXPECT_TRUE(t == "l_w" || t == "a_w" || t == "p_f" || t == "p_F" || t == "a_c" ||
                        t == "r_c")
                << t;
            EXPECT_GT(f["num_points"].get<int>(), 0);
            EXPECT_TRUE(f["sensor"].contains("vertices") && f["canonical"].contains("vertices"));
            ++n;
        }
        int g = 0;
        for (const auto& v : kf["G"]) g += v.get<int>();
        EXPECT_EQ(g, n);
        for (const char* key :
             {"G", "main_line", "T_canon_sensor", "relations", "relation_kinds", "counts"})
            EXPECT_TRUE(kf.contains(key)) << key;
        char png[32];
        std::snprintf(png, sizeof png, "keyframe_%04zu.png", k);
        EXPECT_GT(fs::file_size(out / png), 1000u) << png;
    }
    // The simulated floor is well seen; the ground fit still fails on frame 20 (0 inliers: see
    // doc/features.md, "Measured on the simulator").
    EXPECT_GE(fitted, 2);
    // The score counts exactly the structures truth.json lists, per type.
    const auto e = readJson(out / "fitting_eval.json");
    EXPECT_EQ(e["keyframes_scored"], 3);
    std::map<std::string, int> listed;
    for (const auto& k : tk)
        for (const auto& v : k["visible"]) ++listed[v["type"].get<std::string>()];
    int correct = 0, truth_n = 0;
    for (const char* t : {"l_w", "a_w", "p_f", "p_F", "a_c", "r_c"}) {
        ASSERT_TRUE(e["per_type_accuracy"].contains(t)) << t;
        EXPECT_EQ(e["truth"][t].get<int>(), listed[t]) << t;
        EXPECT_LE(e["correct"][t].get<int>(), e["truth"][t].get<int>()) << t;
        if (listed[t] == 0) {
            EXPECT_TRUE(e["per_type_accuracy"][t].is_null()) << t;
        }
        correct += e["correct"][t].get<int>();
        truth_n += e["truth"][t].get<int>();
    }
    ASSERT_GT(truth_n, 0);
    EXPECT_NEAR(e["overall_accuracy"].get<double>(), static_cast<double>(correct) / truth_n, 1e-12);
    // The corridor's U-shaped end wall in front of the start is fitted as p_F in every keyframe.
    EXPECT_EQ(e["correct"]["p_F"].get<int>(), 3);
}

TEST(CoopmapFeatures, KeyframeEveryOptionChangesTheSelection) {
    const auto sim = tinyLab("every");
    const auto out = coopmap::test::scratchDir("features_every") / "out";
    const auto r = runCoopmap("features " + (sim / "robot_1.rawlog").string() + " -o " +
                              out.string() + " --keyframe-every 7");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = readJson(out / "features.json");
    ASSERT_EQ(j["keyframes"].size(), 5u);  // frames 0, 7, 14, 21, 28
    EXPECT_EQ(j["keyframes"][4]["frame"], 28);
    EXPECT_EQ(j["frames"], 30);
    EXPECT_FALSE(fs::exists(out / "fitting_eval.json"));
    EXPECT_FALSE(fs::exists(out / "keyframe_0000.png"));
}

TEST(CoopmapFeatures, LocalMapFolderGivesOneEntryPerKeyframe) {
    const auto dir = coopmap::test::scratchDir("features_localmap");
    coopmap::test::writeRoomRawlog(
        dir / "room.rawlog", dir / "gt.tum", coopmap::test::loopPath2d(), 3);
    ASSERT_EQ(
        runCoopmap("localmap " + (dir / "room.rawlog").string() + " -o " + (dir / "lm").string())
            .exit_code,
        0);
    const auto r = runCoopmap("features " + (dir / "lm").string() + " -o " + (dir / "f").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto stats = readJson(dir / "lm" / "stats.json");
    const auto j = readJson(dir / "f" / "features.json");
    EXPECT_EQ(j["input_kind"], "localmap");
    ASSERT_EQ(j["keyframes"].size(), stats["keyframes"].get<std::size_t>());
    EXPECT_EQ(j["keyframes"][1]["frame"], stats["keyframe_every"]);
    EXPECT_EQ(j["keyframes"][0]["ground_status"], "2d");
    int lines = 0;
    for (const auto& k : j["keyframes"]) lines += k["G"][0].get<int>();
    EXPECT_GT(lines, 0);  // the room's walls
}

// Real data, issue 6's target, through the path a user takes: `coopmap convert` of the standing
// VLP-16's capture (libs/io's decoder: both firings of every block, each return's azimuth
// interpolated to its own firing time, returns under 0.3 m dropped) and `coopmap features` of
// every turn. The first and last of the 14 turns are partial. In the 12 full turns the floor is
// too sparse to fit (the -15 and -13 deg lasers return nothing), the room's 3 m wall 2.25 m from
// the sensor is an l_w, and consecutive turns' G differ by at most one feature. Measured (doc/
// features.md): 11 of 11 pairs with min_voxel_returns_range 4 m (the default) and 5 m, 8 of 11
// with 7 m and 3 m. (This test replaces one that decoded the capture with a test-only reader
// without the per-firing azimuths: there 7 m gave 11 of 11 and 4 m 9 of 11.)
TEST(CoopmapFeatures, RealVlp16RoomWallIsALineAndGIsStableTurnToTurn) {
    const fs::path pcap = coopmap::test::sharedDataDir() / "vlp16/einride_indoor_static.pcap";
    COOPMAP_NEEDS_SHARED_DATA(pcap);
    const auto dir = coopmap::test::scratchDir("features_real_vlp16");
    auto r = runCoopmap("convert " + pcap.string() + " -o " + (dir / "room.rawlog").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = runCoopmap("features " + (dir / "room.rawlog").string() + " -o " + (dir / "f").string() +
                   " --keyframe-every 1");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = readJson(dir / "f" / "features.json");
    const auto& kfs = j["keyframes"];
    ASSERT_EQ(kfs.size(), 14u);
    std::vector<std::vector<int>> Gs;
    for (std::size_t k = 1; k + 1 < kfs.size(); ++k) {  // the 12 full turns
        const auto& kf = kfs[k];
        EXPECT_EQ(kf["ground_status"], "none") << "turn " << k;
        bool wall = false;
        for (const auto& f : kf["features"]) {
            const auto& v0 = f["sensor"]["vertices"][0];
            wall = wall ||
                   (f["type"] == "l_w" && f["length"].get<double>() > 2.5 &&
                    std::abs(std::hypot(v0[0].get<double>(), v0[1].get<double>()) - 2.25) < 0.3);
        }
        EXPECT_TRUE(wall) << "turn " << k;
        Gs.push_back(kf["G"].get<std::vector<int>>());
        std::cout << "turn " << k << ": G =";
        for (int g : Gs.back()) std::cout << " " << g;
        std::cout << "\n";
    }
    ASSERT_EQ(Gs.size(), 12u);
    for (std::size_t t = 1; t < Gs.size(); ++t) {
        int l1 = 0;
        for (std::size_t i = 0; i < Gs[t].size(); ++i) l1 += std::abs(Gs[t][i] - Gs[t - 1][i]);
        EXPECT_LE(l1, 1) << "turns " << t << " and " << t + 1;
    }
}

TEST(CoopmapFeatures, BadInputFailsNamingTheFileAndWritesNothing) {
    const auto dir = coopmap::test::scratchDir("features_bad");
    auto r = runCoopmap("features " + (dir / "missing.rawlog").string() + " -o " +
                        (dir / "o1").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("missing.rawlog"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "o1" / "features.json"));

    { std::ofstream(dir / "junk.rawlog") << "this is not a rawlog at all, just text\n"; }
    r = runCoopmap("features " + (dir / "junk.rawlog").string() + " -o " + (dir / "o2").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("junk.rawlog"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "o2" / "features.json"));

    fs::create_directories(dir / "empty.localmap");
    r = runCoopmap("features " + (dir / "empty.localmap").string() + " -o " +
                   (dir / "o3").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("keyframes.simplemap"), std::string::npos) << r.err;

    const auto sim = tinyLab("bad");
    r = runCoopmap("features " + (sim / "robot_1.rawlog").string() + " -o " +
                   (dir / "o4").string() + " --truth " + (dir / "nosim").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("truth.json"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "o4" / "features.json"));

    fs::create_directories(dir / "badsim");
    { std::ofstream(dir / "badsim" / "truth.json") << "{\"scene\": \"lab\", \"structures\": ["; }
    r = runCoopmap("features " + (sim / "robot_1.rawlog").string() + " -o " +
                   (dir / "o5").string() + " --truth " + (dir / "badsim").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("truth.json"), std::string::npos) << r.err;

    r = runCoopmap("features " + (sim / "robot_1.rawlog").string() + " -o " +
                   (dir / "o6").string() + " --keyframe-every 0");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("keyframe-every"), std::string::npos) << r.err;

    r = runCoopmap("features");  // no input
    EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
