// SPDX-License-Identifier: BSD-3-Clause
// Black-box tests of `coopmap simulate` (tiny runs: a few LiDAR turns of the built-in scenes).
#include <coopmap/io/tum.h>
#include <coopmap/test/helpers.h>
#include <gtest/gtest.h>
#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/maps/registerAllClasses.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationVelodyneScan.h>
#include <mrpt/obs/registerAllClasses.h>
#include <mrpt/serialization/CArchive.h>
#include <mrpt/system/datetime.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

namespace {
using coopmap::test::runCoopmap;
namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

std::string shell(const std::string& cmd) {
    std::string out;
    std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
    if (!p) return out;
    char buf[4096];
    while (std::fgets(buf, sizeof buf, p.get())) out += buf;
    return out;
}

struct RawlogCounts {
    int velodyne = 0, pointcloud = 0, imu = 0, other = 0;
    double first_imu = 0, last_imu = 0, first_lidar = 0, last_lidar = 0;
    std::size_t packets = 0;
    bool sorted = true;
};

RawlogCounts readRawlog(const fs::path& p) {
    mrpt::obs::registerAllClasses_mrpt_obs();
    mrpt::maps::registerAllClasses_mrpt_maps();
    RawlogCounts c;
    mrpt::io::CFileGZInputStream in(p.string());
    auto arch = mrpt::serialization::archiveFrom(in);
    double last = -1;
    try {
        while (true) {
            const auto obj = arch.ReadObject();
            const auto obs = std::dynamic_pointer_cast<mrpt::obs::CObservation>(obj);
            if (!obs) {
                ++c.other;
                continue;
            }
            const double t = mrpt::Clock::toDouble(obs->timestamp);
            if (t < last) c.sorted = false;
            last = t;
            if (auto v = std::dynamic_pointer_cast<mrpt::obs::CObservationVelodyneScan>(obs)) {
                if (c.velodyne++ == 0) c.first_lidar = t;
                c.last_lidar = t;
                c.packets = v->scan_packets.size();
            } else if (std::dynamic_pointer_cast<mrpt::obs::CObservationPointCloud>(obs)) {
                if (c.pointcloud++ == 0) c.first_lidar = t;
                c.last_lidar = t;
            } else if (std::dynamic_pointer_cast<mrpt::obs::CObservationIMU>(obs)) {
                if (c.imu++ == 0) c.first_imu = t;
                c.last_imu = t;
            } else {
                ++c.other;
            }
        }
    } catch (const std::exception&) {
        // end of file
    }
    return c;
}

TEST(CoopmapSimulate, WritesRawlogsGroundTruthAndTruthJson) {
    const auto dir = coopmap::test::scratchDir("simulate_lab");
    const auto r =
        runCoopmap("simulate --scene lab --out " + dir.string() + " --seed 3 --max-turns 20");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("robot1 20 turns"), std::string::npos) << r.out;
    for (const char* f : {"robot_1.rawlog",
                          "robot_2.rawlog",
                          "robot_1.gt.tum",
                          "robot_2.gt.tum",
                          "truth.json",
                          "top_view.png"})
        EXPECT_TRUE(fs::exists(dir / f)) << f;
    // Packets by default: 20 turns of 75 packets, IMU at 200 Hz over the same 2 s, in time order.
    const auto c = readRawlog(dir / "robot_1.rawlog");
    EXPECT_EQ(c.velodyne, 20);
    EXPECT_EQ(c.packets, 75u);
    EXPECT_EQ(c.imu, 400);
    EXPECT_EQ(c.other, 0);
    EXPECT_TRUE(c.sorted);
    EXPECT_NEAR(c.last_lidar - c.first_lidar, 1.9, 1e-3);
    EXPECT_NEAR(c.last_imu - c.first_imu, 1.995, 1e-3);
    // Ground truth: one sensor pose per turn at 0.85 m.
    const auto gt = coopmap::io::loadTum(dir / "robot_1.gt.tum");
    ASSERT_EQ(gt.size(), 20u);
    EXPECT_NEAR(gt[0].pose.z(), 0.85, 0.01);
    EXPECT_NEAR(gt[0].t, c.first_lidar, 1e-5);
    // truth.json: structures with the paper's types, keyframes every 10th turn with what they see.
    const auto truth = nlohmann::json::parse(slurp(dir / "truth.json"));
    EXPECT_EQ(truth["scene"], "lab");
    const std::set<std::string> types = {
        "l_w", "a_w", "p_f", "p_F", "a_c", "r_c", "beam", "clutter"};
    ASSERT_GT(truth["structures"].size(), 20u);
    for (const auto& s : truth["structures"])
        EXPECT_TRUE(types.count(s["type"].get<std::string>())) << s.dump();
    ASSERT_EQ(truth["robots"].size(), 2u);
    const auto& r1 = truth["robots"][0];
    EXPECT_EQ(r1["rawlog"], "robot_1.rawlog");
    EXPECT_EQ(r1["T_world_robot_start"].size(), 7u);
    EXPECT_NEAR(
        r1["T_world_robot_start"][0].get<double>(), 0.6, 1e-9);  // lab robot 1 starts at (0.6, 1.2)
    ASSERT_EQ(r1["keyframes"].size(), 2u);
    EXPECT_EQ(r1["keyframes"][1]["frame"], 10);
    EXPECT_GT(r1["keyframes"][0]["visible"].size(), 0u);
    EXPECT_EQ(r1["keyframes"][0]["G"].size(), 6u);
    ASSERT_EQ(truth["overlap"].size(), 1u);
    EXPECT_EQ(truth["overlap"][0]["robots"], nlohmann::json::array({1, 2}));
}

