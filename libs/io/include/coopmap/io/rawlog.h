// SPDX-License-Identifier: BSD-3-Clause
// MRPT rawlogs: an atomic writer, and a streaming reader that yields coopmap's normalised samples
// (LiDAR frames, 2D scans, IMU, odometry) in time order, one object in memory at a time.
#pragma once

#include <coopmap/core/imu_sample.h>
#include <coopmap/core/lidar_frame.h>
#include <coopmap/core/scan_frame.h>
#include <coopmap/io/params.h>
#include <coopmap/io/vlp16.h>
#include <mrpt/obs/CObservation.h>
#include <mrpt/serialization/CSerializable.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace coopmap::io {

/// Registers every MRPT observation class we read (obs and maps: CObservationPointCloud and
/// CObservationRotatingScan live in mrpt-maps, and --as-needed would drop the library otherwise).
/// Called by the reader and writer; cheap after the first call.
void registerMrptClasses();

/// Writes observations to a gzipped rawlog (observations-only format) under a temporary name;
/// `commit()` renames it into place. Destroyed without commit (e.g. on an exception), it removes
/// the temporary and leaves no output.
class RawlogWriter {
public:
    explicit RawlogWriter(const std::filesystem::path& path, int compress_level = 1);
    ~RawlogWriter();
    RawlogWriter(const RawlogWriter&) = delete;
    RawlogWriter& operator=(const RawlogWriter&) = delete;

    void write(const mrpt::serialization::CSerializable& object);
    /// Closes and renames the file into place.
    void commit();
    [[nodiscard]] std::size_t count() const { return count_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    std::size_t count_ = 0;
};

/// One normalised sample.
using SampleData =
    std::variant<core::LidarFrame, core::ScanFrame, core::ImuSample, core::OdometrySample>;

/// A sample with where it came from.
struct Sample {
    double timestamp = 0;      ///< [s] UNIX time
    std::string sensor_label;  ///< observation label ("odometry" for odometry actions)
    std::string mrpt_class;    ///< e.g. "CObservationVelodyneScan"
    SampleData data;
};

/// Reader options.
struct RawlogReadOptions {
    std::vector<std::string> labels;  ///< keep only these sensor labels (empty: all)
    /// For CObservationVelodyneScan: the [io.vlp16] defaults (manual calibration, 0.3 m minimum).
    vlp16::Calibration calibration = Vlp16Params{}.calibration();
    vlp16::DecodeOptions decode = Vlp16Params{}.decodeOptions();
    std::size_t reorder_window =
        64;  ///< samples buffered to put slightly unordered input in time order
};

/// Streams a rawlog (.rawlog, gzipped or not; observations-only or action/sensory-frame format).
/// Unsupported observation classes are skipped (counted). Errors name the file and the
/// (uncompressed) byte offset of the object that failed.
class RawlogReader {
public:
    explicit RawlogReader(const std::filesystem::path& path, RawlogReadOptions options = {});
    ~RawlogReader();
    RawlogReader(const RawlogReader&) = delete;
    RawlogReader& operator=(const RawlogReader&) = delete;

    /// The next sample in time order (ties in file order), or nullopt at the end.
    [[nodiscard]] std::optional<Sample> next();
    /// The next raw MRPT observation in file order (odometry actions become CObservationOdometry),
    /// without conversion; for tools that copy observations. Do not mix with next().
    [[nodiscard]] mrpt::obs::CObservation::Ptr nextObservation();
    /// Observations skipped because their class is not supported, by class name.
    [[nodiscard]] const std::vector<std::pair<std::string, std::size_t>>& skipped() const;
    [[nodiscard]] std::size_t objectsRead() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Converts one observation (nullopt if its class is not supported).
[[nodiscard]] std::optional<SampleData> toSample(const mrpt::obs::CObservation& obs,
                                                 const RawlogReadOptions& options = {});

}  // namespace coopmap::io
