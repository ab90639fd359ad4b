// SPDX-License-Identifier: BSD-3-Clause
// What a recording holds (the logic of `coopmap info`): per sensor label, like
// `rawlog-edit --info` but in coopmap's terms (points per frame after our decoding).
#pragma once

#include <coopmap/core/progress.h>
#include <coopmap/io/params.h>

#include <filesystem>
#include <string>
#include <vector>

namespace coopmap::io {

/// One sensor label of a recording.
struct SensorSummary {
    std::string label;
    std::string kind;  ///< MRPT class (rawlog) or message type (pcap, CARMEN)
    std::size_t count = 0;
    double t_first = 0, t_last = 0;                                 ///< [s]
    std::size_t points_min = 0, points_median = 0, points_max = 0;  ///< valid returns per frame
    bool has_points = false;                                        ///< LiDAR frames and scans
    bool is_imu = false;

    [[nodiscard]] double duration() const { return t_last - t_first; }
    /// [Hz] (count - 1) / duration, 0 if undefined.
    [[nodiscard]] double rate() const;
};

/// A recording's summary.
struct RecordingSummary {
    std::filesystem::path path;
    std::string format;  ///< "rawlog", "pcap (VLP-16)", "CARMEN raw", "CARMEN corrected"
    std::vector<SensorSummary> sensors;
    std::vector<std::string> notes;  ///< e.g. skipped classes, repaired stamps, no-return range
};

/// Reads the whole recording once (streaming). Throws std::runtime_error naming the file on an
/// unknown format or a corrupt file.
[[nodiscard]] RecordingSummary summarizeRecording(const std::filesystem::path& path,
                                                  const Vlp16Params& vlp16 = {},
                                                  const CarmenParams& carmen = {},
                                                  const core::ProgressFn& progress = {});

/// The summary as a text table.
[[nodiscard]] std::string formatSummary(const RecordingSummary& s);

}  // namespace coopmap::io
