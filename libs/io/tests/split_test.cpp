// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/io/rawlog.h>
#include <coopmap/io/split.h>
#include <coopmap/io/tum.h>
#include <coopmap/test/helpers.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace {
using namespace coopmap;
namespace fs = std::filesystem;

/// FLASER line with readings unique to scan `k`.
std::string flaser(int k, double t, double x, double y, double th) {
    std::ostringstream os;
    os.precision(12);
    os << "FLASER 180";
    for (int i = 0; i < 180; ++i) os << ' ' << 1.0 + 0.01 * ((k * 7 + i) % 300);
    os << ' ' << x << ' ' << y << ' ' << th << ' ' << x << ' ' << y << ' ' << th << ' ' << t
       << " host " << t << '\n';
    return os.str();
}

/// A raw log of 20 scans (robot driving along x at 0.1 m a scan, odometry with a 1 m offset)
/// and its "corrected" subsample (scans 3, 5, 8, 12, 15; true poses = x, stamps from 0).
void writeLogs(const fs::path& dir) {
    std::ofstream raw(dir / "raw.log"), cor(dir / "raw-corrected.log");
    for (int k = 0; k < 20; ++k) {
        const double t = 1000.0 + 0.2 * k;
        raw << "ODOM " << 1.0 + 0.1 * k << " 0 0 0 0 0 " << t - 0.01 << " host 0\n";
        raw << flaser(k, t, 1.0 + 0.1 * k, 0, 0);
        if (k == 3 || k == 5 || k == 8 || k == 12 || k == 15)
            cor << flaser(k, t - 1000.0, 0.1 * k, 0.5, 0.1) << "NEFF 10\n";
    }
}

TEST(SplitRecording, RawCarmenWithCorrectedTruth_SnapsStartsAndReexpresses) {
    const auto dir = test::scratchDir("split_synth");
    writeLogs(dir);
    io::SplitOptions opt;
    opt.ranges = io::parseRanges("0:10,10:");
    opt.truth = dir / "raw-corrected.log";
    const auto rep = io::splitRecording(dir / "raw.log", dir / "out", opt);
    ASSERT_EQ(rep.robots.size(), 2u);
    EXPECT_EQ(rep.frames_total, 20u);
    EXPECT_EQ(rep.frames_with_truth, 5u);
    const auto& a = rep.robots[0];
    const auto& b = rep.robots[1];
    EXPECT_EQ(a.requested_first, 0u);
    EXPECT_EQ(a.first_frame, 3u);  // snapped to the first scan with a true pose
    EXPECT_EQ(a.end_frame, 10u);
    EXPECT_EQ(a.frames, 7u);
    EXPECT_EQ(b.first_frame, 12u);
    EXPECT_EQ(b.frames, 8u);
    EXPECT_EQ(a.truth_poses, 3u);
    EXPECT_EQ(b.truth_poses, 2u);
    ASSERT_TRUE(a.T_world_robot);
    EXPECT_NEAR(a.T_world_robot->x(), 0.3, 1e-9);
    EXPECT_NEAR(a.T_world_robot->y(), 0.5, 1e-9);
    EXPECT_NEAR(a.T_world_robot->yaw(), 0.1, 1e-9);

    // Ground truth from the robot's own first pose.
    const auto gt = io::loadTum(dir / "out/robot_1.gt.tum");
    ASSERT_EQ(gt.size(), 3u);
    EXPECT_NEAR(gt[0].pose.norm(), 0.0, 1e-12);
    // Scan 8 is 0.5 m along world x from scan 3, seen from scan 3's sensor (heading 0.1 rad,
    // the beams' middle half a degree right of it: CARMEN's beam angles, -90 + i deg).
    const double h = 0.1 - 0.5 * M_PI / 180;
    EXPECT_NEAR(gt[2].pose.x(), 0.5 * std::cos(h), 1e-9);
    EXPECT_NEAR(gt[2].pose.y(), -0.5 * std::sin(h), 1e-9);
    EXPECT_NEAR(gt[2].pose.yaw(), 0.0, 1e-9);
    EXPECT_NEAR(gt[2].t, 1000.0 + 0.2 * 8, 1e-6);

    // Its rawlog: only its scans and odometry, odometry from its own first reading.
    io::RawlogReader r(dir / "out/robot_1.rawlog");
    std::size_t scans = 0, odom = 0;
    std::optional<core::OdometrySample> first_odom;
    while (auto s = r.next()) {
        if (std::holds_alternative<core::ScanFrame>(s->data)) {
            ++scans;
            EXPECT_GE(s->timestamp, 1000.6 - 1e-6);
            EXPECT_LE(s->timestamp, 1001.8 + 1e-6);
        } else {
            const auto& o = std::get<core::OdometrySample>(s->data);
            if (!first_odom) first_odom = o;
            ++odom;
        }
    }
    EXPECT_EQ(scans, 7u);
    EXPECT_EQ(odom, a.odometry);
    ASSERT_TRUE(first_odom);
    EXPECT_NEAR(first_odom->T_odom_robot.x(), 0.0, 1e-12);  // not 1.4 (no hint of the others)

    const auto j = nlohmann::json::parse(std::ifstream(dir / "out/truth.json"));
    ASSERT_EQ(j["robots"].size(), 2u);
    EXPECT_EQ(j["robots"][1]["name"], "robot_2");
    EXPECT_NEAR(j["robots"][1]["T_world_robot"][0].get<double>(), 1.2, 1e-9);
    EXPECT_EQ(fs::exists(dir / "out/.split_input.rawlog"), false);
}

TEST(SplitRecording, ByTimeAndWithoutTruth) {
    const auto dir = test::scratchDir("split_time");
    writeLogs(dir);
    io::SplitOptions opt;
    opt.ranges = io::parseRanges("0s:1s,2s:");
    const auto rep = io::splitRecording(dir / "raw.log", dir / "out", opt);
    ASSERT_EQ(rep.robots.size(), 2u);
    EXPECT_EQ(rep.frames_with_truth, 0u);
    EXPECT_EQ(rep.robots[0].first_frame, 0u);
    EXPECT_EQ(rep.robots[0].end_frame, 5u);  // t < 1 s: scans 0..4
    EXPECT_EQ(rep.robots[1].first_frame, 10u);
    EXPECT_FALSE(rep.robots[0].T_world_robot);
    EXPECT_FALSE(fs::exists(dir / "out/robot_1.gt.tum"));
}

TEST(ParseRanges, AcceptsIndicesSecondsOpenEnds_RejectsNonsense) {
    const auto r = io::parseRanges("0:100,100:,5s:7.5s");
    ASSERT_EQ(r.size(), 3u);
    EXPECT_FALSE(r[0].by_time);
    EXPECT_EQ(r[0].b, 100);
    EXPECT_TRUE(std::isinf(r[1].b));
    EXPECT_TRUE(r[2].by_time);
    EXPECT_EQ(r[2].b, 7.5);
    for (const char* bad : {"", "5", "3:2", "1.5:3", "a:b", "0:5s", "-1:3"})
        EXPECT_THROW((void)io::parseRanges(bad), std::invalid_argument) << bad;
}

}  // namespace
