// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/io/pcap.h>
#include <coopmap/io/velodyne_obs.h>
#include <coopmap/io/vlp16.h>
#include <coopmap/test/helpers.h>
#include <coopmap/test/shared_data.h>
#include <gtest/gtest.h>
#include <mrpt/obs/CObservationVelodyneScan.h>

#include <cmath>
#include <random>

namespace {
using namespace coopmap::io;
using namespace coopmap::io::vlp16;
constexpr double kDeg = M_PI / 180.0;

/// A packet written byte by byte: block b at azimuth (az0 + 40 b) x 0.01 deg, return (f, c) with
/// distance counts 500 + 7 b + 16 f + c and reflectivity 10 b + c.
Packet handBuiltPacket(int az0, std::uint32_t gps_us, std::uint8_t mode = 0x37) {
    Packet p{};
    for (int b = 0; b < kBlocks; ++b) {
        const int at = b * 100;
        p[at] = 0xFF;
        p[at + 1] = 0xEE;
        const int az = (az0 + 40 * b) % 36000;
        p[at + 2] = static_cast<std::uint8_t>(az & 0xFF);
        p[at + 3] = static_cast<std::uint8_t>(az >> 8);
        for (int f = 0; f < 2; ++f)
            for (int c = 0; c < 16; ++c) {
                const int r = at + 4 + (f * 16 + c) * 3;
                const int d = 500 + 7 * b + 16 * f + c;
                p[r] = static_cast<std::uint8_t>(d & 0xFF);
                p[r + 1] = static_cast<std::uint8_t>(d >> 8);
                p[r + 2] = static_cast<std::uint8_t>(10 * b + c);
            }
    }
    for (int i = 0; i < 4; ++i) p[1200 + i] = static_cast<std::uint8_t>(gps_us >> (8 * i));
    p[1204] = mode;
    p[1205] = 0x22;
    return p;
}

TEST(Vlp16Decode, ExactPoints_HandBuiltPacket) {
    const Packet p = handBuiltPacket(35800, 123456);  // the wrap falls inside the packet
    DecodeStats st;
    const auto pts = decodePackets(std::span(&p, 1), Calibration::vlp16Nominal(), {}, &st);
    ASSERT_EQ(pts.size(), 384u);
    EXPECT_EQ(st.returns, 384u);
    EXPECT_EQ(st.nonzero, 384u);
    std::size_t i = 0;
    for (int b = 0; b < kBlocks; ++b)
        for (int f = 0; f < 2; ++f)
            for (int c = 0; c < 16; ++c, ++i) {
                const double r = (500 + 7 * b + 16 * f + c) * 0.002;
                const double el = (c % 2 == 0 ? -15 + c : c) * kDeg;
                const double t_fire = c * 2.304e-6 + f * 55.296e-6;
                const double az = ((35800 + 40 * b) + 40 * t_fire / 110.592e-6) * 0.01 * kDeg;
                const auto& q = pts[i];
                EXPECT_NEAR(q.x, r * std::cos(el) * std::cos(az), 1e-5)
                    << b << ' ' << f << ' ' << c;
                EXPECT_NEAR(q.y, -r * std::cos(el) * std::sin(az), 1e-5);
                EXPECT_NEAR(q.z, r * std::sin(el), 1e-5);
                EXPECT_EQ(q.intensity, 10 * b + c);
                EXPECT_EQ(q.ring, c % 2 == 0 ? c / 2 : 8 + c / 2);
                EXPECT_NEAR(q.time, (2 * b + f) * 55.296e-6 + c * 2.304e-6, 1e-9);
            }
    // Block 0, firing 0, channel 0 by hand: 1.0 m at -15 deg elevation, azimuth 358 deg.
    EXPECT_NEAR(pts[0].x, std::cos(15 * kDeg) * std::cos(358 * kDeg), 1e-6);
    EXPECT_NEAR(pts[0].y, -std::cos(15 * kDeg) * std::sin(358 * kDeg), 1e-6);
    EXPECT_NEAR(pts[0].z, -std::sin(15 * kDeg), 1e-6);
}

// The decoder rotates cos / sin of the block's azimuth by the return's delta (kept per block
// rotation) instead of taking sincos of each return's angle: the points must be the direct
// angle's to float rounding, with uneven block rotations and per-channel azimuth offsets.
TEST(Vlp16Decode, RotatedAzimuthMatchesTheDirectAngle) {
    Packet p = handBuiltPacket(0, 0);
    constexpr std::array<int, kBlocks> kAz = {
        35950, 35989, 29, 70, 108, 150, 190, 229, 271, 310, 352, 390};  // rotations of 38-42 units
    for (int b = 0; b < kBlocks; ++b) {
        p[b * 100 + 2] = static_cast<std::uint8_t>(kAz[b] & 0xFF);
        p[b * 100 + 3] = static_cast<std::uint8_t>(kAz[b] >> 8);
        for (int k = 0; k < 32; ++k) {  // ranges up to 100 m
            const int d = 1000 + 1517 * ((7 * b + k) % 33);
            p[b * 100 + 4 + k * 3] = static_cast<std::uint8_t>(d & 0xFF);
            p[b * 100 + 5 + k * 3] = static_cast<std::uint8_t>(d >> 8);
        }
    }
    Calibration cal = Calibration::vlp16Nominal();
    for (int c = 0; c < kChannels; ++c) cal.azimuth_offset[c] = (0.1 * c - 0.7) * kDeg;
    const auto pts = decodePackets(std::span(&p, 1), cal);
    ASSERT_EQ(pts.size(), 384u);
    std::size_t i = 0;
    for (int b = 0; b < kBlocks; ++b) {
        const int next = b + 1 < kBlocks ? kAz[b + 1] : kAz[b] + (kAz[b] - kAz[b - 1]);
        const double gap = (next - kAz[b] + 36000) % 36000;
        for (int f = 0; f < 2; ++f)
            for (int c = 0; c < 16; ++c, ++i) {
                const int k = f * 16 + c;
                const double r = (1000 + 1517 * ((7 * b + k) % 33)) * 0.002;
                const double el = (c % 2 == 0 ? -15 + c : c) * kDeg;
                const double t_fire = c * 2.304e-6 + f * 55.296e-6;
                const double az =
                    (kAz[b] + gap * t_fire / 110.592e-6) * 0.01 * kDeg - cal.azimuth_offset[c];
                const double tol = 1.2e-7 * r;  // a float's rounding of a coordinate <= r
                EXPECT_NEAR(pts[i].x, r * std::cos(el) * std::cos(az), tol) << b << ' ' << k;
                EXPECT_NEAR(pts[i].y, -r * std::cos(el) * std::sin(az), tol) << b << ' ' << k;
            }
    }
}

TEST(Vlp16Decode, VerticalOffsetsOfTheManualCalibration) {
    const Packet p = handBuiltPacket(0, 0);
    const auto nominal = decodePackets(std::span(&p, 1), Calibration::vlp16Nominal());
    const auto manual = decodePackets(std::span(&p, 1), Calibration::vlp16());
    ASSERT_EQ(nominal.size(), manual.size());
    EXPECT_NEAR(manual[0].z - nominal[0].z, 0.0112, 1e-6);     // channel 0, -15 deg
    EXPECT_NEAR(manual[15].z - nominal[15].z, -0.0112, 1e-6);  // channel 15, +15 deg
    EXPECT_NEAR(manual[1].z - nominal[1].z, -0.0007, 1e-6);    // channel 1, +1 deg
    EXPECT_FLOAT_EQ(manual[3].x, nominal[3].x);
}

TEST(Vlp16Decode, RangeFilterAndEmptyReturns) {
    Packet p = handBuiltPacket(0, 0);
    p[4] = p[5] = 0;  // block 0, channel 0: no return
    DecodeStats st;
    const auto pts =
        decodePackets(std::span(&p, 1), Calibration::vlp16Nominal(), {.min_range = 1.05}, &st);
    EXPECT_EQ(st.returns, 384u);
    EXPECT_EQ(st.nonzero, 383u);
    std::size_t expected = 0;
    for (int b = 0; b < kBlocks; ++b)
        for (int f = 0; f < 2; ++f)
            for (int c = 0; c < 16; ++c)
                expected += (b + f + c > 0 && (500 + 7 * b + 16 * f + c) * 0.002 >= 1.05);
    for (const auto& q : pts) EXPECT_GE(std::hypot(q.x, q.y, q.z), 1.05 - 1e-6);
    EXPECT_EQ(pts.size(), expected);
    EXPECT_LT(expected, 383u);
    EXPECT_EQ(pts.size(), st.kept);
}

TEST(Vlp16Decode, DualReturnModeSelectsBlocks) {
    Packet p = handBuiltPacket(0, 0, 0x39);
    // Dual: blocks 2k (last) and 2k+1 (strongest) share an azimuth.
    for (int b = 1; b < kBlocks; b += 2) {
        const int az = 80 * (b / 2);
        for (int bb : {b - 1, b}) {
            p[bb * 100 + 2] = static_cast<std::uint8_t>(az & 0xFF);
            p[bb * 100 + 3] = static_cast<std::uint8_t>(az >> 8);
        }
    }
    // Make one return identical in both blocks: it must be kept once.
    for (int k = 0; k < 3; ++k) p[100 + 4 + k] = p[4 + k];
    const auto both = decodePackets(std::span(&p, 1), Calibration::vlp16());
    const auto last =
        decodePackets(std::span(&p, 1), Calibration::vlp16(), {.keep_strongest = false});
    const auto strong = decodePackets(std::span(&p, 1), Calibration::vlp16(), {.keep_last = false});
    EXPECT_EQ(last.size(), 192u);
    EXPECT_EQ(strong.size(), 192u);
    EXPECT_EQ(both.size(), 383u);
    // Both blocks of a pair fired at the same time.
    EXPECT_FLOAT_EQ(last[32].time, strong[32].time);
    EXPECT_NEAR(last[32].time, 2 * 55.296e-6, 1e-9);
}

TEST(Vlp16Decode, TimesAcrossPacketsAndHourWrap) {
    const std::array<Packet, 2> ps = {handBuiltPacket(0, 3599999000u), handBuiltPacket(480, 100)};
    const auto pts = decodePackets(ps, Calibration::vlp16());
    ASSERT_EQ(pts.size(), 768u);
    EXPECT_NEAR(pts[384].time, 1100e-6, 1e-9);
    EXPECT_NEAR(resolveTopOfHour(100, 1700000000.0), 1699999200.0001, 1e-6);
    EXPECT_NEAR(resolveTopOfHour(3599000000u, 1700000001.0), 1699999200.0 + 3599.0 - 3600.0, 1e-6);
}

TEST(Vlp16Decode, CorruptPacketThrows) {
    Packet p = handBuiltPacket(0, 0);
    p[500] = 0x12;  // block 5 flag
    EXPECT_THROW((void)decodePackets(std::span(&p, 1), Calibration::vlp16()),
                 std::invalid_argument);
    p = handBuiltPacket(0, 0);
    p[1205] = 0x21;  // HDL-32E
    EXPECT_THROW((void)packetInfo(p), std::invalid_argument);
    p = handBuiltPacket(0, 0, 0x40);
    EXPECT_THROW((void)packetInfo(p), std::invalid_argument);
}

std::vector<Packet> realPackets(std::size_t n) {
    Vlp16TurnReader reader(coopmap::test::sharedDataDir() / "vlp16/einride_indoor_static.pcap");
    std::vector<Packet> out;
    while (out.size() < n) {
        auto t = reader.next();
        if (!t) break;
        for (const auto& p : t->packets)
            if (out.size() < n) out.push_back(p);
    }
    return out;
}

// MRPT 2.5.8 decodes only the first firing of each block; our first-firing points must equal
// its points, and decoding both firings must give about twice as many.
TEST(Vlp16Decode, MrptDropsSecondFiring_RealPacket) {
    COOPMAP_NEEDS_SHARED_DATA(coopmap::test::sharedDataDir() / "vlp16/einride_indoor_static.pcap");
    const auto packets = realPackets(4);
    ASSERT_EQ(packets.size(), 4u);
    auto obs = makeVelodyneScan(packets, 1.6e9, "VLP16");
    mrpt::obs::CObservationVelodyneScan::TGeneratePointCloudParameters gp;
    gp.minDistance = 0.0f;
    obs->generatePointCloud(gp);
    const auto& pc = obs->point_cloud;
    const auto first =
        decodePackets(packets, fromMrpt(obs->calibration), {.first_firing_only = true});
    const auto all = decodePackets(packets, fromMrpt(obs->calibration));
    ASSERT_EQ(first.size(), pc.size());
    ASSERT_GT(pc.size(), 300u);
    double worst = 0;
    for (std::size_t i = 0; i < pc.size(); ++i) {
        const double d =
            std::hypot(first[i].x - pc.x[i], first[i].y - pc.y[i], first[i].z - pc.z[i]);
        worst = std::max(worst, d);
    }
    EXPECT_LT(worst, 1e-3);
    EXPECT_GT(all.size(), 1.8 * static_cast<double>(pc.size()));
    EXPECT_LT(all.size(), 2.2 * static_cast<double>(pc.size()));
}

TEST(Vlp16Encode, RoundTripWithin2mm) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> range(0.5f, 60.0f);
    std::vector<Firing> firings(60);  // 2.5 packets: the last one is padded
    const double az_step = 0.2 * kDeg;
    for (std::size_t i = 0; i < firings.size(); ++i) {
        firings[i].time = 1700000000.0 + static_cast<double>(i) * kFiringTime;
        firings[i].azimuth = 359 * kDeg + static_cast<double>(i) * az_step;  // crosses the wrap
        for (int c = 0; c < kChannels; ++c) {
            firings[i].range[c] = (i + c) % 9 == 0 ? 0.0f : range(rng);
            firings[i].intensity[c] = static_cast<std::uint8_t>(i + c);
        }
    }
    const auto packets = encodePackets(firings);
    ASSERT_EQ(packets.size(), 3u);
    const auto cal = Calibration::vlp16();
    const auto pts = decodePackets(packets, cal);
    const auto rings = cal.rings();
    std::size_t k = 0;
    for (std::size_t i = 0; i < firings.size(); ++i)
        for (int c = 0; c < kChannels; ++c) {
            const double r = firings[i].range[c];
            if (r == 0) continue;
            ASSERT_LT(k, pts.size());
            const auto& q = pts[k++];
            const double a = firings[i].azimuth + az_step * c * kChannelTime / kFiringTime;
            const double xy = r * std::cos(cal.elevation[c]);
            const double err =
                std::hypot(q.x - xy * std::cos(a),
                           q.y + xy * std::sin(a),
                           q.z - r * std::sin(cal.elevation[c]) - cal.vertical_offset[c]);
            EXPECT_LT(err, 2e-3) << i << ' ' << c;
            EXPECT_EQ(q.ring, rings[c]);
            EXPECT_EQ(q.intensity, firings[i].intensity[c]);
            EXPECT_NEAR(q.time, static_cast<double>(i) * kFiringTime + c * kChannelTime, 2e-6);
        }
    EXPECT_EQ(k, pts.size());
    EXPECT_EQ(packetInfo(packets[0]).gps_us,
              static_cast<std::uint32_t>(std::lround(std::fmod(1700000000.0, 3600.0) * 1e6)));
}

}  // namespace
