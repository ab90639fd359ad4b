// SPDX-License-Identifier: BSD-3-Clause
// Simulator speed: LiDAR turns per second (target: >= 20 turns/s on one core), rays, packets.
#include <benchmark/benchmark.h>
#include <coopmap/sim/geometry.h>
#include <coopmap/sim/imu.h>
#include <coopmap/sim/lidar.h>
#include <coopmap/sim/motion.h>
#include <coopmap/sim/truth.h>
#include <coopmap/sim/vlp16_packets.h>

#include <random>

namespace {
using namespace coopmap::sim;

struct Lab {
    Scene scene = findScene("lab");
    SceneGeometry geometry{scene};
    RobotMotion motion{scene.robots[0], MotionParams{}, 0.0, 1};
    Vlp16Simulator lidar{geometry, LidarModelParams{}};
    Eigen::Isometry3d T_rs = [] {
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.translation().z() = 0.85;
        return T;
    }();
};

Lab& lab() {
    static Lab l;
    return l;
}

/// One full VLP-16 turn (28,800 rays) along robot 1's run in the lab (corridor, then lobby).
void BM_SimulateTurn(benchmark::State& state) {
    Lab& l = lab();
    std::mt19937_64 rng(1);
    const int turns = static_cast<int>(l.motion.duration() * 10) - 1;
    int i = 0;
    for (auto _ : state) {
        auto turn = l.lidar.simulateTurn(l.motion, l.T_rs, (i++ % turns) * 0.1, 0.0, rng);
        benchmark::DoNotOptimize(turn);
    }
    state.SetItemsProcessed(state.iterations());  // items/s = turns/s
}
BENCHMARK(BM_SimulateTurn)->Unit(benchmark::kMillisecond);

/// A whole recorded turn as `coopmap simulate` makes it: cast, encode to packets, truth every 10th.
void BM_SimulateAndEncodeTurn(benchmark::State& state) {
    Lab& l = lab();
    std::mt19937_64 rng(1);
    const int turns = static_cast<int>(l.motion.duration() * 10) - 1;
    int i = 0;
    for (auto _ : state) {
        const double t = (i % turns) * 0.1;
        auto turn = l.lidar.simulateTurn(l.motion, l.T_rs, t, 0.0, rng);
        auto obs = encodeVlp16Turn(turn,
                                   "VLP16",
                                   mrpt::poses::CPose3D(0, 0, 0.85, 0, 0, 0),
                                   10.0,
                                   0.4,
                                   100,
                                   LidarModelParams{}.vertical_offsets);
        benchmark::DoNotOptimize(obs);
        if (i % 10 == 0) {
            auto vis = visibleStructures(
                turn, l.geometry, l.motion.isoWorldRobot(t) * l.T_rs, TruthParams{});
            benchmark::DoNotOptimize(vis);
        }
        ++i;
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SimulateAndEncodeTurn)->Unit(benchmark::kMillisecond);

/// Single rays from the lobby centre in every direction.
void BM_CastRay(benchmark::State& state) {
    Lab& l = lab();
    const Eigen::Vector3d o(43, 2, 0.85);
    int i = 0;
    for (auto _ : state) {
        const double a = (i % 3600) * M_PI / 1800, e = ((i / 3600) % 16 - 7.5) * 2 * M_PI / 180;
        auto h = l.geometry.castRay(
            o,
            Eigen::Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)),
            100);
        benchmark::DoNotOptimize(h);
        ++i;
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CastRay);

/// The IMU over robot 1's whole run (~50 s at 200 Hz).
void BM_SimulateImuRun(benchmark::State& state) {
    Lab& l = lab();
    for (auto _ : state) {
        std::mt19937_64 rng(1);
        auto imu = simulateImu(
            l.motion, mrpt::poses::CPose3D(0, 0, 0.85, 0, 0, 0), ImuModelParams{}, 0.0, rng);
        benchmark::DoNotOptimize(imu);
    }
}
BENCHMARK(BM_SimulateImuRun)->Unit(benchmark::kMillisecond);

}  // namespace
