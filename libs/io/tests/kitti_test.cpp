// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/io/kitti.h>
#include <coopmap/io/rawlog.h>
#include <coopmap/test/helpers.h>
#include <gtest/gtest.h>

#include <fstream>

namespace {
using namespace coopmap;
namespace fs = std::filesystem;

void writeBin(const fs::path& p, const std::vector<float>& xyzi) {
    std::ofstream(p, std::ios::binary)
        .write(reinterpret_cast<const char*>(xyzi.data()),
               static_cast<std::streamsize>(xyzi.size() * 4));
}

TEST(ConvertKitti, FramesStampsAndImuInTimeOrder) {
    const auto dir = test::scratchDir("kitti");
    fs::create_directories(dir / "seq/velodyne");
    writeBin(dir / "seq/velodyne/000000.bin", {1, 2, 3, 0.5f, 4, 5, 6, 0.25f});
    writeBin(dir / "seq/velodyne/000001.bin", {7, 8, 9, 1.0f});
    std::ofstream(dir / "seq/times.txt") << "1000.0\n1000.1\n";
    std::ofstream(dir / "imu.csv")
        << "t,wx,wy,wz,ax,ay,az\n1000.05,0,0,0.1,0,0,9.8\n999.95,0,0,0.2,0,0,9.8\n";
    io::KittiOptions opt;
    opt.imu_csv = dir / "imu.csv";
    opt.T_robot_lidar = mrpt::poses::CPose3D(0, 0, 0.85, 0, 0, 0);
    const auto rep = io::convertKitti(dir / "seq", dir / "k.rawlog", opt);
    EXPECT_EQ(rep.frames, 2u);
    EXPECT_EQ(rep.points, 3u);
    EXPECT_EQ(rep.imu, 2u);
    io::RawlogReader r(dir / "k.rawlog");
    std::vector<io::Sample> s;
    while (auto x = r.next()) s.push_back(std::move(*x));
    ASSERT_EQ(s.size(), 4u);
    EXPECT_NEAR(std::get<core::ImuSample>(s[0].data).gyro.z(), 0.2, 1e-12);
    const auto& f0 = std::get<core::LidarFrame>(s[1].data);
    ASSERT_EQ(f0.points.size(), 2u);
    EXPECT_FLOAT_EQ(f0.points[1].x, 4);
    EXPECT_FLOAT_EQ(f0.points[1].intensity, 0.25f);
    EXPECT_NEAR(f0.T_robot_sensor.z(), 0.85, 1e-12);
    EXPECT_TRUE(std::holds_alternative<core::ImuSample>(s[2].data));
    EXPECT_NEAR(s[3].timestamp, 1000.1, 1e-6);
}

TEST(ConvertKitti, KittiRawDateTimeStamps) {
    const auto dir = test::scratchDir("kitti_raw");
    fs::create_directories(dir / "velodyne_points/data");
    writeBin(dir / "velodyne_points/data/0000000000.bin", {1, 2, 3, 0});
    std::ofstream(dir / "velodyne_points/timestamps.txt") << "2011-09-26 13:02:25.964389445\n";
    const auto rep = io::convertKitti(dir, dir / "k.rawlog");
    EXPECT_EQ(rep.frames, 1u);
    io::RawlogReader r(dir / "k.rawlog");
    const auto s = r.next();
    ASSERT_TRUE(s);
    EXPECT_NEAR(s->timestamp, 1317042145.964389445, 1e-5);
}

TEST(ConvertKitti, BadFolderErrors_NoOutput) {
    const auto dir = test::scratchDir("kitti_bad");
    EXPECT_THROW((void)io::convertKitti(dir, dir / "k.rawlog"), std::runtime_error);
    writeBin(dir / "000000.bin", {1, 2, 3});  // not a multiple of 16 bytes
    std::ofstream(dir / "times.txt") << "0\n";
    EXPECT_THROW((void)io::convertKitti(dir, dir / "k.rawlog"), std::runtime_error);
    EXPECT_FALSE(fs::exists(dir / "k.rawlog"));
}

}  // namespace

namespace {
TEST(ConvertKitti, RelativeStampsNeedAnOffset) {
    const auto dir = coopmap::test::scratchDir("kitti_rel");
    writeBin(dir / "000000.bin", {1, 2, 3, 0});
    std::ofstream(dir / "times.txt") << "0.000000e+00\n";
    EXPECT_THROW((void)coopmap::io::convertKitti(dir, dir / "k.rawlog"), std::runtime_error);
    coopmap::io::KittiOptions o;
    o.time_offset = 1e9;
    EXPECT_EQ(coopmap::io::convertKitti(dir, dir / "k.rawlog", o).frames, 1u);
}
}  // namespace
