// SPDX-License-Identifier: BSD-3-Clause
// `coopmap localmap` on the real ACES log: the multi-start scan matcher's score floor, and where
// the odometry gate along the weakest direction holds a scan.
#include <coopmap/test/helpers.h>
#include <coopmap/test/shared_data.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {
using coopmap::test::runCoopmap;
const auto& q = coopmap::test::quoted;
const auto& args = coopmap::test::joinArgs;
namespace fs = std::filesystem;

/// Scores of the scans.csv rows whose result came from another multi-start start
/// (hypothesis 3), and whether that result was used.
struct Switched {
    double score = 0;
    bool used = false;
};
std::vector<Switched> switchedScans(const fs::path& csv) {
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);  // header
    std::vector<Switched> out;
    while (std::getline(in, line)) {
        std::vector<std::string> f;
        std::stringstream ss(line);
        for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
        if (f.size() < 14 || f[11] != "3") continue;
        out.push_back({std::stod(f[13]), f[1] == "1"});
    }
    return out;
}

TEST(CoopmapLocalmap, RealAcesMultiStartNeverSwitchesToANegativeScore) {
    // ACES has a scan (stamp 613.04 s) that matches nowhere: the first ICP result matches 0.26
    // of it. Without the floor the multi-start replaces it by another start's result that
    // scores below zero (it sees more of the map through the scan's free space than it matches
    // within 3 cm); with jitter seed 13 that result was within the plausibility limits (18.7
    // deg, 0.55 m) and was used: ATE 20.6 m. With the floor (multi_start_min_score = 0) no
    // switched result scores at or below zero.
    const auto data = coopmap::test::sharedDataDir() / "real2d";
    COOPMAP_NEEDS_SHARED_DATA(data);
    const auto dir = coopmap::test::scratchDir("localmap_real_aces");
    const auto split = runCoopmap(args({"split",
                                        q(data / "aces.clf.bz2"),
                                        "--ranges",
                                        "0:",
                                        "--truth",
                                        q(data / "aces-corrected.log.gz"),
                                        "-o",
                                        q(dir / "data")}));
    ASSERT_EQ(split.exit_code, 0) << split.err;
    const auto run = [&](const std::string& name, const std::string& ini) {
        // Jitter seed 1 (the no-jitter run happens not to switch at that scan).
        std::ofstream(dir / (name + ".ini"))
            << "[localmap.odometry_2d]\njitter_xy = 0.001\njitter_yaw = 0.01\njitter_seed = 1\n"
            << ini;
        const auto r = runCoopmap(args({"localmap",
                                        q(dir / "data/robot_1.rawlog"),
                                        "-o",
                                        q(dir / name),
                                        "-c",
                                        q(dir / (name + ".ini"))}));
        EXPECT_EQ(r.exit_code, 0) << r.err;
        return switchedScans(dir / name / "scans.csv");
    };
    const auto floored = run("floor", "");
    ASSERT_FALSE(floored.empty());
    for (const auto& s : floored) EXPECT_GT(s.score, 0.0);
    // The same run without the floor switches to negative scores (the mechanism is needed).
    // Shown without the odometry gate along the weakest direction (branch stall2d), as when the
    // floor came: with the gate this seed's run no longer reaches such a scan unfloored.
    const auto unfloored =
        run("nofloor", "multi_start_min_score = -1e9\nweak_gate_min_points = 0\n");
    int negative = 0;
    for (const auto& s : unfloored) negative += s.score < 0;
    EXPECT_GT(negative, 0);
}

/// The named columns of every scans.csv row.
std::vector<std::vector<double>> scanRows(const fs::path& csv,
                                          const std::vector<std::string>& columns) {
    std::ifstream in(csv);
    std::string line;
    std::getline(in, line);
    std::vector<std::string> header;
    std::stringstream hs(line);
    for (std::string c; std::getline(hs, c, ',');) header.push_back(c);
    std::vector<std::size_t> idx;
    for (const auto& c : columns) {
        const auto it = std::find(header.begin(), header.end(), c);
        EXPECT_NE(it, header.end()) << c;
        idx.push_back(static_cast<std::size_t>(it - header.begin()));
    }
    std::vector<std::vector<double>> out;
    while (std::getline(in, line)) {
        std::vector<std::string> f;
        std::stringstream ss(line);
        for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
        std::vector<double> row;
        for (const auto i : idx) row.push_back(i < f.size() ? std::stod(f[i]) : 0.0);
        out.push_back(row);
    }
    return out;
}

TEST(CoopmapLocalmap, RealAcesWeakGateHoldsAtTheOdometry) {
    // With interpolation (no jitter) the gate holds a few scans whose first ICP result came
    // from the constant-velocity start and which a multi-start switch then replaced (t = 1015.18,
    // 1015.50, 1267.04 s). Measured against that start (before), they were held at the
    // constant-velocity prediction, 0.13, 0.25 and 0.13 m along the weak direction from the
    // odometry; at t = 1015.18 s the result itself was within 2 mm of the odometry along the
    // truth's heading (0.09 m behind the truth: the hold moved it to 0.22 m). That prediction
    // carries the previous scan's correction. Now the reference is the odometry unless constant
    // velocity won outright: every held scan that did not come from constant velocity stays at the
    // odometry along its weak direction.
    const auto data = coopmap::test::sharedDataDir() / "real2d";
    COOPMAP_NEEDS_SHARED_DATA(data);
    const auto dir = coopmap::test::scratchDir("localmap_real_aces_gate");
    const auto split = runCoopmap(args({"split",
                                        q(data / "aces.clf.bz2"),
                                        "--ranges",
                                        "0:",
                                        "--truth",
                                        q(data / "aces-corrected.log.gz"),
                                        "-o",
                                        q(dir / "data")}));
    ASSERT_EQ(split.exit_code, 0) << split.err;
    std::ofstream(dir / "interp.ini") << "[localmap.odometry_2d]\nodometry_interpolate = true\n";
    const auto r = runCoopmap(args({"localmap",
                                    q(dir / "data/robot_1.rawlog"),
                                    "-o",
                                    q(dir / "out"),
                                    "-c",
                                    q(dir / "interp.ini")}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto rows =
        scanRows(dir / "out/scans.csv", {"t", "hypothesis", "weak_held", "weak_correction_m"});
    int held = 0;
    for (const auto& row : rows) {
        if (row[2] != 1 || row[1] == 1) continue;
        ++held;
        EXPECT_LT(std::abs(row[3]), 0.02) << "t = " << row[0];
    }
    EXPECT_GT(held, 0);  // the gate acts on this run (t = 873.05 s)
}

}  // namespace
