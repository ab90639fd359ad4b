// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/io/params.h>
#include <coopmap/io/velodyne_obs.h>
#include <coopmap/io/vlp16.h>
#include <coopmap/sim/lidar.h>
#include <coopmap/sim/vlp16_packets.h>
#include <gtest/gtest.h>
#include <mrpt/maps/CPointsMapXYZI.h>

#include <cstring>
#include <map>
#include <set>

namespace coopmap::sim {
namespace {

// A 20 m x 12 m box room, 3 m high, nothing else.
Scene boxScene() {
    return parseScene(R"({"ceiling_height": 3,
      "walls": [{"id": "room", "closed": true, "points": [[0,0],[20,0],[20,12],[0,12]]}],
      "robots": [{"waypoints": [[3,6],[17,6]]}]})",
                      "box.json");
}

LidarModelParams noiseless() {
    LidarModelParams p;
    p.range_noise = 0;
    p.dropout = 0;
    return p;
}

Eigen::Isometry3d mount(double h) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().z() = h;
    return T;
}

/// Range from `o` along `d` to the box room (walls, floor, ceiling).
double boxRange(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    double r = 1e9;
    const auto slab = [&](double oo, double dd, double lo, double hi) {
        if (dd > 1e-12) r = std::min(r, (hi - oo) / dd);
        if (dd < -1e-12) r = std::min(r, (lo - oo) / dd);
    };
    slab(o.x(), d.x(), 0, 20);
    slab(o.y(), d.y(), 0, 12);
    slab(o.z(), d.z(), 0, 3);
    return r;
}

TEST(Vlp16, LasersCoverMinus15To15DegreesEvery2) {
    std::set<int> elev, rings;
    for (int k = 0; k < Vlp16::kLasers; ++k) {
        elev.insert(static_cast<int>(std::lround(Vlp16::elevation(k) * 180 / M_PI)));
        rings.insert(Vlp16::ring(k));
        EXPECT_GE(Vlp16::ring(k), Vlp16::ring(0));
    }
    EXPECT_EQ(elev.size(), 16u);
    EXPECT_EQ(*elev.begin(), -15);
    EXPECT_EQ(*elev.rbegin(), 15);
    EXPECT_EQ(rings.size(), 16u);
    EXPECT_EQ(Vlp16::ring(0), 0);    // -15 deg
    EXPECT_EQ(Vlp16::ring(15), 15);  // +15 deg
    EXPECT_EQ(Vlp16::ring(1), 8);    // +1 deg
    EXPECT_EQ(Vlp16::columns(10.0), 1800);
}

TEST(Vlp16Simulator, StandingStillEveryRangeIsExact) {
    const Scene scene = boxScene();
    const SceneGeometry g(scene);
    const Vlp16Simulator sim(g, noiseless());
    const RobotMotion m(scene.robots[0], MotionParams{.bump_roll = 0, .bump_pitch = 0}, 0.0, 1);
    std::mt19937_64 rng(1);
    const LidarTurn turn = sim.simulateTurn(m, mount(0.85), 0.0, 100.0, rng);  // still at the start
    ASSERT_EQ(turn.returns.size(), 1800u * 16u);  // a closed room: every ray returns
    EXPECT_DOUBLE_EQ(turn.timestamp, 100.0);
    const Eigen::Vector3d o(3, 6, 0.85);
    const auto manual = io::vlp16::Calibration::vlp16();
    float last_time = -1;
    for (const auto& r : turn.returns) {
        // Each laser fires from its vertical offset in the head (VLP-16 manual).
        const Eigen::Vector3d os(0, 0, manual.vertical_offset[r.laser]);
        const Eigen::Vector3d d = (r.point.cast<double>() - os).normalized();
        ASSERT_NEAR(r.range, boxRange(o + os, d), 1e-4);
        ASSERT_NEAR((r.point.cast<double>() - os).norm(), r.range, 1e-4);
        ASSERT_GT(r.time, last_time);
        last_time = r.time;
        ASSERT_LT(r.time, 0.1);
        ASSERT_NEAR(std::asin(d.z()), Vlp16::elevation(r.laser), 1e-6);
    }
    // The head turns clockwise: bearing of column 450 (a quarter turn later) is -90 deg.
    const auto& q = turn.returns[450 * 16];
    EXPECT_NEAR(std::atan2(q.point.y(), q.point.x()), -M_PI / 2, 1e-3);
    EXPECT_NEAR(q.time, 0.025, 1e-6);
}

