// SPDX-License-Identifier: BSD-3-Clause
// Speed of the similarity funnel (issue 7 targets, one core): the three stages together under
// 0.1 s for 5504 pairs (the paper: 6.8 s); attribute + topology for 10^6 pairs under 1 s.
#include <benchmark/benchmark.h>
#include <coopmap/apps/match_job.h>
#include <coopmap/apps/merge_job.h>
#include <coopmap/similarity/match.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <stdexcept>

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
// These keyframes have no poses: the submap check and the free-space verification do not run.
BENCHMARK(BM_MatchFunnel)->Args({86, 64})->Args({1000, 1000})->Unit(benchmark::kMillisecond);

/// Real keyframes: the two robots of a simulated scene, with their local-map poses and
/// verification clouds, so that the ICP stage runs in full (keyframe and submap ICP, free-space
/// verification) and is widened as in `coopmap match`. Teaching: 5588 pairs, the scenario
/// size, the paper's ten hold the overlap. Parking: 1406 pairs, the garage's repeated bays can
/// keep the true pairs just out of the ten (widened to 20 with the features before feat7's arc
/// rules; the ten hold them since). The local maps:
/// COOPMAP_BENCH_LOCALMAPS (teaching) or COOPMAP_BENCH_LOCALMAPS_PARKING = "A.localmap:B.localmap"
/// if set, else simulated and built once into a temporary folder (about a minute the first time).
struct RealKeyframes {
    std::vector<KeyframeDescriptor> a, b;
};

RealKeyframes loadRealKeyframes(const std::string& scene, const char* env_name) {
    namespace fs = std::filesystem;
    fs::path la, lb;
    if (const char* env = std::getenv(env_name)) {
        const std::string s(env);
        const auto colon = s.find(':');
        if (colon == std::string::npos)
            throw std::runtime_error(std::string(env_name) + ": expected A.localmap:B.localmap");
        la = s.substr(0, colon);
        lb = s.substr(colon + 1);
    } else {
        const auto dir = fs::temp_directory_path() / (scene == "teaching"
                                                          ? std::string("coopmap_similarity_bench")
                                                          : "coopmap_similarity_bench_" + scene);
        la = dir / "lm_1";
        lb = dir / "lm_2";
        const std::string exe = COOPMAP_BENCH_COOPMAP_EXE;
        const auto run = [](const std::string& cmd) {
            if (std::system((cmd + " > /dev/null").c_str()) != 0)
                throw std::runtime_error("bench: failed: " + cmd);
        };
        if (!fs::exists(dir / "robot_2.rawlog"))
            run(exe + " simulate --scene " + scene + " --no-top-view --out " + dir.string());
        for (const auto& [rawlog, lm] :
             {std::pair{dir / "robot_1.rawlog", la}, std::pair{dir / "robot_2.rawlog", lb}})
            if (!fs::exists(lm / "keyframes.simplemap"))
                run(exe + " localmap " + rawlog.string() + " -o " + lm.string());
    }
    const coopmap::apps::AllParams params;
    return RealKeyframes{coopmap::apps::loadKeyframeDescriptors(la, params),
                         coopmap::apps::loadKeyframeDescriptors(lb, params)};
}

const RealKeyframes& realKeyframes(int scene) {
    static const RealKeyframes teaching = loadRealKeyframes("teaching", "COOPMAP_BENCH_LOCALMAPS");
    if (scene == 0) return teaching;
    static const RealKeyframes parking =
        loadRealKeyframes("parking", "COOPMAP_BENCH_LOCALMAPS_PARKING");
    return parking;
}

/// Arg 0: teaching, 1: parking.
void BM_MatchFunnelRealKeyframes(benchmark::State& state) {
    const auto& d = realKeyframes(static_cast<int>(state.range(0)));
    const coopmap::apps::AllParams params;
    double attribute = 0, topology = 0, icp = 0, widened_to = 0;
    for (auto _ : state) {
        // As coopmap match runs it: the funnel, widened until the pair merges (the merge's
        // time is not in the stages' timings).
        const auto m = coopmap::apps::matchAndMerge(d.a, d.b, params, false);
        const auto& r = m.match;
        attribute += r.timing.attribute;
        topology += r.timing.topology;
        icp += r.timing.icp;
        widened_to = r.widened_to;
        benchmark::DoNotOptimize(r);
    }
    const auto n = static_cast<double>(state.iterations());
    state.counters["pairs"] = static_cast<double>(d.a.size() * d.b.size());
    state.counters["attribute_ms"] = 1e3 * attribute / n;
    state.counters["topology_ms"] = 1e3 * topology / n;
    state.counters["icp_ms"] = 1e3 * icp / n;
    state.counters["widened_to"] = widened_to;
}
BENCHMARK(BM_MatchFunnelRealKeyframes)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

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
