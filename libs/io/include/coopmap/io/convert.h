// SPDX-License-Identifier: BSD-3-Clause
// Recordings -> MRPT rawlogs (the logic of `coopmap convert`).
#pragma once

#include <coopmap/core/progress.h>
#include <coopmap/io/params.h>
#include <coopmap/io/vlp16.h>
#include <mrpt/poses/CPose3D.h>

#include <filesystem>
#include <string>
#include <vector>

namespace coopmap::io {

/// The input formats `convert` knows.
enum class InputFormat { kRawlog, kPcap, kCarmen, kKitti, kBag, kUnknown };

/// Guesses the format from the name (.pcap; .clf/.log with .gz/.bz2; .rawlog; a folder = KITTI)
/// and, failing that, the first bytes. Throws std::runtime_error if the file cannot be opened.
[[nodiscard]] InputFormat detectFormat(const std::filesystem::path& path);

/// Per-turn figures of a pcap conversion.
struct PcapTurnReport {
    double timestamp = 0;  ///< [s] UNIX time of the first firing
    std::size_t packets = 0;
    bool complete = false;    ///< a full turn (not the partial first or last)
    vlp16::DecodeStats ours;  ///< our decoder with the Vlp16Params' range limits
};

/// What a pcap conversion did.
struct PcapReport {
    std::vector<PcapTurnReport> turns;
    std::size_t packets = 0;
    std::size_t datagrams_skipped = 0;  ///< UDP datagrams that are not VLP-16 data packets
};

/// VLP-16 pcap -> rawlog of CObservationVelodyneScan, one per turn, raw packets kept, capture
/// timestamps; written atomically (nothing is left under `out` on error).
PcapReport convertPcap(const std::filesystem::path& in,
                       const std::filesystem::path& out,
                       const Vlp16Params& params,
                       const std::string& sensor_label = "VLP16",
                       const mrpt::poses::CPose3D& T_robot_sensor = {},
                       const core::ProgressFn& progress = {});

}  // namespace coopmap::io