TEST(Vlp16Simulator, MovingSweepIsDistortedAndEachReturnUsesItsOwnPose) {
    const Scene scene = boxScene();
    const SceneGeometry g(scene);
    const Vlp16Simulator sim(g, noiseless());
    const RobotMotion m(scene.robots[0], MotionParams{}, 0.0, 1);
    const double t = 8.0;  // cruising
    ASSERT_GT(m.state(t).v, 1.0);
    std::mt19937_64 rng(1);
    const LidarTurn turn = sim.simulateTurn(m, mount(0.85), t, 0.0, rng);
    double worst_own = 0, worst_start = 0;
    const Eigen::Isometry3d T_start = m.isoWorldRobot(t) * mount(0.85);
    for (const auto& r : turn.returns) {
        const Eigen::Isometry3d T_own = m.isoWorldRobot(t + r.time) * mount(0.85);
        worst_own =
            std::max(worst_own, (T_own * r.point.cast<double>() - r.world.cast<double>()).norm());
        worst_start = std::max(worst_start,
                               (T_start * r.point.cast<double>() - r.world.cast<double>()).norm());
    }
    EXPECT_LT(worst_own, 2e-3);    // exact up to the per-sequence pose (lasers 2.3 us apart)
    EXPECT_GT(worst_start, 0.08);  // ~v * 0.1 s: the sweep is distorted by the motion
}

TEST(Vlp16Simulator, NoiseAndDropoutsFollowTheParameters) {
    const Scene scene = boxScene();
    const SceneGeometry g(scene);
    LidarModelParams p;
    p.range_noise = 0.03;
    p.dropout = 0.1;
    const Vlp16Simulator sim(g, p);
    const RobotMotion m(scene.robots[0], MotionParams{.bump_roll = 0, .bump_pitch = 0}, 0.0, 1);
    std::mt19937_64 rng(3);
    const LidarTurn turn = sim.simulateTurn(m, mount(0.85), 0.0, 0.0, rng);
    const double kept = static_cast<double>(turn.returns.size()) / (1800 * 16);
    EXPECT_NEAR(kept, 0.9, 0.01);
    double sum = 0, sum2 = 0;
    const Eigen::Vector3d o(3, 6, 0.85);
    for (const auto& r : turn.returns) {
        const double e = r.range - boxRange(o, r.point.cast<double>().normalized());
        sum += e;
        sum2 += e * e;
    }
    const double n = static_cast<double>(turn.returns.size());
    EXPECT_NEAR(sum / n, 0, 0.002);
    EXPECT_NEAR(std::sqrt(sum2 / n), 0.03, 0.002);
    // Same seed, same turn.
    std::mt19937_64 rng2(3);
    const LidarTurn again = sim.simulateTurn(m, mount(0.85), 0.0, 0.0, rng2);
    ASSERT_EQ(again.returns.size(), turn.returns.size());
    EXPECT_EQ(again.returns[1234].range, turn.returns[1234].range);
}

TEST(ToLidarFrame, CarriesRingTimeAndIntensity) {
    const Scene scene = boxScene();
    const SceneGeometry g(scene);
    const Vlp16Simulator sim(g, noiseless());
    const RobotMotion m(scene.robots[0], MotionParams{}, 0.0, 1);
    std::mt19937_64 rng(1);
    const LidarTurn turn = sim.simulateTurn(m, mount(0.85), 0.0, 5.0, rng);
    const auto f = toLidarFrame(turn, "VLP16", mrpt::poses::CPose3D(0, 0, 0.85, 0, 0, 0));
    ASSERT_EQ(f.points.size(), turn.returns.size());
    EXPECT_EQ(f.points[0].ring, 0);
    EXPECT_EQ(f.points[15].ring, 15);
    EXPECT_NEAR(f.duration(), 0.1, 1e-3);
    const auto obs = toPointCloudObservation(turn, "VLP16", f.T_robot_sensor);
    ASSERT_EQ(obs->pointcloud->size(), turn.returns.size());
    auto xyzi = std::dynamic_pointer_cast<mrpt::maps::CPointsMapXYZI>(obs->pointcloud);
    ASSERT_TRUE(xyzi);
    EXPECT_NEAR(xyzi->getPointIntensity(7) * 255, turn.returns[7].intensity, 1e-3);
}

