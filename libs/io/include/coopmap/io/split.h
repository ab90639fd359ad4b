// SPDX-License-Identifier: BSD-3-Clause
// One recording -> several "robots" (the logic of `coopmap split`), each with only its own sensor
// data, its ground truth (sensor poses, as trajectory.tum) re-expressed from its own first sensor
// pose, and truth.json with the true T_world_robot of each robot's first pose.
#pragma once

#include <coopmap/core/progress.h>
#include <coopmap/io/params.h>
#include <mrpt/poses/CPose3D.h>

#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace coopmap::io {

/// A range of primary frames: by index [a, b) or by time [a, b) in seconds from the first frame.
struct SplitRange {
    bool by_time = false;
    double a = 0;
    double b = std::numeric_limits<double>::infinity();  ///< open end
};

/// Parses "A:B,C:D": integers are frame indices, values with an "s" suffix seconds from the
/// first frame ("0s:600s"); an empty B runs to the end. Throws std::invalid_argument.
[[nodiscard]] std::vector<SplitRange> parseRanges(const std::string& text);

struct SplitOptions {
    std::vector<SplitRange> ranges;
    /// Ground truth: a TUM file (robot poses in the world, matched by time) or a corrected
    /// CARMEN log (matched to the scans by identical readings). Empty: the truth found in the
    /// input itself (a corrected CARMEN log, or the .gt.tum `convert` wrote beside a rawlog).
    std::filesystem::path truth;
    std::string label;            ///< primary sensor (scans or LiDAR frames); empty: the first one
    CarmenParams carmen;          ///< for CARMEN inputs
    double truth_max_gap = 0.25;  ///< [s] TUM truth: interpolate only between poses this close
};

struct SplitRobot {
    std::string name;                 ///< robot_<k>, k from 1
    std::size_t first_frame = 0;      ///< index of its first primary frame (after snapping)
    std::size_t end_frame = 0;        ///< one past its last
    std::size_t requested_first = 0;  ///< before snapping to a frame with a true pose
    std::size_t frames = 0, imu = 0, odometry = 0, truth_poses = 0;
    double t_start = 0, t_end = 0;                      ///< [s]
    std::optional<mrpt::poses::CPose3D> T_world_robot;  ///< true pose of its first frame
    double distance = 0;                                ///< [m] true path length
    std::filesystem::path rawlog, gt_tum;
};

struct SplitReport {
    std::vector<SplitRobot> robots;
    std::string primary_label;
    std::size_t frames_total = 0;
    std::size_t frames_with_truth = 0;
    std::string truth_source;  ///< what the truth came from ("" = none)
    std::filesystem::path truth_json;
};

/// Splits `in` (rawlog or CARMEN log) into `out_dir`/robot_<k>.rawlog (+ .gt.tum) and truth.json.
SplitReport splitRecording(const std::filesystem::path& in,
                           const std::filesystem::path& out_dir,
                           const SplitOptions& options,
                           const core::ProgressFn& progress = {});

}  // namespace coopmap::io
