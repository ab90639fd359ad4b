// SPDX-License-Identifier: BSD-3-Clause
// coopmap run / merge / eval on synthetic 2D robots in the test room, with known truth.
#include <coopmap/io/ply.h>
#include <coopmap/io/tum.h>
#include <coopmap/test/helpers.h>
#include <gtest/gtest.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/poses/CPose3DQuat.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

namespace coopmap::test {
void writeRoomRawlog(const std::filesystem::path& rawlog,
                     const std::filesystem::path& gt_tum,
                     const std::vector<mrpt::poses::CPose2D>& path,
                     unsigned seed);
}

namespace {
namespace fs = std::filesystem;
using coopmap::test::runCoopmap;
using mrpt::poses::CPose2D;

nlohmann::json readJson(const fs::path& f) {
    std::ifstream in(f);
    return nlohmann::json::parse(in);
}

nlohmann::json poseJson(const CPose2D& p) {
    const mrpt::poses::CPose3DQuat q{mrpt::poses::CPose3D(p)};
    return {q.x(), q.y(), q.z(), q.quat().x(), q.quat().y(), q.quat().z(), q.quat().r()};
}

/// Three robots in the room, each gt in its own map frame (the first pose at the origin), and a
/// truth.json like `coopmap split` writes.
struct Robots {
    fs::path dir;
    std::vector<std::vector<CPose2D>> paths;
};

Robots writeRobots(const std::string& name) {
    Robots r{coopmap::test::scratchDir(name), {{}, {}, {}}};
    for (double x = 0; x <= 8.0; x += 0.1) r.paths[0].emplace_back(x, 0.0, 0.05);
    for (double x = 3; x <= 9.5; x += 0.1) r.paths[1].emplace_back(x, 0.4, -0.15);
    for (double x = 1.5; x <= 7.5; x += 0.1) r.paths[2].emplace_back(x, -0.3, 0.2);
    nlohmann::json truth;
    truth["robots"] = nlohmann::json::array();
    for (std::size_t k = 0; k < 3; ++k) {
        const auto base = "robot_" + std::to_string(k + 1);
        coopmap::test::writeRoomRawlog(r.dir / (base + ".rawlog"),
                                       r.dir / (base + ".gt.tum"),
                                       r.paths[k],
                                       static_cast<unsigned>(11 + k));
        truth["robots"].push_back({{"name", base},
                                   {"gt_tum", base + ".gt.tum"},
                                   {"gt_frame", "map"},
                                   {"T_world_map", poseJson(r.paths[k].front())}});
    }
    std::ofstream(r.dir / "truth.json") << truth.dump(1);
    // A few dozen keyframes: every pair goes on to the topology stage.
    std::ofstream(r.dir / "small.ini") << "[similarity.attribute]\nkeep_fraction = 1\n";
    return r;
}

TEST(CoopmapRun, ThreeRobotsMergeIntoOneGlobalMapAtTheTruth) {
    const auto R = writeRobots("run_cli");
    const auto out = R.dir / "out";
    const auto r =
        runCoopmap("run " + (R.dir / "robot_1.rawlog").string() + " " +
                   (R.dir / "robot_2.rawlog").string() + " " + (R.dir / "robot_3.rawlog").string() +
                   " -o " + out.string() + " --config " + (R.dir / "small.ini").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* f : {"merge.json",
                          "global_map.ply",
                          "global_map.png",
                          "robot_0.global.tum",
                          "robot_1.global.tum",
                          "robot_2.global.tum",
                          "timing.json",
                          "report.html",
                          "robot_0.localmap/map.ply",
                          "match_0_1/match.json",
                          "match_1_2/P_av.png"})
        EXPECT_TRUE(fs::exists(out / f)) << f;
    const auto m = readJson(out / "merge.json");
    ASSERT_EQ(m["robots"].size(), 3u);
    EXPECT_EQ(m["unconnected"].size(), 0u) << m["unconnected"].dump();
    EXPECT_GE(m["edges"].size(), 2u) << m["rejected"].dump();
    // Each robot's map frame in robot 0's, against the truth.
    for (std::size_t k = 1; k < 3; ++k) {
        const auto& t = m["robots"][k]["T_global_robot"];
        ASSERT_FALSE(t.is_null()) << k;
        const CPose2D est(
            t["x"].get<double>(), t["y"].get<double>(), t["yaw_deg"].get<double>() * M_PI / 180);
        const CPose2D truth = R.paths[k].front() - R.paths[0].front();
        EXPECT_LT(est.distanceTo(truth), 0.1) << k;
        EXPECT_LT(std::abs(std::remainder(est.phi() - truth.phi(), 2 * M_PI)), 0.01) << k;
    }
    for (const auto& e : m["edges"]) {
        EXPECT_GE(e["pairs_used"].size(), 1u);
        EXPECT_LE(e["pairs_used"].size(), e["pairs_checked"].get<std::size_t>());
        EXPECT_LT(e["score"].get<double>(), 0.5);
        EXPECT_GT(e["covariance"][0][0].get<double>(), 0.0);
    }
    // The joint refinement's record; it never makes the links agree less.
    const auto& rf = m["refinement"];
    ASSERT_TRUE(rf.contains("applied")) << m.dump();
    if (rf["applied"].get<bool>()) {
        EXPECT_GE(rf["links_used"].get<int>(), 3);
        EXPECT_LE(rf["link_rms_after_m"].get<double>(), rf["link_rms_before_m"].get<double>());
    }
    const auto timing = readJson(out / "timing.json");
    for (const char* k : {"localmap_wall", "match", "merge", "wall_to_global_map"})
        EXPECT_TRUE(timing.contains(k)) << k;
    // Every robot's points are in the global map, in its colour.
    const auto cloud = coopmap::io::loadPly(out / "global_map.ply");
    std::set<std::array<std::uint8_t, 3>> colours;
    for (const auto& p : cloud) colours.insert(p.rgb);
    EXPECT_EQ(colours.size(), 3u);

    // The evaluation against the truth.
    const auto e = runCoopmap("eval " + out.string() + " --truth " + R.dir.string() + " -o " +
                              (out / "metrics.json").string());
    ASSERT_EQ(e.exit_code, 0) << e.err;
    const auto j = readJson(out / "metrics.json");
    ASSERT_EQ(j["pairs"].size(), 3u);
    for (const auto& p : j["pairs"]) {
        EXPECT_TRUE(p["merged"].get<bool>());
        EXPECT_GT(p["true_overlaps"].get<int>(), 0);
        EXPECT_LT(p["translation_error_m"].get<double>(), 0.1) << p.dump();
        EXPECT_LT(p["rotation_error_deg"].get<double>(), 1.0) << p.dump();
    }
    EXPECT_EQ(j["false_merges"], 0);
    EXPECT_EQ(j["missed_merges"], 0);
    // The rigid merge alone is scored too.
    ASSERT_EQ(j["rigid"]["pairs"].size(), 3u);
    for (const auto& p : j["rigid"]["pairs"])
        EXPECT_LT(p["translation_error_m"].get<double>(), 0.1) << p.dump();
    // The chain's true path: positive, at most every robot's whole path (8 + 6.5 + 6 m), and the
    // relative accuracy is the end-point error over it.
    EXPECT_GT(j["path_length_m"].get<double>(), 0.5);
    EXPECT_LT(j["path_length_m"].get<double>(), 20.6);
    EXPECT_NEAR(j["relative_accuracy_pct"].get<double>(),
                100 * j["end_point_error_m"].get<double>() / j["path_length_m"].get<double>(),
                1e-9);
    for (const char* k : {"end_point_error_m", "relative_accuracy_pct", "ate_rmse_m"})
        EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_LT(j["ate_rmse_m"].get<double>(), 0.2);

    // A pair's match folder is scored against its own robots' truth (robots 1 and 2 here, not
    // the truth's first two): the same true overlaps as the merge's evaluation of that pair.
    const auto em = runCoopmap("eval " + (out / "match_1_2").string() + " --truth " +
                               R.dir.string() + " -o " + (out / "m12.json").string());
    ASSERT_EQ(em.exit_code, 0) << em.err;
    EXPECT_EQ(readJson(out / "m12.json")["true_overlaps"], j["pairs"][2]["true_overlaps"]);

    // coopmap match of two of these local maps reports the overlap the merge accepts: its best
    // pair's transform, through the keyframe poses, is the merge's map-to-map transform.
    const auto mo = R.dir / "match01";
    const auto mr = runCoopmap("match " + (out / "robot_0.localmap").string() + " " +
                               (out / "robot_1.localmap").string() + " -o " + mo.string() +
                               " --config " + (R.dir / "small.ini").string());
    ASSERT_EQ(mr.exit_code, 0) << mr.err;
    const auto mj = readJson(mo / "match.json");
    EXPECT_EQ(mj["best_verified_by"], "merge");
    ASSERT_FALSE(mj["best"].is_null());
    const auto kf = [&](int robot, int k) {
        const auto t = coopmap::io::loadTum(out / ("robot_" + std::to_string(robot) + ".localmap") /
                                            "keyframes.tum");
        const auto& p = t.poses().at(static_cast<std::size_t>(k)).pose;
        return CPose2D(p.x(), p.y(), p.yaw());
    };
    const auto& bt = mj["best"]["T_a_b"];
    const CPose2D T_a_b(
        bt["x"].get<double>(), bt["y"].get<double>(), bt["yaw_deg"].get<double>() * M_PI / 180);
    const CPose2D T_match =
        kf(0, mj["best"]["a"].get<int>()) + T_a_b + (-kf(1, mj["best"]["b"].get<int>()));
    const auto& g = m["robots"][1]["T_global_robot"];
    const CPose2D T_merge(
        g["x"].get<double>(), g["y"].get<double>(), g["yaw_deg"].get<double>() * M_PI / 180);
    EXPECT_LT(T_match.distanceTo(T_merge), 0.01);
    EXPECT_LT(std::abs(std::remainder(T_match.phi() - T_merge.phi(), 2 * M_PI)), 0.002);

    // The joint refinement forced on (its gate off): the outputs are bent, consistently. The
    // rigid transforms are those of the run (same funnel and merge), the trajectories move by
    // at most a few centimetres, the map keeps its points (but for voxels), and the evaluation's
    // `rigid` block scores the rigid merge (the run's own figures, which had no refinement or an
    // equal one).
    std::ofstream(R.dir / "refine.ini") << "[similarity.attribute]\nkeep_fraction = 1\n"
                                        << "[merge.refine]\nmin_link_rms = 0\n";
    const auto rd = R.dir / "refined";
    const auto rr =
        runCoopmap("merge " + (out / "robot_0.localmap").string() + " " +
                   (out / "robot_1.localmap").string() + " " + (out / "robot_2.localmap").string() +
                   " -o " + rd.string() + " --config " + (R.dir / "refine.ini").string());
    ASSERT_EQ(rr.exit_code, 0) << rr.err;
    const auto mrf = readJson(rd / "merge.json");
    double moved_most = 0;
    ASSERT_TRUE(mrf["refinement"]["applied"].get<bool>()) << mrf["refinement"].dump();
    EXPECT_GE(mrf["refinement"]["links_used"].get<int>(), 6);
    for (std::size_t k = 0; k < 3; ++k) {
        EXPECT_EQ(mrf["robots"][k]["T_global_robot"], m["robots"][k]["T_global_robot"]) << k;
        const auto bent = coopmap::io::loadTum(rd / ("robot_" + std::to_string(k) + ".global.tum"));
        const auto local = coopmap::io::loadTum(out / ("robot_" + std::to_string(k) + ".localmap") /
                                                "trajectory.tum");
        ASSERT_EQ(bent.size(), local.size()) << k;
        const auto& t = m["robots"][k]["T_global_robot"];
        const mrpt::poses::CPose3D T(t["x"].get<double>(),
                                     t["y"].get<double>(),
                                     t["z"].get<double>(),
                                     t["yaw_deg"].get<double>() * M_PI / 180,
                                     t["pitch_deg"].get<double>() * M_PI / 180,
                                     t["roll_deg"].get<double>() * M_PI / 180);
        double moved = 0;
        for (std::size_t f = 0; f < bent.size(); ++f) {
            EXPECT_EQ(bent[f].t, local[f].t);
            moved = std::max(moved, bent[f].pose.distanceTo(T + local[f].pose));
        }
        EXPECT_LT(moved, 0.05) << k;
        moved_most = std::max(moved_most, moved);
    }
    EXPECT_GT(moved_most, 1e-4);  // the corrections reached the written trajectories
    // (Voxelised after the move: a point may change voxel.)
    EXPECT_NEAR(static_cast<double>(coopmap::io::loadPly(rd / "global_map.ply").size()),
                static_cast<double>(cloud.size()),
                0.05 * static_cast<double>(cloud.size()));
    const auto er = runCoopmap("eval " + rd.string() + " --truth " + R.dir.string() + " -o " +
                               (rd / "metrics.json").string());
    ASSERT_EQ(er.exit_code, 0) << er.err;
    const auto jr = readJson(rd / "metrics.json");
    for (std::size_t k = 0; k < 3; ++k) {
        EXPECT_NEAR(jr["rigid"]["pairs"][k]["translation_error_m"].get<double>(),
                    j["rigid"]["pairs"][k]["translation_error_m"].get<double>(),
                    1e-9)
            << k;
        EXPECT_LT(jr["pairs"][k]["translation_error_m"].get<double>(), 0.1) << k;
    }

    // Case 1 with a wrong pair list is refused before any work.
    const auto bad = runCoopmap("merge " + (out / "robot_0.localmap").string() + " " +
                                (out / "robot_1.localmap").string() + " -o " +
                                (R.dir / "bad").string() + " --pairs 0-2");
    EXPECT_NE(bad.exit_code, 0);
    EXPECT_NE(bad.err.find("0-2"), std::string::npos) << bad.err;

    // Case 1: only 0-1 and 1-2 are tried.
    const auto c1 = runCoopmap(
        "merge " + (out / "robot_0.localmap").string() + " " + (out / "robot_1.localmap").string() +
        " " + (out / "robot_2.localmap").string() + " -o " + (R.dir / "case1").string() +
        " --pairs 0-1,1-2 --config " + (R.dir / "small.ini").string());
    ASSERT_EQ(c1.exit_code, 0) << c1.err;
    const auto m1 = readJson(R.dir / "case1" / "merge.json");
    EXPECT_EQ(m1["edges"].size() + m1["rejected"].size(), 2u);
    EXPECT_FALSE(fs::exists(R.dir / "case1" / "match_0_2"));
}

TEST(CoopmapRun, OneRobotIsItsOwnGlobalMap) {
    const auto R = writeRobots("run_single");
    const auto out = R.dir / "single";
    const auto r = runCoopmap("run " + (R.dir / "robot_1.rawlog").string() + " -o " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto m = readJson(out / "merge.json");
    ASSERT_EQ(m["robots"].size(), 1u);
    EXPECT_TRUE(m["robots"][0]["connected"].get<bool>());
    EXPECT_NEAR(m["robots"][0]["T_global_robot"]["x"].get<double>(), 0.0, 1e-12);
    const auto g = coopmap::io::loadTum(out / "robot_0.global.tum");
    const auto l = coopmap::io::loadTum(out / "robot_0.localmap" / "trajectory.tum");
    ASSERT_EQ(g.size(), l.size());
    EXPECT_LT(g[g.size() - 1].pose.distanceTo(l[l.size() - 1].pose), 1e-9);
}

TEST(CoopmapMerge, MissingLocalMapFailsNamingIt) {
    const auto dir = coopmap::test::scratchDir("merge_missing");
    const auto r = runCoopmap("merge " + (dir / "nope").string() + " " + (dir / "nope2").string() +
                              " -o " + (dir / "out").string());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("nope"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out" / "merge.json"));
}

}  // namespace
