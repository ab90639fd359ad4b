// SPDX-License-Identifier: BSD-3-Clause
// CARMEN laser logs (.log / .clf, plain, gzip or bzip2): FLASER, RLASER, ROBOTLASER1 and ODOM
// messages. Read them with this reader, not MRPT's carmen2rawlog, which gives 180-beam scans a
// 90 deg aperture and keeps the "no return" readings as hits (shared/data/README.md).
#pragma once

#include <coopmap/core/progress.h>
#include <coopmap/io/params.h>
#include <mrpt/poses/CPose2D.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace coopmap::io {

/// Lines of a text file that may be gzip- or bzip2-compressed (told by its first bytes).
class LineReader {
public:
    explicit LineReader(const std::filesystem::path& path);
    ~LineReader();
    LineReader(const LineReader&) = delete;
    LineReader& operator=(const LineReader&) = delete;
    /// The next line without its end-of-line, false at the end. Throws on a corrupt stream.
    bool getline(std::string& line);
    [[nodiscard]] std::size_t lineNumber() const { return line_no_; }
    [[nodiscard]] const std::filesystem::path& path() const { return path_; }

private:
    bool fill();
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::filesystem::path path_;
    std::string buf_;
    std::size_t pos_ = 0;
    std::size_t line_no_ = 0;
    bool eof_ = false;
};

/// One laser message.
struct CarmenScan {
    std::string kind;           ///< FLASER, RLASER or ROBOTLASER1
    double timestamp = 0;       ///< [s] ipc_timestamp as written
    std::vector<float> ranges;  ///< [m] right to left
    double start_angle = 0;     ///< [rad] bearing of the first beam (ROBOTLASER1; else -fov/2)
    double fov = 0;             ///< [rad] ROBOTLASER1 only (0: not given)
    double max_range = 0;       ///< [m] ROBOTLASER1 only (0: not given)
    mrpt::poses::CPose2D laser_pose;  ///< the x y theta fields
    mrpt::poses::CPose2D odom_pose;   ///< the odom_x odom_y odom_theta fields
    std::size_t line = 0;
};

/// One ODOM message.
struct CarmenOdom {
    double timestamp = 0;
    mrpt::poses::CPose2D pose;
    double tv = 0;  ///< [m/s] the translational velocity field (signed)
    std::size_t line = 0;
};

using CarmenMessage = std::variant<CarmenScan, CarmenOdom>;

/// Streams the messages of a CARMEN log in file order; other messages are skipped. A malformed
/// FLASER/ROBOTLASER1/ODOM line throws std::runtime_error naming file and line.
class CarmenReader {
public:
    explicit CarmenReader(const std::filesystem::path& path);
    [[nodiscard]] std::optional<CarmenMessage> next();
    /// PARAM robot_frontlaser_offset, if the log gave it so far.
    [[nodiscard]] std::optional<double> frontLaserOffset() const { return front_offset_; }
    /// True once a NEFF line (written by the SLAM that corrected the log) was read.
    [[nodiscard]] bool sawNeff() const { return saw_neff_; }

private:
    LineReader lines_;
    std::optional<double> front_offset_;
    bool saw_neff_ = false;
};

/// First-pass facts of a log.
struct CarmenLogInfo {
    std::size_t scans = 0;
    std::size_t odometry = 0;
    std::size_t beams_min = 0, beams_max = 0;
    double max_reading = 0;        ///< [m] the largest range reading (the "no return" value)
    std::size_t max_readings = 0;  ///< readings equal to it
    bool corrected = false;        ///< a SLAM-corrected log (NEFF lines or "corrected" in the name)
    std::size_t scan_time_steps_back = 0;  ///< scans stamped earlier than the scan before
    double t_first = 0, t_last = 0;        ///< [s] first and last scan stamps
};

/// Reads the whole log once (streaming) for the facts above.
[[nodiscard]] CarmenLogInfo inspectCarmenLog(const std::filesystem::path& path);

/// Makes a timestamp sequence non-decreasing while keeping the order. A stamp later than some
/// stamp after it (the raw Intel log has 631 scans stamped up to 0.9 s late) is pulled down to the
/// earliest later stamp, and each such run is spread evenly between its neighbours. Returns the
/// number of stamps changed.
std::size_t repairTimestamps(std::vector<double>& t);

/// What a CARMEN conversion did.
struct CarmenReport {
    CarmenLogInfo info;
    double no_return_range = 0;  ///< [m] applied
    std::size_t scans_written = 0;
    std::size_t odometry_written = 0;              ///< ODOM messages (0 for a corrected log)
    std::size_t timestamps_repaired = 0;           ///< scan stamps changed by repairTimestamps
    std::size_t odometry_timestamps_repaired = 0;  ///< ODOM stamps changed
    std::size_t truth_poses = 0;                   ///< corrected poses written to `truth_path`
    /// ODOM increments whose sign was turned to match a negative tv (reversing read as forward,
    /// CarmenParams::odometry_reverse_by_velocity).
    std::size_t odometry_reversed = 0;
    std::filesystem::path truth_path;
};

/// The ground-truth file written beside a rawlog: OUT.rawlog -> OUT.gt.tum.
[[nodiscard]] std::filesystem::path truthPathFor(const std::filesystem::path& rawlog);

/// CARMEN log -> rawlog of CObservation2DRangeScan (label params.laser_label) and
/// CObservationOdometry ("ODOMETRY", from ODOM lines of a raw log), in file order with repaired
/// stamps. With CarmenParams::odometry_reverse_by_velocity the odometry is re-integrated from the
/// ODOM increments, each one's translation turned backwards where the log's own velocity says the
/// robot reversed while its pose moved forward (fr079). For a corrected log no odometry is written
/// (its odometry fields are the corrected poses); the corrected poses go to truthPathFor(out) as
/// TUM. Outputs are written atomically.
CarmenReport convertCarmen(const std::filesystem::path& in,
                           const std::filesystem::path& out,
                           const CarmenParams& params,
                           const core::ProgressFn& progress = {});

}  // namespace coopmap::io