TEST(CoopmapSimulate, RawlogEditReadsIt_Vlp16At10HzImuAt200Hz) {
    if (shell("command -v rawlog-edit").empty())
        GTEST_SKIP() << "rawlog-edit (mrpt-apps) not installed";
    const auto dir = coopmap::test::scratchDir("simulate_info");
    ASSERT_EQ(runCoopmap("simulate --scene lab --out " + dir.string() +
                         " --max-turns 20 --robots 1 --no-top-view")
                  .exit_code,
              0);
    const std::string info =
        shell("rawlog-edit --info -i " + (dir / "robot_1.rawlog").string() + " 2>&1");
    // "Sensor (Label/Occurs/Rate/Durat.) :   VLP16 /     20 /10.000 /1.900"
    EXPECT_TRUE(std::regex_search(info, std::regex(R"(VLP16 +/ +20 +/10\.000 )"))) << info;
    EXPECT_TRUE(std::regex_search(info, std::regex(R"(IMU +/ +400 +/200\.000 )"))) << info;
    EXPECT_FALSE(fs::exists(dir / "robot_2.rawlog"));
}

TEST(CoopmapSimulate, PointCloudFormat) {
    const auto dir = coopmap::test::scratchDir("simulate_pc");
    const auto r = runCoopmap("simulate --scene parking --out " + dir.string() +
                              " --lidar-format pointcloud --max-turns 3 --robots 1 --no-top-view");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto c = readRawlog(dir / "robot_1.rawlog");
    EXPECT_EQ(c.pointcloud, 3);
    EXPECT_EQ(c.velodyne, 0);
    EXPECT_EQ(c.imu, 60);
}

TEST(CoopmapSimulate, DeterministicForASeed) {
    const auto a = coopmap::test::scratchDir("simulate_seed_a"),
               b = coopmap::test::scratchDir("simulate_seed_b"),
               c = coopmap::test::scratchDir("simulate_seed_c");
    const std::string args = " --scene lab_disjoint --max-turns 4 --no-top-view --seed ";
    ASSERT_EQ(runCoopmap("simulate --out " + a.string() + args + "7").exit_code, 0);
    ASSERT_EQ(runCoopmap("simulate --out " + b.string() + args + "7").exit_code, 0);
    ASSERT_EQ(runCoopmap("simulate --out " + c.string() + args + "8").exit_code, 0);
    for (const char* f : {"robot_1.rawlog", "robot_2.rawlog", "robot_1.gt.tum", "truth.json"}) {
        EXPECT_EQ(slurp(a / f), slurp(b / f)) << f;
    }
    EXPECT_NE(slurp(a / "robot_1.rawlog"), slurp(c / "robot_1.rawlog"));
    EXPECT_NE(slurp(a / "robot_1.gt.tum"), slurp(c / "robot_1.gt.tum"));  // floor bumps differ
}

TEST(CoopmapSimulate, SingleRobotBaselineAndMoreRobots) {
    const auto dir = coopmap::test::scratchDir("simulate_single");
    auto r = runCoopmap("simulate --scene lab --single --out " + dir.string() +
                        " --max-turns 2 --no-top-view");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("single 2 turns"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(dir / "robot_2.rawlog"));
    const auto dir4 = coopmap::test::scratchDir("simulate_parking4");
    r = runCoopmap("simulate --scene parking4 --out " + dir4.string() +
                   " --max-turns 1 --no-top-view");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir4 / "robot_4.rawlog"));
    const auto truth = nlohmann::json::parse(slurp(dir4 / "truth.json"));
    EXPECT_EQ(truth["overlap"].size(), 6u);  // every pair of the 4 robots
}

TEST(CoopmapSimulate, ErrorsNameTheProblem) {
    const auto dir = coopmap::test::scratchDir("simulate_errors");
    auto r = runCoopmap("simulate --scene nowhere --out " + dir.string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("unknown scene 'nowhere'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("lab"), std::string::npos) << r.err;  // lists the built-in scenes
    r = runCoopmap("simulate --scene lab --robots 5 --out " + dir.string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("has 2 robots, 5 asked for"), std::string::npos) << r.err;
    r = runCoopmap("simulate --scene lab --lidar-format xyz --out " + dir.string());
    EXPECT_EQ(r.exit_code, 2);
    std::ofstream(dir / "broken.json") << R"({"robots": [{"waypoints": [[0, 0]]}]})";
    r = runCoopmap("simulate --scene " + (dir / "broken.json").string() + " --out " + dir.string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("broken.json"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("at least 2 points"), std::string::npos) << r.err;
    std::ofstream(dir / "through_wall.json")
        << R"({"walls": [{"id": "w1", "points": [[5, -3], [5, 3]]}], "robots": [{"waypoints": [[0, 0], [10, 0]]}]})";
    r = runCoopmap("simulate --scene " + (dir / "through_wall.json").string() + " --out " +
                   dir.string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("robot 'robot1' comes within 0.25 m of 'w1'"), std::string::npos) << r.err;
    r = runCoopmap("simulate --scene lab");
    EXPECT_EQ(r.exit_code, 2);  // --out is required
}

}  // namespace
