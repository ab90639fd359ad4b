// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/io/convert.h>
#include <coopmap/io/pcap.h>
#include <coopmap/io/rawlog.h>
#include <coopmap/io/velodyne_obs.h>
#include <coopmap/test/helpers.h>
#include <coopmap/test/shared_data.h>
#include <gtest/gtest.h>
#include <mrpt/obs/CObservationVelodyneScan.h>

#include <cmath>
#include <fstream>
#include <random>

namespace {
using namespace coopmap;
namespace fs = std::filesystem;

fs::path einride() { return test::sharedDataDir() / "vlp16/einride_indoor_static.pcap"; }

std::string readBytes(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), {}};
}

TEST(Vlp16TurnReader, RealCapture_12FullTurnsPlusPartials) {
    COOPMAP_NEEDS_SHARED_DATA(einride());
    io::Vlp16TurnReader reader(einride());
    std::vector<io::Vlp16Turn> turns;
    while (auto t = reader.next()) turns.push_back(std::move(*t));
    EXPECT_EQ(reader.packetsRead(), 1000u);
    ASSERT_EQ(turns.size(), 14u);
    EXPECT_FALSE(turns.front().complete);
    EXPECT_FALSE(turns.back().complete);  // the last turn is returned, not lost
    std::size_t packets = 0;
    for (std::size_t i = 0; i < turns.size(); ++i) {
        packets += turns[i].packets.size();
        if (i > 1 && i + 1 < turns.size()) {
            EXPECT_TRUE(turns[i].complete) << i;
            EXPECT_NEAR(turns[i].timestamp - turns[i - 1].timestamp, 0.1, 0.02) << i;
        }
        // Capture times (2020-09-13), not the wall clock.
        EXPECT_NEAR(turns[i].timestamp, 1600002666.8, 1.0);
        EXPECT_NEAR(turns[i].timestamp, turns[i].capture_time, 0.01);
    }
    EXPECT_EQ(packets, 1000u);
}

TEST(ConvertPcap, RealCapture_OursTwiceMrpt) {
    COOPMAP_NEEDS_SHARED_DATA(einride());
    const auto out = test::scratchDir("convert_pcap") / "e.rawlog";
    const auto rep = io::convertPcap(einride(), out, io::Vlp16Params{});
    ASSERT_EQ(rep.turns.size(), 14u);
    std::size_t full = 0, kept = 0, returns = 0;
    for (const auto& t : rep.turns)
        if (t.complete) {
            ++full;
            kept += t.ours.kept;
            returns += t.ours.returns;
        }
    ASSERT_EQ(full, 12u);
    EXPECT_EQ(returns, 12u * 28928u);  // 904 blocks x 32 a turn on average
    EXPECT_NEAR(static_cast<double>(kept) / 12.0, 15300, 300);

    // Read back: MRPT's decoder on the same observations gives less than half.
    io::RawlogReader reader(out);
    std::size_t n = 0, mrpt_points = 0, our_points = 0;
    while (auto obs = reader.nextObservation()) {
        auto v = std::dynamic_pointer_cast<mrpt::obs::CObservationVelodyneScan>(obs);
        ASSERT_TRUE(v);
        EXPECT_EQ(v->sensorLabel, "VLP16");
        if (n > 0 && n < 13) {
            v->generatePointCloud();  // MRPT 2.5.8 defaults (1 m minimum)
            mrpt_points += v->point_cloud.size();
            our_points +=
                io::toLidarFrame(
                    *v, io::Vlp16Params{}.calibration(), io::Vlp16Params{}.decodeOptions())
                    .points.size();
        }
        ++n;
    }
    EXPECT_EQ(n, 14u);
    EXPECT_EQ(our_points, kept);
    EXPECT_LT(mrpt_points, our_points / 2);
}

TEST(ConvertPcap, TruncatedCaptureNamesFileAndOffset_NoOutput) {
    COOPMAP_NEEDS_SHARED_DATA(einride());
    const auto dir = test::scratchDir("convert_pcap_trunc");
    const auto bytes = readBytes(einride());
    std::ofstream(dir / "t.pcap", std::ios::binary).write(bytes.data(), 24 + 5 * 1264 + 700);
    try {
        (void)io::convertPcap(dir / "t.pcap", dir / "t.rawlog", io::Vlp16Params{});
        FAIL() << "no error";
    } catch (const std::runtime_error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("t.pcap"), std::string::npos) << msg;
        EXPECT_NE(msg.find("byte " + std::to_string(24 + 5 * 1264)), std::string::npos) << msg;
    }
    EXPECT_FALSE(fs::exists(dir / "t.rawlog"));
    EXPECT_FALSE(fs::exists(dir / "t.rawlog.tmp"));
}

TEST(ConvertPcap, NoVlp16PacketsIsAnError) {
    COOPMAP_NEEDS_SHARED_DATA(einride());
    const auto dir = test::scratchDir("convert_pcap_none");
    auto bytes = readBytes(einride());
    // Change the UDP destination port of the first 3 records (Ethernet 14 + IP 20 + 2).
    bytes.resize(24 + 3 * 1264);
    for (int k = 0; k < 3; ++k) bytes[24 + k * 1264 + 16 + 36] = 0x01;
    std::ofstream(dir / "n.pcap", std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    EXPECT_THROW((void)io::convertPcap(dir / "n.pcap", dir / "n.rawlog", io::Vlp16Params{}),
                 std::runtime_error);
    EXPECT_FALSE(fs::exists(dir / "n.rawlog"));
}

TEST(PcapReader, NotAPcapIsAnError) {
    const auto dir = test::scratchDir("pcap_bad");
    std::ofstream(dir / "x.pcap") << "hello, this is not a capture file";
    EXPECT_THROW(io::PcapReader r(dir / "x.pcap"), std::runtime_error);
}

}  // namespace

namespace {
// Fuzz-style: truncated and bit-flipped captures give an error or fewer turns, never a crash.
TEST(Vlp16TurnReader, FuzzedCapturesNeverCrash) {
    COOPMAP_NEEDS_SHARED_DATA(einride());
    const auto dir = coopmap::test::scratchDir("pcap_fuzz");
    std::string good = readBytes(einride());
    good.resize(24 + 30 * 1264);
    std::mt19937 rng(11);
    std::size_t errors = 0;
    for (int trial = 0; trial < 60; ++trial) {
        std::string b = good;
        if (trial % 3 == 0) {
            b.resize(std::uniform_int_distribution<std::size_t>(0, b.size() - 1)(rng));
        } else {
            const int flips = trial % 3 == 1 ? 1 : 20;
            for (int k = 0; k < flips; ++k)
                b[std::uniform_int_distribution<std::size_t>(0, b.size() - 1)(rng)] ^=
                    static_cast<char>(1 << (k % 8));
        }
        auto p = dir / "f";
        p += std::to_string(trial);
        p += ".pcap";
        std::ofstream(p, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
        try {
            coopmap::io::Vlp16TurnReader r(p);
            while (auto t = r.next()) {
                const auto pts = coopmap::io::vlp16::decodePackets(
                    t->packets, coopmap::io::vlp16::Calibration::vlp16());
                for (const auto& q : pts) ASSERT_TRUE(std::isfinite(q.x) && std::isfinite(q.time));
            }
        } catch (const std::runtime_error& e) {
            ++errors;
            EXPECT_NE(std::string(e.what()).find(p.filename().string()), std::string::npos)
                << e.what();
        }
    }
    EXPECT_GT(errors, 10u);  // truncations are reported
}
}  // namespace
