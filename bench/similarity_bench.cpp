// SPDX-License-Identifier: BSD-3-Clause
// Speed of the similarity funnel (issue 7 targets, one core): the three stages together under
// 0.1 s for 5504 pairs (the paper: 6.8 s); attribute + topology for 10^6 pairs under 1 s.
#include <benchmark/benchmark.h>
#include <coopmap/similarity/match.h>

#include <random>

namespace {
using namespace coopmap::similarity;

/// Keyframes of an indoor-like place: a few wall segments (2D points every 0.15 m, as after the
/// paper's voxel grid), G counts and a distribution grid drawn from a small vocabulary so that
/// the funnel has real work to do.
std::vector<KeyframeDescriptor> keyframes(int n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> count(0, 4), value(0, 6), coin(0, 2);
    std::uniform_real_distribution<double> u(-8, 8);
    std::vector<KeyframeDescriptor> out(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
        auto& d = out[static_cast<std::size_t>(k)];
        d.keyframe = k;
        for (auto& g : d.G) g = count(rng) * (coin(rng) > 0);
        d.G[0] += 2;
        d.relation_kinds = coin(rng) ? 0b011u : 0b111u;
        for (int c = 0; c < kGridCells; ++c) {
            const int v = coin(rng) == 0 ? value(rng) : 0;
            d.grid.masks[static_cast<std::size_t>(v)] |= 1u << c;
        }
        d.grid.main_cell = 12;
        for (int w = 0; w < 6; ++w) {
            const Eigen::Vector2d a(u(rng), u(rng)), b(u(rng), u(rng));
            const int m = static_cast<int>((b - a).norm() / 0.15);
            for (int i = 0; i <= m; ++i)
                d.points.push_back(a + (b - a) * (i / std::max(1.0, double(m))));
        }
        d.T_canon_sensor = mrpt::poses::CPose2D(5, 5, 0);
    }
    return out;
}

void BM_MatchFunnel(benchmark::State& state) {
    const auto a = keyframes(static_cast<int>(state.range(0)), 1);
    const auto b = keyframes(static_cast<int>(state.range(1)), 2);
    const MatchParams p;
    for (auto _ : state) benchmark::DoNotOptimize(matchKeyframes(a, b, p));
    state.counters["pairs"] = static_cast<double>(a.size() * b.size());
}
// 86 x 64 = 5504 pairs (the paper's scenario-sized problem), and 1000 x 1000 = 10^6 pairs.
BENCHMARK(BM_MatchFunnel)->Args({86, 64})->Args({1000, 1000})->Unit(benchmark::kMillisecond);

void BM_AttributeMatrix(benchmark::State& state) {
    const auto a = keyframes(1000, 1), b = keyframes(1000, 2);
    for (auto _ : state) benchmark::DoNotOptimize(attributeMatrix(a, b, AttributeParams{}));
}
BENCHMARK(BM_AttributeMatrix)->Unit(benchmark::kMillisecond);

void BM_DistributionSimilarity(benchmark::State& state) {
    const auto a = keyframes(64, 1), b = keyframes(64, 2);
    std::vector<RotatedGrids> rb;
    for (const auto& d : b) rb.push_back(rotations(d.grid));
    const TopologyParams p;
    for (auto _ : state)
        for (const auto& x : a)
            for (const auto& y : rb) benchmark::DoNotOptimize(distributionSimilarity(x.grid, y, p));
    state.SetItemsProcessed(state.iterations() * 64 * 64);
}
BENCHMARK(BM_DistributionSimilarity);

}  // namespace
