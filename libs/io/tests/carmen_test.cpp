// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/io/carmen.h>
#include <coopmap/io/rawlog.h>
#include <coopmap/io/tum.h>
#include <coopmap/test/helpers.h>
#include <coopmap/test/shared_data.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <fstream>
#include <optional>
#include <random>
#include <sstream>

namespace {
using namespace coopmap;
namespace fs = std::filesystem;

fs::path real2d() { return test::sharedDataDir() / "real2d"; }

std::string flaser(double t,
                   double x,
                   double y,
                   double th,
                   double ox,
                   double oy,
                   double oth,
                   float first,
                   float no_return) {
    std::ostringstream os;
    os << "FLASER 180";
    for (int i = 0; i < 180; ++i)
        os << ' ' << (i == 0 ? first : i == 90 ? no_return : 2.0f + 0.01f * static_cast<float>(i));
    os << ' ' << x << ' ' << y << ' ' << th << ' ' << ox << ' ' << oy << ' ' << oth << ' ';
    os.precision(16);
    os << t << " nohost " << t - 1000 << '\n';
    return os.str();
}

TEST(CarmenReader, RealIntel_First300Messages) {
    COOPMAP_NEEDS_SHARED_DATA(real2d());
    io::CarmenReader r(real2d() / "intel.clf.bz2");
    std::size_t scans = 0, odom = 0;
    for (int k = 0; k < 300; ++k) {
        auto m = r.next();
        ASSERT_TRUE(m);
        if (const auto* s = std::get_if<io::CarmenScan>(&*m)) {
            ++scans;
            EXPECT_EQ(s->ranges.size(), 180u);
            EXPECT_EQ(s->kind, "FLASER");
            EXPECT_NEAR(s->timestamp, 976052857.0, 200.0);
        } else {
            ++odom;
        }
    }
    EXPECT_GT(scans, 50u);
    EXPECT_GT(odom, 50u);
    ASSERT_TRUE(r.frontLaserOffset());
    EXPECT_EQ(*r.frontLaserOffset(), 0.0);
}

TEST(RepairTimestamps, LateStampsSpreadBetweenNeighbours) {
    std::vector<double> t = {0.0, 0.2, 1.2, 0.6, 0.8, 2.0, 2.1, 1.0, 1.2};
    EXPECT_EQ(io::repairTimestamps(t), 3u);
    const std::vector<double> want = {
        0.0, 0.2, 0.4, 0.6, 0.8, 0.86666666666666667, 0.93333333333333333, 1.0, 1.2};
    ASSERT_EQ(t.size(), want.size());
    for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(t[i], want[i], 1e-12) << i;
    std::vector<double> ok = {1, 2, 2, 3};
    EXPECT_EQ(io::repairTimestamps(ok), 0u);
}

TEST(ConvertCarmen, RawLog_180DegreesNoReturnOdometryFileOrder) {
    const auto dir = test::scratchDir("carmen_raw");
    {
        std::ofstream f(dir / "r.log");
        f << "# CARMEN log\nPARAM robot_frontlaser_offset 0.0 nohost 0\n";
        f << "ODOM 0 0 0 0 0 0 100.0 nohost 0\n";
        f << flaser(100.05, 0, 0, 0, 0, 0, 0, 1.0f, 81.83f);
        f << "ODOM 0.1 0 0.01 0 0 0 100.1 nohost 0\n";
        f << flaser(100.9, 0.1, 0, 0.01, 0.1, 0, 0.01, 1.5f, 81.83f);  // stamped late
        f << flaser(100.2, 0.2, 0, 0.02, 0.2, 0, 0.02, 81.83f, 81.83f);
        f << "ODOM 0.3 0 0.03 0 0 0 100.3 nohost 0\n";
    }
    const auto rep = io::convertCarmen(dir / "r.log", dir / "r.rawlog", io::CarmenParams{});
    EXPECT_FALSE(rep.info.corrected);
    EXPECT_NEAR(rep.no_return_range, 81.83, 1e-4);
    EXPECT_EQ(rep.scans_written, 3u);
    EXPECT_EQ(rep.odometry_written, 3u);
    EXPECT_EQ(rep.timestamps_repaired, 1u);
    EXPECT_FALSE(fs::exists(io::truthPathFor(dir / "r.rawlog")));
    io::RawlogReader reader(dir / "r.rawlog");
    std::vector<io::Sample> s;
    while (auto x = reader.next()) s.push_back(std::move(*x));
    ASSERT_EQ(s.size(), 6u);
    for (std::size_t i = 1; i < s.size(); ++i) EXPECT_LE(s[i - 1].timestamp, s[i].timestamp);
    const auto& sc = std::get<core::ScanFrame>(s[1].data);
    EXPECT_EQ(s[1].sensor_label, "LASER");
    ASSERT_EQ(sc.ranges.size(), 180u);
    // 180 beams over 180 deg (not MRPT's 90), CARMEN's angles: beam i at -90 + i deg in the
    // robot frame, so the first beam to the right and the last one a degree short of the left.
    const double deg = M_PI / 180;
    EXPECT_NEAR(sc.aperture, 179 * deg, 1e-6);
    EXPECT_NEAR(sc.angleIncrement(), deg, 1e-9);
    const auto bearing = [&](const core::ScanFrame& f, std::size_t i) {
        return f.T_robot_sensor.yaw() + f.angle_start + static_cast<double>(i) * f.angleIncrement();
    };
    EXPECT_NEAR(bearing(sc, 0), -90 * deg, 1e-6);
    EXPECT_NEAR(bearing(sc, 90), 0.0, 1e-6);
    EXPECT_NEAR(bearing(sc, 179), 89 * deg, 1e-6);
    EXPECT_TRUE(sc.valid[0]);
    EXPECT_FALSE(sc.valid[90]);  // the maximum reading is no return
    EXPECT_EQ(sc.points().size(), 179u);
    // The late scan keeps its place in file order (second scan), restamped between its neighbours.
    EXPECT_NEAR(std::get<core::ScanFrame>(s[3].data).ranges[0], 1.5f, 1e-6);
    EXPECT_NEAR(s[3].timestamp, 0.5 * (100.05 + 100.2), 1e-6);
    const auto& od = std::get<core::OdometrySample>(s[5].data);
    EXPECT_NEAR(od.T_odom_robot.x(), 0.3, 1e-9);

    // Off: MRPT's convention, the 180 beams spread over the whole 180 deg (0.5 deg turned and
    // 0.56 % wider than the corrected logs' poses assume).
    io::CarmenParams mrpt_angles;
    mrpt_angles.flaser_carmen_angles = false;
    io::convertCarmen(dir / "r.log", dir / "m.rawlog", mrpt_angles);
    io::RawlogReader m(dir / "m.rawlog");
    std::optional<core::ScanFrame> first;
    while (auto x = m.next())
        if (const auto* f = std::get_if<core::ScanFrame>(&x->data); f && !first) first = *f;
    ASSERT_TRUE(first);
    EXPECT_NEAR(first->aperture, M_PI, 1e-6);
    EXPECT_NEAR(bearing(*first, 0), -90 * deg, 1e-6);
    EXPECT_NEAR(bearing(*first, 179), 90 * deg, 1e-6);
}

// fr079's ODOM poses move forward while tv < 0 (the robot reverses): the converter turns such
// increments backwards and re-integrates; without the option the poses are copied as read.
TEST(ConvertCarmen, ReversingOdometry_TurnedBackwardsByNegativeVelocity) {
    const auto dir = test::scratchDir("carmen_reverse");
    {
        std::ofstream f(dir / "r.log");
        f << "ODOM 0 0 0 0.5 0 0 100.0 h 0\n";
        f << "ODOM 0.5 0 0 0.5 0 0 101.0 h 0\n";      // forward 0.5 m
        f << "ODOM 0.8 0 0.1 -0.3 0 0 102.0 h 0\n";   // "forward" 0.3 m at tv < 0
        f << "ODOM 1.0 0 0.1 -0.02 0 0 103.0 h 0\n";  // too slow to count: kept
        f << flaser(103.5, 0, 0, 0, 0, 0, 0, 1.0f, 81.83f);
    }
    const auto odometry = [&](bool fix) {
        io::CarmenParams p;
        p.odometry_reverse_by_velocity = fix;
        const auto rep = io::convertCarmen(dir / "r.log", dir / "r.rawlog", p);
        EXPECT_EQ(rep.odometry_reversed, fix ? 1u : 0u);
        io::RawlogReader reader(dir / "r.rawlog");
        std::vector<mrpt::poses::CPose2D> out;
        while (auto x = reader.next())
            if (const auto* o = std::get_if<core::OdometrySample>(&x->data))
                out.push_back(o->T_odom_robot);
        return out;
    };
    const auto fixed = odometry(true);
    ASSERT_EQ(fixed.size(), 4u);
    EXPECT_NEAR(fixed[1].x(), 0.5, 1e-9);
    EXPECT_NEAR(fixed[2].x(), 0.2, 1e-9);    // 0.5 - 0.3: moved back
    EXPECT_NEAR(fixed[2].phi(), 0.1, 1e-9);  // the heading is kept
    // The next increment (0.2 m along heading 0.1) is applied from the corrected pose.
    EXPECT_NEAR(fixed[3].x(), 0.2 + 0.2, 1e-6);
    const auto raw = odometry(false);
    ASSERT_EQ(raw.size(), 4u);
    EXPECT_NEAR(raw[2].x(), 0.8, 1e-9);
}

// The real case: fr079 reverses for 6 s at t = 1513.5-1519.6 (tv = -0.5 m/s) while its ODOM
// poses move 3.1 m forward; the corrected poses go 3.2 m back.
TEST(ConvertCarmen, RealFr079_ReversingGoesBack) {
    COOPMAP_NEEDS_SHARED_DATA(real2d());
    const auto dir = test::scratchDir("carmen_fr079");
    const auto rep =
        io::convertCarmen(real2d() / "fr079.clf.bz2", dir / "f.rawlog", io::CarmenParams{});
    EXPECT_EQ(rep.odometry_reversed, 320u);
    io::RawlogReader reader(dir / "f.rawlog");
    std::optional<mrpt::poses::CPose2D> a, b;
    while (auto x = reader.next()) {
        const auto* o = std::get_if<core::OdometrySample>(&x->data);
        if (!o) continue;
        if (o->timestamp <= 1513.4) a = o->T_odom_robot;
        if (o->timestamp <= 1519.7) b = o->T_odom_robot;
    }
    ASSERT_TRUE(a && b);
    const auto moved = *b - *a;  // in the robot frame at the start
    EXPECT_LT(moved.x(), -2.5);
    EXPECT_GT(moved.x(), -3.5);
}

TEST(ConvertCarmen, CorrectedLog_PosesAreTruthNeverOdometry) {
    const auto dir = test::scratchDir("carmen_corr");
    {
        std::ofstream f(dir / "c.log");
        f << "ODOM 0 0 0 0 0 0 0.1 pippo 0.1\n";
        f << flaser(1.0, 1, 2, 0.5, 1, 2, 0.5, 1.0f, 50.0f) << "NEFF 15\n";
        f << flaser(2.0, 3, 4, -0.5, 3, 4, -0.5, 1.0f, 50.0f) << "NEFF 14\n";
    }
    const auto rep = io::convertCarmen(dir / "c.log", dir / "c.rawlog", io::CarmenParams{});
    EXPECT_TRUE(rep.info.corrected);
    EXPECT_NEAR(rep.no_return_range, 50.0, 1e-4);
    EXPECT_EQ(rep.odometry_written, 0u);
    EXPECT_EQ(rep.truth_poses, 2u);
    io::RawlogReader reader(dir / "c.rawlog");
    std::size_t n = 0;
    while (auto x = reader.next()) {
        EXPECT_TRUE(std::holds_alternative<core::ScanFrame>(x->data));
        ++n;
    }
    EXPECT_EQ(n, 2u);
    const auto gt = io::loadTum(dir / "c.gt.tum");
    ASSERT_EQ(gt.size(), 2u);
    EXPECT_NEAR(gt[1].pose.x(), 3, 1e-9);
    EXPECT_NEAR(gt[1].pose.yaw(), -0.5, 1e-9);
}

TEST(ConvertCarmen, MalformedLineNamesFileAndLine_NoOutput) {
    const auto dir = test::scratchDir("carmen_bad");
    std::ofstream(dir / "b.log") << "ODOM 0 0 0 0 0 0 1 h 1\nFLASER 180 1 2 3\n";
    try {
        (void)io::convertCarmen(dir / "b.log", dir / "b.rawlog", io::CarmenParams{});
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("b.log:2"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir / "b.rawlog"));
}

TEST(ConvertCarmen, TruncatedBzip2IsAnError) {
    COOPMAP_NEEDS_SHARED_DATA(real2d());
    const auto dir = test::scratchDir("carmen_trunc");
    std::ifstream in(real2d() / "aces.clf.bz2", std::ios::binary);
    std::string head(200000, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    std::ofstream(dir / "t.clf.bz2", std::ios::binary).write(head.data(), in.gcount());
    EXPECT_THROW((void)io::convertCarmen(dir / "t.clf.bz2", dir / "t.rawlog", io::CarmenParams{}),
                 std::runtime_error);
    EXPECT_FALSE(fs::exists(dir / "t.rawlog"));
}

TEST(ConvertCarmen, RealAcesCorrected) {
    COOPMAP_NEEDS_SHARED_DATA(real2d());
    const auto dir = test::scratchDir("carmen_aces");
    const auto rep =
        io::convertCarmen(real2d() / "aces-corrected.log.gz", dir / "a.rawlog", io::CarmenParams{});
    EXPECT_TRUE(rep.info.corrected);
    EXPECT_EQ(rep.scans_written, 440u);
    EXPECT_EQ(rep.odometry_written, 0u);
    EXPECT_EQ(rep.truth_poses, 440u);
    EXPECT_NEAR(rep.no_return_range, 50.0, 1e-4);
}

}  // namespace

namespace {
// Fuzz-style: truncated and corrupted CARMEN logs (plain and gzip) give an error naming the file,
// or a shorter conversion, never a crash or a partial output.
TEST(ConvertCarmen, FuzzedLogsNeverCrash) {
    const auto dir = coopmap::test::scratchDir("carmen_fuzz");
    std::string good;
    for (int k = 0; k < 20; ++k) {
        good += "ODOM 0.1 0.2 0.3 0 0 0 " + std::to_string(100 + k) + ".5 h 0\n";
        good += flaser(100.0 + k, 0, 0, 0, 0, 0, 0, 1.0f, 81.83f);
    }
    std::mt19937 rng(5);
    for (int trial = 0; trial < 40; ++trial) {
        std::string b = good;
        if (trial % 2 == 0) {
            b.resize(std::uniform_int_distribution<std::size_t>(0, b.size() - 1)(rng));
        } else {
            for (int k = 0; k < 5; ++k)
                b[std::uniform_int_distribution<std::size_t>(0, b.size() - 1)(rng)] =
                    "x-9. \n#e"[k % 9];
        }
        const bool gz = trial % 4 < 2;
        auto p = dir / "f";
        p += std::to_string(trial);
        p += gz ? ".log.gz" : ".log";
        if (gz) {
            gzFile f = gzopen(p.c_str(), "wb");
            gzwrite(f, b.data(), static_cast<unsigned>(b.size()));
            gzclose(f);
            if (trial % 8 == 0) {  // and cut the compressed stream
                std::string z;
                {
                    std::ifstream in(p, std::ios::binary);
                    z.assign(std::istreambuf_iterator<char>(in), {});
                }
                std::ofstream(p, std::ios::binary)
                    .write(z.data(), static_cast<std::streamsize>(z.size() / 2));
            }
        } else {
            std::ofstream(p, std::ios::binary)
                .write(b.data(), static_cast<std::streamsize>(b.size()));
        }
        auto out = dir / "o";
        out += std::to_string(trial);
        out += ".rawlog";
        try {
            (void)coopmap::io::convertCarmen(p, out, coopmap::io::CarmenParams{});
        } catch (const std::exception& e) {
            EXPECT_NE(std::string(e.what()).find(p.filename().string()), std::string::npos)
                << e.what();
            EXPECT_FALSE(fs::exists(out));
        }
    }
}
}  // namespace

namespace {
TEST(ConvertCarmen, TruncatedGzipIsAnError) {
    COOPMAP_NEEDS_SHARED_DATA(real2d());
    const auto dir = coopmap::test::scratchDir("carmen_trunc_gz");
    std::ifstream in(real2d() / "intel-corrected.log.gz", std::ios::binary);
    std::string head(100000, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    std::ofstream(dir / "t.log.gz", std::ios::binary).write(head.data(), in.gcount());
    try {
        (void)coopmap::io::convertCarmen(
            dir / "t.log.gz", dir / "t.rawlog", coopmap::io::CarmenParams{});
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("truncated gzip"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir / "t.rawlog"));
}
}  // namespace
