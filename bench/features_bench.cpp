// SPDX-License-Identifier: BSD-3-Clause
// Extraction + fitting of one VLP-16-sized keyframe (paper Sec. III-B). Target: <= 1 ms.
#include <benchmark/benchmark.h>
#include <coopmap/features/keyframe_features.h>

#include <random>

#include "../libs/features/tests/synthetic_scene.h"

namespace {
using namespace coopmap::features;

/// The furnished office seen by a 16-ring LiDAR with `columns` azimuth steps (1800: 28,800
/// returns, a VLP-16 turn at 10 Hz), 1 cm range noise, slightly tilted.
coopmap::core::LidarFrame officeFrame(int columns) {
    std::mt19937 rng(1);
    return test::scan3D(
        test::officeScene(), {0.3, 0.2}, 0.4, 0.01, rng, 0.85, 0.02, -0.03, columns);
}

void BM_ExtractAndFit(benchmark::State& state) {
    const auto f = officeFrame(static_cast<int>(state.range(0)));
    const ExtractionParams ep;
    const FittingParams fp;
    for (auto _ : state) benchmark::DoNotOptimize(computeFeatures(f.points, ep, fp));
    state.counters["points"] = static_cast<double>(f.points.size());
}
BENCHMARK(BM_ExtractAndFit)->Arg(900)->Arg(1800)->Unit(benchmark::kMicrosecond);

void BM_Extract(benchmark::State& state) {
    const auto f = officeFrame(static_cast<int>(state.range(0)));
    const ExtractionParams ep;
    for (auto _ : state) benchmark::DoNotOptimize(extractClusters(f.points, ep));
}
BENCHMARK(BM_Extract)->Arg(1800)->Unit(benchmark::kMicrosecond);

void BM_GroundPlane(benchmark::State& state) {
    const auto f = officeFrame(static_cast<int>(state.range(0)));
    const ExtractionParams ep;
    for (auto _ : state) benchmark::DoNotOptimize(fitGroundPlane(f.points, ep));
}
BENCHMARK(BM_GroundPlane)->Arg(1800)->Unit(benchmark::kMicrosecond);

void BM_Fit(benchmark::State& state) {
    const auto f = officeFrame(static_cast<int>(state.range(0)));
    const auto ex = extractClusters(f.points, ExtractionParams{});
    const FittingParams fp;
    for (auto _ : state) benchmark::DoNotOptimize(fitFeatures(ex.clusters, fp));
    int n = 0;
    for (const auto& c : ex.clusters) n += static_cast<int>(c.points.size());
    state.counters["voxels_2d"] = n;
}
BENCHMARK(BM_Fit)->Arg(1800)->Unit(benchmark::kMicrosecond);

}  // namespace
