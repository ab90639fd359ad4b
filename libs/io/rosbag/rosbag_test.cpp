// SPDX-License-Identifier: BSD-3-Clause
// A bag written here with rosbag_storage round-trips through convertBag with intensity, ring and
// per-point time intact and the /tf_static sensor poses applied. (C++17: ROS 1 message headers.)
#include <coopmap/io/rosbag.h>
#include <coopmap/test/helpers.h>
#include <gtest/gtest.h>
#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationVelodyneScan.h>
#include <mrpt/serialization/CArchive.h>
#include <mrpt/system/datetime.h>
#include <rosbag/bag.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <cstring>
#include <fstream>
#include <random>

namespace {
namespace fs = std::filesystem;

sensor_msgs::PointCloud2 cloud(double stamp, int n) {
    sensor_msgs::PointCloud2 m;
    m.header.stamp = ros::Time(stamp);
    m.header.frame_id = "velodyne";
    m.height = 1;
    m.width = static_cast<std::uint32_t>(n);
    auto field = [&](const char* name, std::uint32_t off, std::uint8_t type) {
        sensor_msgs::PointField f;
        f.name = name;
        f.offset = off;
        f.datatype = type;
        f.count = 1;
        m.fields.push_back(f);
    };
    using sensor_msgs::PointField;
    field("x", 0, PointField::FLOAT32);
    field("y", 4, PointField::FLOAT32);
    field("z", 8, PointField::FLOAT32);
    field("intensity", 12, PointField::FLOAT32);
    field("ring", 16, PointField::UINT16);
    field("time", 18, PointField::FLOAT32);
    m.point_step = 22;
    m.row_step = m.point_step * m.width;
    m.data.resize(m.row_step);
    for (int i = 0; i < n; ++i) {
        std::uint8_t* p = m.data.data() + i * m.point_step;
        const float v[4] = {1.0f + static_cast<float>(i), 2.0f, 0.5f, static_cast<float>(10 * i)};
        std::memcpy(p, v, 16);
        const std::uint16_t ring = static_cast<std::uint16_t>(i % 16);
        std::memcpy(p + 16, &ring, 2);
        const float t = 0.001f * static_cast<float>(i);
        std::memcpy(p + 18, &t, 4);
    }
    return m;
}

fs::path writeBag(const fs::path& dir) {
    const auto path = dir / "t.bag";
    rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
    tf2_msgs::TFMessage tf;
    geometry_msgs::TransformStamped t;
    t.header.frame_id = "base_link";
    t.child_frame_id = "velodyne";
    t.transform.translation.z = 0.85;
    t.transform.rotation.w = 1;
    tf.transforms.push_back(t);
    t.child_frame_id = "imu_link";
    t.transform.translation.z = 0.1;
    tf.transforms.push_back(t);
    bag.write("/tf_static", ros::Time(1000), tf);
    for (int k = 0; k < 3; ++k) {
        bag.write("/velodyne_points", ros::Time(1000.0 + 0.1 * k), cloud(1000.0 + 0.1 * k, 20));
        sensor_msgs::Imu imu;
        imu.header.stamp = ros::Time(1000.05 + 0.1 * k);
        imu.header.frame_id = "imu_link";
        imu.angular_velocity.z = 0.3;
        imu.linear_acceleration.z = 9.81;
        imu.orientation_covariance[0] = -1;
        bag.write("/imu/data", imu.header.stamp, imu);
    }
    return path;
}

TEST(ConvertBag, RoundTripKeepsIntensityRingTimeAndTfPoses) {
    const auto dir = coopmap::test::scratchDir("bag_roundtrip");
    const auto bag = writeBag(dir);
    const auto rep = coopmap::io::convertBag(bag, dir / "b.rawlog");
    EXPECT_EQ(rep.lidar_topic, "/velodyne_points");
    EXPECT_EQ(rep.imu_topic, "/imu/data");
    EXPECT_EQ(rep.clouds, 3u);
    EXPECT_EQ(rep.imu, 3u);
    EXPECT_TRUE(rep.lidar_pose_from_tf);
    EXPECT_TRUE(rep.imu_pose_from_tf);

    mrpt::io::CFileGZInputStream in((dir / "b.rawlog").string());
    auto a = mrpt::serialization::archiveFrom(in);
    std::size_t clouds = 0, imus = 0;
    while (true) {
        mrpt::serialization::CSerializable::Ptr o;
        try {
            o = a.ReadObject();
        } catch (const mrpt::serialization::CExceptionEOF&) {
            break;
        }
        if (auto v = std::dynamic_pointer_cast<mrpt::obs::CObservationVelodyneScan>(o)) {
            const auto& pc = v->point_cloud;
            ASSERT_EQ(pc.size(), 20u);
            ASSERT_EQ(pc.laser_id.size(), 20u);
            ASSERT_EQ(pc.timestamp.size(), 20u);
            const double t0 = 1000.0 + 0.1 * static_cast<double>(clouds);
            EXPECT_NEAR(mrpt::Clock::toDouble(v->timestamp), t0, 1e-6);
            for (std::size_t i = 0; i < 20; ++i) {
                EXPECT_FLOAT_EQ(pc.x[i], 1.0f + static_cast<float>(i));
                EXPECT_EQ(pc.intensity[i], 10 * i);
                EXPECT_EQ(pc.laser_id[i], static_cast<int>(i % 16));
                EXPECT_NEAR(mrpt::Clock::toDouble(pc.timestamp[i]) - t0,
                            0.001 * static_cast<double>(i),
                            2e-6);
            }
            EXPECT_NEAR(v->sensorPose.z(), 0.85, 1e-12);
            EXPECT_EQ(v->sensorLabel, "LIDAR");
            ++clouds;
        } else if (auto imu = std::dynamic_pointer_cast<mrpt::obs::CObservationIMU>(o)) {
            EXPECT_DOUBLE_EQ(imu->rawMeasurements[mrpt::obs::IMU_WZ], 0.3);
            EXPECT_FALSE(imu->has(mrpt::obs::IMU_ORI_QUAT_W));
            EXPECT_NEAR(imu->sensorPose.z(), 0.1, 1e-12);
            ++imus;
        }
    }
    EXPECT_EQ(clouds, 3u);
    EXPECT_EQ(imus, 3u);
}

TEST(ConvertBag, MissingTopicAndBadFileAreErrors_NoOutput) {
    const auto dir = coopmap::test::scratchDir("bag_errors");
    const auto bag = writeBag(dir);
    coopmap::io::BagOptions opt;
    opt.lidar_topic = "/os_cloud_node/points";
    try {
        (void)coopmap::io::convertBag(bag, dir / "b.rawlog", opt);
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("/os_cloud_node/points"), std::string::npos)
            << e.what();
    }
    EXPECT_FALSE(fs::exists(dir / "b.rawlog"));
    std::ofstream(dir / "bad.bag") << "#ROSBAG V2.0\ngarbage";
    EXPECT_THROW((void)coopmap::io::convertBag(dir / "bad.bag", dir / "c.rawlog"),
                 std::runtime_error);
    EXPECT_FALSE(fs::exists(dir / "c.rawlog"));
}

