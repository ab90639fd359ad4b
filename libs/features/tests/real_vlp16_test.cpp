// SPDX-License-Identifier: BSD-3-Clause
// Real-data check of extraction + fitting on the VLP-16 capture in shared/data/vlp16.
// The pcap is decoded here with a minimal test-only reader (the proper decoder is libs/io's).
#include <coopmap/features/keyframe_features.h>
#include <coopmap/test/helpers.h>
#include <coopmap/test/shared_data.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>

namespace {
using namespace coopmap::features;
using coopmap::core::LidarPoint;

/// VLP-16 packets of a libpcap file (Ethernet/IPv4/UDP, 1206-byte payloads) as full turns.
std::vector<std::vector<LidarPoint>> readVlp16Turns(const std::filesystem::path& file) {
    std::ifstream f(file, std::ios::binary);
    const std::vector<unsigned char> d((std::istreambuf_iterator<char>(f)), {});
    if (d.size() < 24) throw std::runtime_error(file.string() + ": not a pcap file");
    auto u16 = [&](std::size_t o) { return static_cast<unsigned>(d[o] | (d[o + 1] << 8)); };
    auto u32 = [&](std::size_t o) {
        return static_cast<std::uint32_t>(u16(o) | (u16(o + 2) << 16));
    };
    static constexpr int kElev[16] = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
    std::vector<std::vector<LidarPoint>> turns(1);
    double last_az = -1;
    for (std::size_t off = 24; off + 16 <= d.size();) {
        const std::size_t len = u32(off + 8);
        const std::size_t pl = off + 16 + 42;  // Ethernet 14 + IPv4 20 + UDP 8
        off += 16 + len;
        if (len != 1248 || off > d.size()) continue;
        for (int b = 0; b < 12; ++b) {
            const std::size_t blk = pl + 100 * static_cast<std::size_t>(b);
            if (u16(blk) != 0xEEFF) continue;
            const double az = u16(blk + 2) / 100.0;
            double next = b < 11 ? u16(blk + 102) / 100.0 : az + 0.4;
            if (next < az) next += 360;
            for (int c = 0; c < 32; ++c) {
                const double a = az + (c < 16 ? 0 : 0.5 * (next - az));
                const double a_wrapped = std::fmod(a, 360.0);
                if (c == 0 && last_az >= 0 && a_wrapped < last_az) turns.emplace_back();
                if (c == 0) last_az = a_wrapped;
                const std::size_t ch = blk + 4 + 3 * static_cast<std::size_t>(c);
                const double r = u16(ch) * 0.002;
                if (r <= 0) continue;
                const int laser = c % 16;
                const double el = kElev[laser] * M_PI / 180, al = a * M_PI / 180;
                LidarPoint q;
                // Azimuth is clockwise from the sensor's y axis; x forward, counter-clockwise.
                q.x = static_cast<float>(r * std::cos(el) * std::sin(al));
                q.y = static_cast<float>(r * std::cos(el) * std::cos(al));
                q.z = static_cast<float>(r * std::sin(el));
                q.intensity = d[ch + 2];
                q.ring = static_cast<std::uint16_t>((kElev[laser] + 15) / 2);
                turns.back().push_back(q);
            }
        }
    }
    // The first and last turns are partial.
    if (turns.size() >= 2) {
        turns.erase(turns.begin());
        turns.pop_back();
    }
    return turns;
}

// Measured on the 12 full turns (see doc/features.md): the floor is nearly invisible (lasers
// -15 and -13 deg return nothing), so the z-correction falls back in every turn; the 3 m wall
// 2.25 m from the sensor is l_w in all 12 turns; G = [1 0 0 0 0 0] in 11 turns (turn 8 adds an
// a_c), so consecutive G differ by at most one feature. (With min_voxel_returns = 1, the paper's
// plain voxel grid: the wall is l_w in 11 of 12 turns, 7 of 11 pairs within one feature.)
TEST(RealVlp16, WallsAreLinesAndGIsStableTurnToTurn) {
    const auto file = coopmap::test::sharedDataDir() / "vlp16" / "einride_indoor_static.pcap";
    COOPMAP_NEEDS_SHARED_DATA(file);
    const auto turns = readVlp16Turns(file);
    ASSERT_GE(turns.size(), 10u);
    std::vector<std::array<int, kNumFeatureTypes>> Gs;
    int wall_turns = 0;
    for (std::size_t t = 0; t < turns.size(); ++t) {
        EXPECT_GT(turns[t].size(), 14000u) << "turn " << t;
        const auto kf = computeFeatures(turns[t], ExtractionParams{}, FittingParams{});
        EXPECT_EQ(kf.ground_status, GroundStatus::NoCorrection) << "turn " << t;
        Gs.push_back(kf.G);
        bool wall = false;
        for (const auto& f : kf.features) {
            wall = wall || (f.type == FeatureType::l_w && f.length() > 2.5 &&
                            std::abs(f.sensor.vertices[0].norm() - 2.25) < 0.3);
        }
        wall_turns += wall;
        std::cout << "turn " << t << ": " << turns[t].size() << " points, ground "
                  << toString(kf.ground_status) << ", " << kf.counts.voxels_2d << " 2D voxels, "
                  << kf.counts.clusters_found << " clusters, G =";
        for (int g : kf.G) std::cout << " " << g;
        std::cout << ", noise clusters " << kf.noise_clusters << "\n";
    }
    EXPECT_EQ(wall_turns, static_cast<int>(turns.size()));
    int stable = 0;
    for (std::size_t t = 1; t < Gs.size(); ++t) {
        int l1 = 0;
        for (std::size_t k = 0; k < kNumFeatureTypes; ++k) l1 += std::abs(Gs[t][k] - Gs[t - 1][k]);
        EXPECT_LE(l1, 1) << "turns " << t - 1 << " and " << t;
        stable += l1 <= 1;
    }
    std::cout << "consecutive turns with G within one feature: " << stable << " of "
              << Gs.size() - 1 << "\n";
}

}  // namespace
