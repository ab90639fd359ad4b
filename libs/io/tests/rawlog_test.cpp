// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/io/rawlog.h>
#include <coopmap/io/velodyne_obs.h>
#include <coopmap/test/helpers.h>
#include <gtest/gtest.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/serialization/CArchive.h>

#include <fstream>
#include <random>

namespace {
using namespace coopmap;
using namespace mrpt::obs;
namespace fs = std::filesystem;
using mrpt::poses::CPose3D;

mrpt::Clock::time_point at(double t) { return mrpt::Clock::fromDouble(t); }

CObservation2DRangeScan::Ptr scan(double t, bool right_to_left) {
    auto s = CObservation2DRangeScan::Create();
    s->timestamp = at(t);
    s->sensorLabel = "LASER";
    s->aperture = static_cast<float>(M_PI);
    s->rightToLeft = right_to_left;
    s->maxRange = 30.0f;
    s->sensorPose = CPose3D(0.1, 0, 0.3, 0, 0, 0);
    s->resizeScan(3);
    for (int i = 0; i < 3; ++i) s->setScanRange(i, 1.0f + static_cast<float>(i));
    s->setScanRangeValidity(0, true);
    s->setScanRangeValidity(1, false);
    s->setScanRangeValidity(2, true);
    return s;
}

/// A rawlog in observations-only format, slightly out of time order.
fs::path writeMixedRawlog(const fs::path& path) {
    io::RawlogWriter w(path);
    w.write(*scan(10.0, true));
    auto imu = CObservationIMU::Create();
    imu->timestamp = at(9.95);  // earlier than the scan before it
    imu->sensorLabel = "IMU";
    imu->set(IMU_WZ, 0.5);
    imu->set(IMU_Z_ACC, 9.81);
    w.write(*imu);
    auto odo = CObservationOdometry::Create();
    odo->timestamp = at(10.05);
    odo->sensorLabel = "ODOM";
    odo->odometry = mrpt::poses::CPose2D(1, 2, 0.3);
    w.write(*odo);
    auto pc = CObservationPointCloud::Create();
    pc->timestamp = at(10.1);
    pc->sensorLabel = "CLOUD";
    pc->sensorPose = CPose3D(0, 0, 0.85, 0, 0, 0);
    auto m = mrpt::maps::CPointsMapXYZI::Create();
    m->insertPointFast(1, 2, 3);
    m->setPointIntensity(0, 0.25f);
    pc->pointcloud = m;
    w.write(*pc);
    // A VLP-16 turn encoded by us.
    std::vector<io::vlp16::Firing> fs_(48);
    for (std::size_t i = 0; i < fs_.size(); ++i) {
        fs_[i].time = 10.2 + static_cast<double>(i) * io::vlp16::kFiringTime;
        fs_[i].azimuth = static_cast<double>(i) * 0.2 * M_PI / 180;
        fs_[i].range.fill(5.0f);
    }
    const auto packets = io::vlp16::encodePackets(fs_);
    w.write(*io::makeVelodyneScan(packets, 10.2, "VLP16", CPose3D(0, 0, 0.85, 0, 0, 0)));
    w.write(*scan(10.3, false));
    w.commit();
    return path;
}

TEST(RawlogReader, YieldsNormalisedSamplesInTimeOrder) {
    const auto path = writeMixedRawlog(test::scratchDir("rawlog_mixed") / "m.rawlog");
    io::RawlogReader r(path);
    std::vector<io::Sample> s;
    while (auto x = r.next()) s.push_back(std::move(*x));
    ASSERT_EQ(s.size(), 6u);
    for (std::size_t i = 1; i < s.size(); ++i) EXPECT_LE(s[i - 1].timestamp, s[i].timestamp);
    // IMU first (9.95).
    const auto& imu = std::get<core::ImuSample>(s[0].data);
    EXPECT_DOUBLE_EQ(imu.gyro.z(), 0.5);
    EXPECT_DOUBLE_EQ(imu.accel.z(), 9.81);
    EXPECT_FALSE(imu.orientation.has_value());
    const auto& sc = std::get<core::ScanFrame>(s[1].data);
    EXPECT_EQ(sc.ranges, (std::vector<float>{1, 2, 3}));
    EXPECT_EQ(sc.valid, (std::vector<bool>{true, false, true}));
    EXPECT_NEAR(sc.angle_start, -M_PI / 2, 1e-6);
    EXPECT_NEAR(sc.T_robot_sensor.x(), 0.1, 1e-12);
    const auto& odo = std::get<core::OdometrySample>(s[2].data);
    EXPECT_DOUBLE_EQ(odo.T_odom_robot.phi(), 0.3);
    const auto& pc = std::get<core::LidarFrame>(s[3].data);
    ASSERT_EQ(pc.points.size(), 1u);
    EXPECT_FLOAT_EQ(pc.points[0].z, 3);
    EXPECT_FLOAT_EQ(pc.points[0].intensity, 0.25f);
    EXPECT_NEAR(pc.T_robot_sensor.z(), 0.85, 1e-12);
    const auto& v = std::get<core::LidarFrame>(s[4].data);
    EXPECT_EQ(s[4].mrpt_class, "CObservationVelodyneScan");
    EXPECT_EQ(v.points.size(), 48u * 16u);
    EXPECT_NEAR(v.timestamp, 10.2, 1e-6);
    EXPECT_NEAR(v.T_robot_sensor.z(), 0.85, 1e-12);
    // A left-to-right scan is reversed so that beams run counter-clockwise.
    const auto& sc2 = std::get<core::ScanFrame>(s[5].data);
    EXPECT_EQ(sc2.ranges, (std::vector<float>{3, 2, 1}));
}

TEST(RawlogReader, SelectsSensorsByLabel) {
    const auto path = writeMixedRawlog(test::scratchDir("rawlog_label") / "m.rawlog");
    io::RawlogReadOptions opts;
    opts.labels = {"LASER", "IMU"};
    io::RawlogReader r(path, opts);
    std::size_t n = 0;
    while (auto x = r.next()) {
        EXPECT_TRUE(x->sensor_label == "LASER" || x->sensor_label == "IMU");
        ++n;
    }
    EXPECT_EQ(n, 3u);
}

TEST(RawlogReader, ActionSensoryFrameFormat_OdometryAccumulated) {
    const auto path = test::scratchDir("rawlog_sf") / "sf.rawlog";
    {
        mrpt::io::CFileGZOutputStream f(path.string());
        auto a = mrpt::serialization::archiveFrom(f);
        for (int k = 0; k < 3; ++k) {
            CActionCollection acts;
            CActionRobotMovement2D mv;
            mv.timestamp = at(100.0 + k);
            CActionRobotMovement2D::TMotionModelOptions opts;
            mv.computeFromOdometry(mrpt::poses::CPose2D(1, 0, M_PI / 2), opts);
            acts.insert(mv);
            a << acts;
            CSensoryFrame sf;
            sf.insert(scan(100.0 + k + 0.01, true));
            a << sf;
        }
    }
    io::RawlogReader r(path);
    std::vector<io::Sample> s;
    while (auto x = r.next()) s.push_back(std::move(*x));
    ASSERT_EQ(s.size(), 6u);
    const auto& last = std::get<core::OdometrySample>(s[4].data);
    // Three steps of (1 m forward, turn left 90 deg): (1,0) -> (1,1) -> (0,1), heading -90 deg.
    EXPECT_NEAR(last.T_odom_robot.x(), 0.0, 1e-9);
    EXPECT_NEAR(last.T_odom_robot.y(), 1.0, 1e-9);
    EXPECT_NEAR(std::abs(last.T_odom_robot.phi()), M_PI / 2, 1e-9);
    EXPECT_EQ(s[5].sensor_label, "LASER");
}

std::string readBytes(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), {}};
}