// Fuzz-style: truncated and bit-flipped bags give an error (naming the file) or a conversion,
// never a crash.
TEST(ConvertBag, FuzzedBagsNeverCrash) {
    const auto dir = coopmap::test::scratchDir("bag_fuzz");
    const auto bag = writeBag(dir);
    std::string good;
    {
        std::ifstream f(bag, std::ios::binary);
        good.assign(std::istreambuf_iterator<char>(f), {});
    }
    std::mt19937 rng(17);
    std::size_t errors = 0;
    for (int trial = 0; trial < 30; ++trial) {
        std::string b = good;
        if (trial % 2 == 0) {
            b.resize(std::uniform_int_distribution<std::size_t>(0, b.size() - 1)(rng));
        } else {
            for (int k = 0; k < 4; ++k)
                b[std::uniform_int_distribution<std::size_t>(0, b.size() - 1)(rng)] ^=
                    static_cast<char>(1 << (k + trial % 4));
        }
        const auto p = dir / ("f" + std::to_string(trial) + ".bag");
        std::ofstream(p, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
        try {
            (void)coopmap::io::convertBag(p, dir / "o.rawlog");
        } catch (const std::runtime_error& e) {
            ++errors;
            EXPECT_NE(std::string(e.what()).find(p.filename().string()), std::string::npos)
                << e.what();
        }
    }
    EXPECT_GT(errors, 5u);
}

TEST(CoopmapConvertBag, BlackBox_ConvertThenInfo) {
    const auto dir = coopmap::test::scratchDir("bag_cli");
    const auto bag = writeBag(dir);
    auto r = coopmap::test::runCoopmap("info '" + bag.string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("/velodyne_points"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("20 / 20 / 20"), std::string::npos) << r.out;
    r = coopmap::test::runCoopmap("convert '" + bag.string() + "' -o '" +
                                  (dir / "x.rawlog").string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("3 clouds from /velodyne_points (60 points), 3 IMU samples"),
              std::string::npos)
        << r.out;
    // Our rawlog reader gives the cloud back (20 points a frame, rings 0..15).
    r = coopmap::test::runCoopmap("info '" + (dir / "x.rawlog").string() + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("LIDAR"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("20 / 20 / 20"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("IMU rate: 10.000 Hz"), std::string::npos) << r.out;
}

}  // namespace