/// Decodes both firings of every block (the reference for the simulator's own encoder).
std::map<std::pair<int, int>, double> decodeAll(const mrpt::obs::CObservationVelodyneScan& obs) {
    std::map<std::pair<int, int>, double> out;  // (column, laser) -> range
    int packet = 0;
    for (const auto& pk : obs.scan_packets) {
        const auto* bytes = reinterpret_cast<const std::uint8_t*>(&pk);
        for (int b = 0; b < 12; ++b) {
            const std::uint8_t* blk = bytes + 100 * b;
            EXPECT_EQ(blk[0] | (blk[1] << 8), 0xEEFF);
            for (int i = 0; i < 32; ++i) {
                const std::uint8_t* r = blk + 4 + 3 * i;
                const int units = r[0] | (r[1] << 8);
                if (units == 0) continue;
                out[{packet * 24 + 2 * b + i / 16, i % 16}] = units * 0.002;
            }
        }
        ++packet;
    }
    return out;
}

/// Simulated returns by (column, laser id or ring).
using ReturnIndex = std::map<std::pair<int, int>, const LidarReturn*>;

/// The return with key `id` nearest to the decoded point q, among the columns within 2 of q's
/// azimuth (0.2 deg columns, clockwise from +x); nullptr if there is none.
std::pair<const LidarReturn*, double> nearestReturn(const ReturnIndex& by,
                                                    const Eigen::Vector3d& q,
                                                    int id) {
    const int col = static_cast<int>(std::lround(
                        std::fmod(-std::atan2(q.y(), q.x()) * 180 / M_PI + 360, 360) / 0.2)) %
                    1800;
    const LidarReturn* best = nullptr;
    double best_d = 1e9;
    for (int dc = -2; dc <= 2; ++dc) {
        const auto it = by.find({(col + dc + 1800) % 1800, id});
        if (it == by.end()) continue;
        const double d = (it->second->point.cast<double>() - q).norm();
        if (d < best_d) best_d = d, best = it->second;
    }
    return {best, best_d};
}