TEST(RawlogReader, TruncatedFileNamesFileAndOffset) {
    const auto dir = test::scratchDir("rawlog_trunc");
    const auto path = dir / "full.rawlog";
    {
        // Uncompressed, so that cutting the file cuts an object.
        io::RawlogWriter w(path, 0);
        for (int k = 0; k < 5; ++k) w.write(*scan(k, true));
        w.commit();
    }
    const auto bytes = readBytes(path);
    std::ofstream(dir / "cut.rawlog", std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size() * 3 / 5));
    io::RawlogReader r(dir / "cut.rawlog");
    try {
        while (r.next()) {
        }
        FAIL() << "no error";
    } catch (const std::runtime_error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("cut.rawlog"), std::string::npos) << msg;
        EXPECT_NE(msg.find("byte "), std::string::npos) << msg;
    }
}

TEST(RawlogReader, EmptyFileIsAnErrorThatSaysSo) {
    const auto dir = test::scratchDir("rawlog_empty");
    std::ofstream(dir / "empty.rawlog").close();
    try {
        io::RawlogReader r(dir / "empty.rawlog");
        FAIL() << "no error";
    } catch (const std::runtime_error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("empty.rawlog"), std::string::npos) << msg;
        EXPECT_NE(msg.find("empty file"), std::string::npos) << msg;
    }
}

// Fuzz-style: truncations and bit flips of a small rawlog give an error or fewer samples, never
// a crash.
TEST(RawlogReader, FuzzedFilesNeverCrash) {
    const auto dir = test::scratchDir("rawlog_fuzz");
    const auto good = writeMixedRawlog(dir / "good.rawlog");
    const auto bytes = readBytes(good);
    std::mt19937 rng(3);
    for (int trial = 0; trial < 40; ++trial) {
        std::string b = bytes;
        if (trial % 2 == 0) {
            b.resize(std::uniform_int_distribution<std::size_t>(0, b.size() - 1)(rng));
        } else {
            for (int k = 0; k < 3; ++k)
                b[std::uniform_int_distribution<std::size_t>(0, b.size() - 1)(rng)] ^=
                    static_cast<char>(1 << (k + trial % 5));
        }
        auto p = dir / "f";
        p += std::to_string(trial);
        p += ".rawlog";
        std::ofstream(p, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
        try {
            io::RawlogReader r(p);
            std::size_t n = 0;
            while (r.next() && n < 100) ++n;
        } catch (const std::exception&) {
        }
    }
    SUCCEED();
}

TEST(RawlogWriter, NoOutputWithoutCommit) {
    const auto dir = test::scratchDir("rawlog_nocommit");
    {
        io::RawlogWriter w(dir / "x.rawlog");
        w.write(*scan(0, true));
    }
    EXPECT_FALSE(fs::exists(dir / "x.rawlog"));
    EXPECT_TRUE(fs::is_empty(dir));
}

}  // namespace

namespace {
TEST(RawlogReader, TruncatedGzipIsAnError) {
    const auto dir = coopmap::test::scratchDir("rawlog_trunc_gz");
    {
        coopmap::io::RawlogWriter w(dir / "full.rawlog");
        for (int k = 0; k < 50; ++k) w.write(*scan(k, true));
        w.commit();
    }
    const auto bytes = readBytes(dir / "full.rawlog");
    std::ofstream(dir / "cut.rawlog", std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
    coopmap::io::RawlogReader r(dir / "cut.rawlog");
    std::size_t n = 0;
    EXPECT_THROW(
        {
            while (r.next()) ++n;
        },
        std::runtime_error);
    EXPECT_LT(n, 50u);
}
}  // namespace
