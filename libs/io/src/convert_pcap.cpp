// SPDX-License-Identifier: BSD-3-Clause
// Why not mrpt::hwdrivers::CVelodyneScanner for pcaps: it stamps observations with the wall clock
// at read time, emits the last turn only when a following packet arrives (it is lost at the end
// of a file), and sleeps 100 ms a turn unless pcap_read_fast (MRPT_NOTES.md).
#include <coopmap/io/convert.h>
#include <coopmap/io/pcap.h>
#include <coopmap/io/rawlog.h>
#include <coopmap/io/velodyne_obs.h>

#include <fstream>

namespace coopmap::io {

InputFormat detectFormat(const std::filesystem::path& path) {
    if (std::filesystem::is_directory(path)) return InputFormat::kKitti;
    std::ifstream f(path, std::ios::binary);
    if (!f) throw std::runtime_error(path.string() + ": cannot open");
    std::string name = path.filename().string();
    auto ends = [&](const std::string& s) {
        return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
    };
    for (const char* z : {".gz", ".bz2"})
        if (ends(z)) name.resize(name.size() - std::string(z).size());
    if (ends(".pcap") || ends(".cap")) return InputFormat::kPcap;
    if (ends(".clf") || ends(".log") || ends(".carmen")) return InputFormat::kCarmen;
    if (ends(".rawlog")) return InputFormat::kRawlog;
    if (ends(".bag")) return InputFormat::kBag;
    unsigned char m[4] = {0, 0, 0, 0};
    f.read(reinterpret_cast<char*>(m), 4);
    const std::uint32_t magic =
        m[0] | (m[1] << 8) | (m[2] << 16) | (static_cast<std::uint32_t>(m[3]) << 24);
    if (magic == 0xa1b2c3d4 || magic == 0xd4c3b2a1 || magic == 0xa1b23c4d || magic == 0x4d3cb2a1)
        return InputFormat::kPcap;
    if (m[0] == '#' && m[1] == 'R' && m[2] == 'O' && m[3] == 'S') return InputFormat::kBag;
    return InputFormat::kUnknown;
}

PcapReport convertPcap(const std::filesystem::path& in,
                       const std::filesystem::path& out,
                       const Vlp16Params& params,
                       const std::string& sensor_label,
                       const mrpt::poses::CPose3D& T_robot_sensor,
                       const core::ProgressFn& progress) {
    params.validate();
    Vlp16TurnReader reader(in);
    RawlogWriter writer(out);
    PcapReport report;
    const auto cal = params.calibration();
    const auto opts = params.decodeOptions();
    while (auto turn = reader.next()) {
        PcapTurnReport t;
        t.timestamp = turn->timestamp;
        t.packets = turn->packets.size();
        t.complete = turn->complete;
        (void)vlp16::decodePackets(turn->packets, cal, opts, &t.ours);
        auto obs = makeVelodyneScan(turn->packets, turn->timestamp, sensor_label, T_robot_sensor);
        obs->originalReceivedTimestamp = mrpt::Clock::fromDouble(turn->capture_time);
        obs->minRange = params.min_range;
        obs->maxRange = params.max_range;
        writer.write(*obs);
        report.turns.push_back(t);
        core::report(progress, reader.packetsRead(), 0, "pcap packets");
    }
    report.packets = reader.packetsRead();
    report.datagrams_skipped = reader.datagramsSkipped();
    writer.commit();
    return report;
}

}  // namespace coopmap::io
