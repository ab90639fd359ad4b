// SPDX-License-Identifier: BSD-3-Clause
// coopmap localmap and coopmap match on synthetic 2D rawlogs with known truth, and on bad input.
#include <coopmap/eval/trajectory_metrics.h>
#include <coopmap/io/ply.h>
#include <coopmap/io/rawlog.h>
#include <coopmap/io/to_observation.h>
#include <coopmap/io/tum.h>
#include <coopmap/test/helpers.h>
#include <coopmap/test/room2d.h>
#include <coopmap/test/room_rawlog.h>
#include <coopmap/test/shared_data.h>
#include <gtest/gtest.h>
#include <mrpt/maps/CSimpleMap.h>
#include <mrpt/obs/CObservationOdometry.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>

namespace {
namespace fs = std::filesystem;
using coopmap::test::runCoopmap;
using mrpt::poses::CPose2D;

}  // namespace

namespace {
using coopmap::test::writeRoomRawlog;

TEST(CoopmapLocalmap, ScansAndOdometryGiveAnAccurateLocalMap) {
    const auto dir = coopmap::test::scratchDir("localmap_cli");
    writeRoomRawlog(dir / "room.rawlog", dir / "gt.tum");
    const auto r =
        runCoopmap("localmap " + (dir / "room.rawlog").string() + " -o " + (dir / "lm").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* f :
         {"trajectory.tum", "keyframes.tum", "keyframes.simplemap", "map.ply", "stats.json"})
        EXPECT_TRUE(fs::exists(dir / "lm" / f)) << f;

    const auto est = coopmap::io::loadTum(dir / "lm" / "trajectory.tum");
    const auto gt = coopmap::io::loadTum(dir / "gt.tum");
    ASSERT_EQ(est.size(), gt.size());
    EXPECT_TRUE(est[0].pose == mrpt::poses::CPose3D()) << "the map frame is the first sensor pose";
    const auto m = coopmap::eval::evaluateTrajectory(est, gt, coopmap::eval::EvalParams{});
    EXPECT_LT(m.ate_rmse, 0.03);
    EXPECT_LT(m.endpoint_percent, 0.5);

    std::ifstream sf(dir / "lm" / "stats.json");
    const auto stats = nlohmann::json::parse(sf);
    EXPECT_EQ(stats["frames"], gt.size());
    EXPECT_EQ(stats["keyframes"], (gt.size() + 9) / 10);
    EXPECT_EQ(coopmap::io::loadTum(dir / "lm" / "keyframes.tum").size(), stats["keyframes"]);
    mrpt::maps::CSimpleMap sm;
    ASSERT_TRUE(sm.loadFromFile((dir / "lm" / "keyframes.simplemap").string()));
    EXPECT_EQ(sm.size(), stats["keyframes"]);
    EXPECT_GT(coopmap::io::loadPly(dir / "lm" / "map.ply").size(), 100u);
}

TEST(CoopmapLocalmap, BadInputFailsNamingTheFileAndWritesNothing) {
    const auto dir = coopmap::test::scratchDir("localmap_cli_bad");
    auto r = runCoopmap("localmap " + (dir / "missing.rawlog").string() + " -o " +
                        (dir / "out").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("missing.rawlog"), std::string::npos) << r.err;
    // A rawlog with odometry only: no scans to build a map from.
    {
        coopmap::io::RawlogWriter w(dir / "odo.rawlog");
        auto o = mrpt::obs::CObservationOdometry::Create();
        o->timestamp = mrpt::Clock::fromDouble(1.0);
        w.write(*o);
        w.commit();
    }
    r = runCoopmap("localmap " + (dir / "odo.rawlog").string() + " -o " + (dir / "out").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("no 2D laser scans"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out" / "trajectory.tum"));
}

TEST(CoopmapMatch, TwoRobotsInTheRoomMatchAtATrueOverlap) {
    const auto dir = coopmap::test::scratchDir("match_cli");
    // Robot A drives along y = 0, robot B along y = 0.4 from x = 3, each in its own frame.
    std::vector<CPose2D> pa, pb;
    for (double x = 0; x <= 8.0; x += 0.1) pa.emplace_back(x, 0.0, 0.05);
    for (double x = 3; x <= 9.5; x += 0.1) pb.emplace_back(x, 0.4, -0.15);
    writeRoomRawlog(dir / "a.rawlog", dir / "a.gt.tum", pa, 5);
    writeRoomRawlog(dir / "b.rawlog", dir / "b.gt.tum", pb, 6);
    ASSERT_EQ(runCoopmap("localmap " + (dir / "a.rawlog").string() + " -o " + (dir / "a").string())
                  .exit_code,
              0);
    ASSERT_EQ(runCoopmap("localmap " + (dir / "b.rawlog").string() + " -o " + (dir / "b").string())
                  .exit_code,
              0);
    // Two dozen keyframes: every pair goes on to the topology stage.
    std::ofstream(dir / "small.ini") << "[similarity.attribute]\nkeep_fraction = 1\n";
    const auto r =
        runCoopmap("match " + (dir / "a").string() + " " + (dir / "b").string() + " -o " +
                   (dir / "m").string() + " --config " + (dir / "small.ini").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* f : {"match.json", "P_av.csv", "P_dv.csv", "P_av.png", "P_dv.png"})
        EXPECT_TRUE(fs::exists(dir / "m" / f)) << f;
    std::ifstream mf(dir / "m" / "match.json");
    const auto j = nlohmann::json::parse(mf);
    for (const char* k : {"pairs", "attribute", "direction", "distribution", "icp"})
        EXPECT_TRUE(j["funnel"].contains(k)) << k;
    for (const char* k : {"attribute", "topology", "icp"})
        EXPECT_TRUE(j["timing_s"].contains(k)) << k;
    ASSERT_FALSE(j["best"].is_null());
    const int a = j["best"]["a"], b = j["best"]["b"];
    // Keyframes are every 10th scan: A's keyframe a sits at x = a, B's keyframe b at x = 3 + b.
    const CPose2D wa = pa[static_cast<std::size_t>(10 * a)],
                  wb = pb[static_cast<std::size_t>(10 * b)];
    EXPECT_LT(wa.distanceTo(wb), 1.0) << "best pair " << a << "," << b;
    const CPose2D truth = wb - wa;
    const CPose2D est(j["best"]["T_a_b"]["x"].get<double>(),
                      j["best"]["T_a_b"]["y"].get<double>(),
                      j["best"]["T_a_b"]["yaw_deg"].get<double>() * M_PI / 180);
    EXPECT_LT(est.distanceTo(truth), 0.05);
    EXPECT_FALSE(j["candidates"].empty());
}

TEST(CoopmapMatch, MissingLocalMapFailsNamingIt) {
    const auto dir = coopmap::test::scratchDir("match_cli_bad");
    const auto r = runCoopmap("match " + (dir / "nope").string() + " " + (dir / "nope2").string() +
                              " -o " + (dir / "m").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("nope"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "m" / "match.json"));
}

/// `coopmap simulate` of the lab's first 60 turns into DIR/sim and `coopmap localmap` of its
/// robot 1 into DIR/lm.
void mapTheLabsFirstTurns(const fs::path& dir) {
    auto r = runCoopmap("simulate --scene lab --max-turns 60 --no-top-view --out " +
                        (dir / "sim").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = runCoopmap("localmap " + (dir / "sim" / "robot_1.rawlog").string() + " -o " +
                   (dir / "lm").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
}

TEST(CoopmapLocalmap, SimulatedVlp16GivesAnAccurateLocalMap) {
    const auto dir = coopmap::test::scratchDir("localmap_cli_3d");
    ASSERT_NO_FATAL_FAILURE(mapTheLabsFirstTurns(dir));
    for (const char* f :
         {"trajectory.tum", "keyframes.tum", "keyframes.simplemap", "map.ply", "stats.json"})
        EXPECT_TRUE(fs::exists(dir / "lm" / f)) << f;
    const auto est = coopmap::io::loadTum(dir / "lm" / "trajectory.tum");
    const auto gt = coopmap::io::loadTum(dir / "sim" / "robot_1.gt.tum");
    ASSERT_EQ(est.size(), 60u);
    EXPECT_TRUE(est[0].pose == mrpt::poses::CPose3D()) << "the map frame is the first sensor pose";
    const auto m = coopmap::eval::evaluateTrajectory(est, gt, coopmap::eval::EvalParams{});
    EXPECT_LT(m.ate_rmse, 0.1);  // broken odometry is off by metres
    EXPECT_LT(m.endpoint_error, 0.3);
    std::ifstream sf(dir / "lm" / "stats.json");
    const auto stats = nlohmann::json::parse(sf);
    EXPECT_EQ(stats["path"], "3d");
    EXPECT_EQ(stats["keyframes"], 6);
    EXPECT_GT(stats["frames_per_s"].get<double>(), 0.0);
    // the builders' share of the wall time: more than zero, at most all of it
    EXPECT_GT(stats["odometry_time_s"].get<double>(), 0.0);
    EXPECT_LE(stats["odometry_time_s"].get<double>(), stats["processing_time_s"].get<double>());
    EXPECT_GE(stats["odometry_frames_per_s"].get<double>(), stats["frames_per_s"].get<double>());
    mrpt::maps::CSimpleMap sm;
    ASSERT_TRUE(sm.loadFromFile((dir / "lm" / "keyframes.simplemap").string()));
    EXPECT_EQ(sm.size(), 6u);
    EXPECT_GT(coopmap::io::loadPly(dir / "lm" / "map.ply").size(), 1000u);
}

/// The tilt error (deg) of every frame of a local map against the simulator's truth (both
/// relative to their first frame).
std::vector<double> tiltErrors(const std::filesystem::path& lm,
                               const std::filesystem::path& gt_tum) {
    const auto est = coopmap::io::loadTum(lm / "trajectory.tum");
    const auto gt = coopmap::io::loadTum(gt_tum);
    std::vector<double> out;
    if (est.empty()) return out;
    const auto g0 = gt.interpolate(est[0].t);
    if (!g0) return out;
    for (const auto& e : est) {
        const auto g = gt.interpolate(e.t);
        if (!g) continue;
        const Eigen::Vector3d up_e = e.pose.getRotationMatrix().asEigen().col(2);
        const Eigen::Vector3d up_g = (*g - *g0).getRotationMatrix().asEigen().col(2);
        out.push_back(std::acos(std::min(1.0, up_e.dot(up_g))) * 180 / M_PI);
    }
    return out;
}

/// The largest single-frame spike of a local map's horizontal position error against the
/// simulator's truth (both relative to their first frame): |e_k - (e_k-1 + e_k+1) / 2| [m].
double largestSpike(const std::filesystem::path& lm, const std::filesystem::path& gt_tum) {
    const auto est = coopmap::io::loadTum(lm / "trajectory.tum");
    const auto gt = coopmap::io::loadTum(gt_tum);
    std::vector<Eigen::Vector2d> err;
    const auto g0 = gt.interpolate(est[0].t);
    for (const auto& e : est) {
        const auto g = gt.interpolate(e.t);
        if (!g || !g0) continue;
        const auto rel = *g - *g0;
        err.emplace_back(e.pose.x() - rel.x(), e.pose.y() - rel.y());
    }
    double worst = 0;
    for (std::size_t k = 1; k + 1 < err.size(); ++k)
        worst = std::max(worst, (err[k] - 0.5 * (err[k - 1] + err[k + 1])).norm());
    return worst;
}

// In parking's entry channel the frame-to-frame result swings from frame to frame (few edges),
// and checked only against its prior (the previous, swung result) a frame 10 cm short was kept
// off the map: a single-frame spike. check_motion_against_map also checks it against the map
// poses' velocity and refines such frames.
TEST(CoopmapLocalmap, ParkingChannelFramesDoNotSpike) {
    const auto dir = coopmap::test::scratchDir("localmap_cli_spikes");
    auto r = runCoopmap(
        "simulate --scene parking --seed 2 --robots 1 --max-turns 60 "
        "--no-top-view --out " +
        (dir / "sim").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* v : {"false", "true"})
        std::ofstream(dir / (std::string(v) + ".ini"))
            << "[localmap.odometry]\ncheck_motion_against_map = " << v << "\n";
    const auto spike = [&](const std::string& v) {
        const auto out = dir / ("lm_" + v);
        const auto rr = runCoopmap("localmap " + (dir / "sim" / "robot_1.rawlog").string() +
                                   " -o " + out.string() + " -c " + (dir / (v + ".ini")).string());
        EXPECT_EQ(rr.exit_code, 0) << rr.err;
        return largestSpike(out, dir / "sim" / "robot_1.gt.tum");
    };
    const double off = spike("false"), on = spike("true");
    EXPECT_GT(off, 0.08);  // measured 11.6 cm
    EXPECT_LT(on, 0.07);   // measured 5.5 cm
}

// On a flat floor (no bumps) the map refinement used to pitch the lab run by up to 2.7 deg within
// its first 50 turns (a 0.5 deg rotation prior about every axis); the tilt prior holds it.
TEST(CoopmapLocalmap, FlatFloorRunDoesNotPitch) {
    const auto dir = coopmap::test::scratchDir("localmap_cli_flat");
    std::ofstream(dir / "flat.ini") << "[sim.motion]\nbump_roll = 0\nbump_pitch = 0\n";
    auto r = runCoopmap("simulate --scene lab --max-turns 60 --no-top-view -c " +
                        (dir / "flat.ini").string() + " --out " + (dir / "sim").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = runCoopmap("localmap " + (dir / "sim" / "robot_1.rawlog").string() + " -o " +
                   (dir / "lm").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto tilt = tiltErrors(dir / "lm", dir / "sim" / "robot_1.gt.tum");
    ASSERT_EQ(tilt.size(), 60u);
    EXPECT_LT(*std::max_element(tilt.begin(), tilt.end()),
              1.0);  // measured 0.46 deg; 2.74 deg with map_prior_sigma_tilt = 0
}

// On the bumpy floor the refinement pulled the tilt towards the map's (0.2-0.3 deg off for the
// whole run, a vertical drift of the tilt times the distance); holding each turn's own floor
// plane to the map's (level_floor) keeps it at the floor fit's noise. Lab robot 2's first 150
// turns of the full run: mean tilt error 0.06 deg on, 0.18 deg off (robot 1's first 150 are
// alike, 0.13 deg both: its drift builds later).
TEST(CoopmapLocalmap, LevelFloorHoldsTheTilt) {
    const auto dir = coopmap::test::scratchDir("localmap_cli_level");
    std::ofstream(dir / "off.ini") << "[localmap.mapping]\nlevel_floor = false\n";
    auto r = runCoopmap("simulate --scene lab --max-turns 150 --no-top-view --out " +
                        (dir / "sim").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto meanTilt = [&](const std::string& name, const std::string& options) {
        const auto res = runCoopmap("localmap " + (dir / "sim" / "robot_2.rawlog").string() +
                                    " -o " + (dir / name).string() + options);
        EXPECT_EQ(res.exit_code, 0) << res.err;
        const auto tilt = tiltErrors(dir / name, dir / "sim" / "robot_2.gt.tum");
        EXPECT_EQ(tilt.size(), 150u);
        return tilt.empty() ? 0.0
                            : std::accumulate(tilt.begin(), tilt.end(), 0.0) /
                                  static_cast<double>(tilt.size());
    };
    const double on = meanTilt("on", "");
    const double off = meanTilt("off", " -c " + (dir / "off.ini").string());
    EXPECT_LT(on, 0.6 * off) << "mean tilt error on " << on << " deg, off " << off << " deg";
}

/// The RMS (deg) over a local map's frames of the error of each frame-to-frame rotation against
/// the simulator's truth: a pose that jumps from one frame to the next shows here even when it
/// stays near the truth on average.
double frameToFrameRotationRms(const std::filesystem::path& lm,
                               const std::filesystem::path& gt_tum) {
    const auto est = coopmap::io::loadTum(lm / "trajectory.tum");
    const auto gt = coopmap::io::loadTum(gt_tum);
    double sum = 0;
    int n = 0;
    for (std::size_t k = 1; k < est.size(); ++k) {
        const auto ga = gt.interpolate(est[k - 1].t), gb = gt.interpolate(est[k].t);
        if (!ga || !gb) continue;
        const auto d_est = est[k].pose - est[k - 1].pose, d_gt = *gb - *ga;
        const Eigen::AngleAxisd e((d_est - d_gt).getRotationMatrix().asEigen());
        sum += std::pow(e.angle() * 180 / M_PI, 2);
        ++n;
    }
    return n > 0 ? std::sqrt(sum / n) : 1e9;
}

// A turn is stamped at its first firing and the simulator writes its IMU samples after it, as
// a recording may. Handed to the builder at once, the turn was deskewed (and the next prior
// integrated) with the last gyro rate before it held over the whole sweep: on the bumpy floor
// (roll and pitch change by up to 3 deg/s) every refined frame jumped in tilt. `coopmap
// localmap` now holds a turn until the IMU has covered it. Lab robot 1's first 60 turns:
// frame-to-frame rotation error 0.20 deg RMS before, 0.043 deg now.
TEST(CoopmapLocalmap, TurnsWaitForTheirImuSamples) {
    const auto dir = coopmap::test::scratchDir("localmap_cli_imu_wait");
    ASSERT_NO_FATAL_FAILURE(mapTheLabsFirstTurns(dir));
    EXPECT_EQ(coopmap::io::loadTum(dir / "lm" / "trajectory.tum").size(), 60u);
    EXPECT_LT(frameToFrameRotationRms(dir / "lm", dir / "sim" / "robot_1.gt.tum"), 0.1);
}

}  // namespace

namespace {
// Real data: the standing VLP-16 of the einride capture (no IMU). Its first and last turns are
// partial and skipped, and every pose stays within 3 cm and 1 deg of the first (measured 1.3 cm
// and 0.3 deg; with the partial turns used and the refinement's IMU tilt prior it was 4.6 cm
// and 1.7 deg). A gap limit under the full turns' own (a 25-30 deg sector without returns)
// leaves no turn, which is an error naming the file.
TEST(CoopmapLocalmap, RealStandingVlp16StaysPut) {
    const fs::path pcap = coopmap::test::sharedDataDir() / "vlp16/einride_indoor_static.pcap";
    COOPMAP_NEEDS_SHARED_DATA(pcap);
    const auto dir = coopmap::test::scratchDir("localmap_cli_einride");
    auto r = runCoopmap("convert " + pcap.string() + " -o " + (dir / "e.rawlog").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = runCoopmap("localmap " + (dir / "e.rawlog").string() + " -o " + (dir / "lm").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream sf(dir / "lm" / "stats.json");
    const auto stats = nlohmann::json::parse(sf);
    EXPECT_EQ(stats["frames"], 12);
    EXPECT_EQ(stats["partial_turns_skipped"], 2);
    // every mapping_every-th (3rd) frame after the first is refined, at least: 3, 6, 9
    EXPECT_GE(stats["map_refinements"], 3);
    EXPECT_LE(stats["map_refinements"], 11);
    const auto est = coopmap::io::loadTum(dir / "lm" / "trajectory.tum");
    ASSERT_EQ(est.size(), 12u);
    double worst_m = 0, worst_deg = 0;
    for (const auto& p : est) {
        worst_m = std::max(worst_m, p.pose.translation().norm());
        const Eigen::AngleAxisd a(p.pose.getRotationMatrix().asEigen());
        worst_deg = std::max(worst_deg, a.angle() * 180 / M_PI);
    }
    EXPECT_LT(worst_m, 0.03);
    EXPECT_LT(worst_deg, 1.0);

    std::ofstream(dir / "gap.ini") << "[localmap.odometry]\nmax_azimuth_gap = 20\n";
    r = runCoopmap("localmap " + (dir / "e.rawlog").string() + " -o " + (dir / "none").string() +
                   " -c " + (dir / "gap.ini").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("e.rawlog"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("all 14 LiDAR turns are partial"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "none" / "trajectory.tum"));
}
}  // namespace
