// SPDX-License-Identifier: BSD-3-Clause
// Decode throughput of the io paths, in VLP-16 turns per second (counter "turns/s"):
// our decoder on one turn, MRPT 2.5.8's on the same turn (first firings only), the pcap path
// (read + split + decode) and the rawlog path (read + deserialise + decode).
// Data: ../shared/data/vlp16/einride_indoor_static.pcap (or $COOPMAP_SHARED_DATA/vlp16/...).
#include <benchmark/benchmark.h>
#include <coopmap/io/convert.h>
#include <coopmap/io/pcap.h>
#include <coopmap/io/rawlog.h>
#include <coopmap/io/velodyne_obs.h>

#include <cstdlib>
#include <filesystem>

namespace {
namespace fs = std::filesystem;
using namespace coopmap;

fs::path pcapPath() {
    if (const char* e = std::getenv("COOPMAP_SHARED_DATA"))
        return fs::path(e) / "vlp16/einride_indoor_static.pcap";
    return fs::path(__FILE__).parent_path().parent_path().parent_path() /
           "shared/data/vlp16/einride_indoor_static.pcap";
}

std::vector<io::vlp16::Packet> oneFullTurn() {
    io::Vlp16TurnReader r(pcapPath());
    while (auto t = r.next())
        if (t->complete) return t->packets;
    return {};
}

void BM_DecodeTurn_Ours(benchmark::State& state) {
    const auto packets = oneFullTurn();
    const io::Vlp16Params p;
    const auto cal = p.calibration();
    const auto opt = p.decodeOptions();
    for (auto _ : state) benchmark::DoNotOptimize(io::vlp16::decodePackets(packets, cal, opt));
    state.counters["turns/s"] =
        benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DecodeTurn_Ours);

void BM_DecodeTurn_Mrpt(benchmark::State& state) {
    const auto packets = oneFullTurn();
    auto obs = io::makeVelodyneScan(packets, 0.0, "VLP16");
    mrpt::obs::CObservationVelodyneScan::TGeneratePointCloudParameters gp;
    gp.minDistance = 0.3f;
    for (auto _ : state) {
        obs->generatePointCloud(gp);
        benchmark::DoNotOptimize(obs->point_cloud.x.data());
    }
    state.counters["turns/s"] =
        benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DecodeTurn_Mrpt);

void BM_PcapPath(benchmark::State& state) {
    const io::Vlp16Params p;
    std::size_t turns = 0;
    for (auto _ : state) {
        io::Vlp16TurnReader r(pcapPath());
        while (auto t = r.next()) {
            benchmark::DoNotOptimize(
                io::vlp16::decodePackets(t->packets, p.calibration(), p.decodeOptions()));
            ++turns;
        }
    }
    state.counters["turns/s"] =
        benchmark::Counter(static_cast<double>(turns), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PcapPath)->Unit(benchmark::kMillisecond);

void BM_RawlogPath(benchmark::State& state) {
    const auto rawlog = fs::temp_directory_path() / "coopmap_io_bench.rawlog";
    (void)io::convertPcap(pcapPath(), rawlog, io::Vlp16Params{});
    std::size_t turns = 0;
    for (auto _ : state) {
        io::RawlogReader r(rawlog);
        while (auto s = r.next()) {
            benchmark::DoNotOptimize(s->timestamp);
            ++turns;
        }
    }
    fs::remove(rawlog);
    state.counters["turns/s"] =
        benchmark::Counter(static_cast<double>(turns), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RawlogPath)->Unit(benchmark::kMillisecond);

}  // namespace
