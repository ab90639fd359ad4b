// SPDX-License-Identifier: BSD-3-Clause
// Real-data check of the 2D path on the Radish corrected logs in shared/data/real2d (Radish
// repository, CC-BY; see shared/data/real2d/LICENSE.radish-CC-BY). A test-only FLASER reader:
// 180 beams over 180 deg from -90 deg; the maximum reading is "no return" (intel 81.83 m,
// fr079 81.91 m, aces 50 m).
#include <coopmap/features/keyframe_features.h>
#include <coopmap/test/helpers.h>
#include <coopmap/test/shared_data.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

namespace {
using namespace coopmap::features;

std::vector<coopmap::core::ScanFrame> readFlaser(const std::filesystem::path& gz,
                                                 double no_return) {
    std::vector<coopmap::core::ScanFrame> scans;
    const std::string cmd = "gzip -dc '" + gz.string() + "'";
    std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
    if (!p) return scans;
    std::string text;
    char buf[1 << 16];
    for (std::size_t n; (n = fread(buf, 1, sizeof buf, p.get())) > 0;) text.append(buf, n);
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("FLASER ", 0) != 0) continue;
        std::istringstream ls(line.substr(7));
        int n = 0;
        ls >> n;
        coopmap::core::ScanFrame s;
        s.angle_start = -M_PI / 2;
        s.aperture = M_PI;
        s.max_range = no_return;
        for (int i = 0; i < n; ++i) {
            float r = 0;
            ls >> r;
            s.ranges.push_back(r);
            s.valid.push_back(r > 0.01f && r < no_return - 0.01);
        }
        if (ls) scans.push_back(std::move(s));
    }
    return scans;
}

struct Log {
    const char* file;
    double no_return;
};
class RealRadish : public testing::TestWithParam<Log> {};

// Measured: features on 85-97 % of the keyframes (counts per type in doc/features.md).
TEST_P(RealRadish, FeaturesFoundOnMostKeyframes) {
    const auto [name, no_return] = GetParam();
    const auto file = coopmap::test::sharedDataDir() / "real2d" / name;
    COOPMAP_NEEDS_SHARED_DATA(file);
    const auto scans = readFlaser(file, no_return);
    ASSERT_GT(scans.size(), 400u);
    std::array<int, kNumFeatureTypes> total{};
    int keyframes = 0, with_features = 0;
    for (std::size_t i = 0; i < scans.size(); i += 10) {  // one keyframe in ten (Sec. III-B)
        const auto kf = computeFeatures(scans[i], ExtractionParams{}, FittingParams{});
        ++keyframes;
        with_features += !kf.features.empty();
        for (std::size_t k = 0; k < kNumFeatureTypes; ++k) total[k] += kf.G[k];
    }
    std::cout << name << ": " << keyframes << " keyframes, " << with_features
              << " with features; totals";
    for (std::size_t k = 0; k < kNumFeatureTypes; ++k)
        std::cout << " " << toString(static_cast<FeatureType>(k)) << "=" << total[k];
    std::cout << "\n";
    EXPECT_GE(with_features, (8 * keyframes) / 10);
    EXPECT_GT(total[0], keyframes / 2);  // walls
}
INSTANTIATE_TEST_SUITE_P(Logs,
                         RealRadish,
                         testing::Values(Log{"intel-corrected.log.gz", 81.83},
                                         Log{"aces-corrected.log.gz", 50.0},
                                         Log{"freiburg-079-corrected.log.gz", 81.91}),
                         [](const auto& info) {
                             std::string n = info.param.file;
                             return n.substr(0, n.find('-'));
                         });

}  // namespace