TEST(EncodeVlp16Turn, PacketsDecodeBackToTheCastPoints) {
    const Scene scene = boxScene();
    const SceneGeometry g(scene);
    const Vlp16Simulator sim(g, LidarModelParams{});  // with noise and dropouts
    const RobotMotion m(scene.robots[0], MotionParams{}, 0.0, 1);
    std::mt19937_64 rng(9);
    const LidarTurn turn = sim.simulateTurn(m, mount(0.85), 6.0, 1.7e9, rng);
    const auto obs = encodeVlp16Turn(
        turn, "VLP16", mrpt::poses::CPose3D(0, 0, 0.85, 0, 0, 0), 10.0, 0.4, 100, true);
    ASSERT_EQ(obs->scan_packets.size(), 75u);
    EXPECT_EQ(obs->scan_packets[0].velodyne_model_ID, 0x22);
    EXPECT_EQ(obs->scan_packets[0].laser_return_mode, 0x37);
    EXPECT_EQ(obs->scan_packets[3].blocks[5].rotation(), (3 * 24 + 10) * 20);  // 0.2 deg per column
    EXPECT_EQ(obs->scan_packets[0].gps_timestamp(),
              static_cast<std::uint32_t>(std::llround(std::fmod(1.7e9 + 6.0, 3600.0) * 1e6)));
    // Every return, both firings: the range within the 2 mm quantisation.
    const auto all = decodeAll(*obs);
    ASSERT_EQ(all.size(), turn.returns.size());
    for (const auto& r : turn.returns) {
        const auto it = all.find({r.column, r.laser});
        ASSERT_NE(it, all.end());
        ASSERT_NEAR(it->second, r.range, 0.001 + 1e-5);  // float ranges
    }
    // Our decoder with the default [io.vlp16] calibration (the manual's vertical offsets) gives
    // back the cast points: the simulator and the decoder agree on the sensor's geometry.
    const auto manual = io::vlp16::Calibration::vlp16();
    {
        const io::Vlp16Params vp;
        const core::LidarFrame f = io::toLidarFrame(*obs, vp.calibration(), vp.decodeOptions());
        ReturnIndex by_ring;  // (column, ring)
        for (const auto& r : turn.returns) by_ring[{r.column, Vlp16::ring(r.laser)}] = &r;
        ASSERT_GT(f.points.size(), turn.returns.size() * 9 / 10);
        double worst_ours = 0;
        for (const auto& p : f.points) {
            const auto [best, d] = nearestReturn(by_ring, Eigen::Vector3d(p.x, p.y, p.z), p.ring);
            ASSERT_NE(best, nullptr) << "ring " << p.ring << " time " << p.time;
            worst_ours = std::max(worst_ours, d);
            // 1 mm range rounding + 0.01 deg azimuth units.
            ASSERT_LT(d, 0.0011 + 1.8e-4 * best->range)
                << "ring " << p.ring << " col " << best->column;
        }
        RecordProperty("worst_decode_error_mm", std::to_string(worst_ours * 1e3));
    }
    // MRPT's own decoder gives the same points (x, y, z in the sensor frame) for what it decodes.
    mrpt::obs::CObservationVelodyneScan::TGeneratePointCloudParameters gp;
    gp.minDistance = 0.1f;
    gp.generatePerPointAzimuth = true;
    obs->generatePointCloud(gp);
    const auto& pc = obs->point_cloud;
    ASSERT_GT(pc.size(), 0u);
    ReturnIndex by_key;  // (column, laser)
    for (const auto& r : turn.returns) by_key[{r.column, r.laser}] = &r;
    std::size_t matched = 0;
    double worst = 0;
    for (std::size_t i = 0; i < pc.size(); ++i) {
        const int laser = pc.laser_id[i];
        // The simulated return of this laser whose direction is closest.
        const auto [best, best_d] =
            nearestReturn(by_key, Eigen::Vector3d(pc.x[i], pc.y[i], pc.z[i]), laser);
        ASSERT_NE(best, nullptr) << i;
        // 2 mm quantisation (1 mm rounding) + MRPT's integer 0.01 deg azimuths (it truncates the
        // per-laser timing correction: up to 0.014 deg measured, 2.5e-4 rad) + MRPT applies the
        // vertical offset as for an HDL (xy - off sin(el), z + off cos(el)), not as the VLP-16
        // manual does (z + off): up to 2.9 mm apart for the -15 deg laser's 11.2 mm.
        const double el = Vlp16::elevation(laser), off = std::abs(manual.vertical_offset[laser]);
        ASSERT_LT(best_d,
                  0.001 + 2.5e-4 * best->range + off * (std::abs(std::sin(el)) + 1 - std::cos(el)))
            << "laser " << laser << " col " << best->column;
        worst = std::max(worst, best_d);
        ++matched;
    }
    // MRPT 2.5.8 decodes only the first firing of each block (MRPT_NOTES): about half.
    EXPECT_NEAR(static_cast<double>(matched) / static_cast<double>(turn.returns.size()), 0.5, 0.02);
    RecordProperty("worst_mrpt_decode_error_mm", std::to_string(worst * 1e3));
}

TEST(PacketAzimuth, ClockwiseFromXInHundredthsOfADegree) {
    EXPECT_EQ(packetAzimuth(0), 0);
    EXPECT_EQ(packetAzimuth(-M_PI / 2), 9000);
    EXPECT_EQ(packetAzimuth(M_PI / 2), 27000);
    EXPECT_EQ(packetAzimuth(-2 * M_PI + 1e-9), 0);
}

}  // namespace
}  // namespace coopmap::sim
