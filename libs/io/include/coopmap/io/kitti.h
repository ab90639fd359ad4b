// SPDX-License-Identifier: BSD-3-Clause
// KITTI-style folders: one .bin file per LiDAR frame (float32 x, y, z, reflectance per point),
// a timestamps file, and optionally an IMU CSV.
#pragma once

#include <coopmap/core/progress.h>
#include <mrpt/poses/CPose3D.h>

#include <filesystem>
#include <string>

namespace coopmap::io {

struct KittiOptions {
    std::string lidar_label = "LIDAR";
    std::string imu_label = "IMU";
    mrpt::poses::CPose3D T_robot_lidar;
    mrpt::poses::CPose3D T_robot_imu;
    /// IMU CSV: one sample a line, `t,wx,wy,wz,ax,ay,az[,qx,qy,qz,qw]` ([s], [rad/s], [m/s^2]);
    /// a first line that does not start with a number is a header. Empty: none.
    std::filesystem::path imu_csv;
    /// [s] added to every stamp (frames and IMU). KITTI odometry times.txt counts from 0, and a
    /// zero MRPT timestamp means "invalid": give e.g. 1e9 for such sequences.
    double time_offset = 0;
};

struct KittiReport {
    std::size_t frames = 0, points = 0, imu = 0;
    std::filesystem::path bin_dir, timestamps;
};

/// Finds the .bin frames in `dir`, `dir`/velodyne or `dir`/velodyne_points/data, and the stamps in
/// times.txt (seconds, KITTI odometry) or timestamps.txt ("YYYY-MM-DD hh:mm:ss.fffffffff" UTC,
/// KITTI raw) beside them or one level up; one stamp per frame, in file-name order. Writes one
/// CObservationPointCloud (CPointsMapXYZI) per frame, and the IMU samples, in time order.
/// Errors name the file (and line).
KittiReport convertKitti(const std::filesystem::path& dir,
                         const std::filesystem::path& out,
                         const KittiOptions& options = {},
                         const core::ProgressFn& progress = {});

}  // namespace coopmap::io
