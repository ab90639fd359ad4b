// SPDX-License-Identifier: BSD-3-Clause
// 3D local map: feature extraction and a whole odometry + mapping step on simulated lab turns.
#include <benchmark/benchmark.h>
#include <coopmap/io/rawlog.h>
#include <coopmap/localmap/lidar_features.h>
#include <coopmap/localmap/local_map_3d.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <variant>

namespace {
using namespace coopmap;

/// The turns and the IMU of robot 1 in the lab, its whole run (simulated once into a temporary
/// folder).
struct Lab {
    std::vector<core::LidarFrame> frames;
    /// The samples to add before each frame: up to the first at or after its last firing, as
    /// `coopmap localmap` feeds the builder (the simulator writes a turn's samples after it).
    std::vector<std::vector<core::ImuSample>> imu;
};

const Lab& lab() {
    static const Lab data = [] {
        Lab d;
        const auto dir = std::filesystem::temp_directory_path() / "coopmap_localmap_bench_run";
        const auto rawlog = dir / "robot_1.rawlog";
        if (!std::filesystem::exists(rawlog)) {
            const std::string cmd = std::string(COOPMAP_BENCH_COOPMAP_EXE) +
                                    " simulate --scene lab --no-top-view --out " + dir.string() +
                                    " > /dev/null";
            if (std::system(cmd.c_str()) != 0) throw std::runtime_error("bench: cannot simulate");
        }
        io::RawlogReader reader(rawlog, io::RawlogReadOptions{});
        std::vector<core::ImuSample> all;
        while (auto s = reader.next()) {
            if (auto* i = std::get_if<core::ImuSample>(&s->data)) all.push_back(*i);
            if (auto* f = std::get_if<core::LidarFrame>(&s->data)) d.frames.push_back(*f);
        }
        std::size_t next = 0;
        for (const auto& f : d.frames) {
            const double end = f.timestamp + f.duration();
            auto& group = d.imu.emplace_back();
            while (next < all.size() && all[next].timestamp < end) group.push_back(all[next++]);
            if (next < all.size()) group.push_back(all[next++]);  // the first at or after it
        }
        return d;
    }();
    return data;
}

void BM_ExtractFeatures(benchmark::State& state) {
    const auto& f = lab().frames.at(50);
    for (auto _ : state)
        benchmark::DoNotOptimize(localmap::extractFeatures(f, localmap::OdometryParams{}));
}
BENCHMARK(BM_ExtractFeatures)->Unit(benchmark::kMillisecond);

/// Frames/s of the whole 3D path (features, deskew, two-step LM, scan-to-map refinement every
/// mapping_every-th frame), over the first 100 turns and over the whole run (501 turns, 57 m:
/// the map grows, and the refinement searches more of it).
void BM_LocalMap3D(benchmark::State& state) {
    const auto& d = lab();
    const auto n = static_cast<std::size_t>(state.range(0));
    for (auto _ : state) {
        localmap::MappingParams mapping;
        if (state.range(1) > 0) mapping.mapping_every = static_cast<int>(state.range(1));
        localmap::LocalMapBuilder3D b(localmap::OdometryParams{}, mapping);
        for (std::size_t i = 0; i < n && i < d.frames.size(); ++i) {
            for (const auto& s : d.imu[i]) b.addImu(s);
            benchmark::DoNotOptimize(b.addFrame(d.frames[i]));
        }
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                            static_cast<std::int64_t>(std::min(n, d.frames.size())));
}
// Args: turns, mapping_every (0 = the default).
BENCHMARK(BM_LocalMap3D)
    ->Args({100, 0})
    ->Args({100, 1})
    ->Args({100, 2})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LocalMap3D)
    ->Args({100000, 0})
    ->Args({100000, 1})
    ->Args({100000, 2})
    ->Iterations(2)
    ->Unit(benchmark::kMillisecond);

}  // namespace
