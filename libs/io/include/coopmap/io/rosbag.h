// SPDX-License-Identifier: BSD-3-Clause
// ROS 1 bags -> rawlog (target coopmap::io_rosbag, which links Debian's rosbag_storage).
// Unlike MRPT's rosbag2rawlog, the PointCloud2 ring and per-point time fields and the intensity are
// kept, and sensor poses come from /tf_static.
#pragma once

#include <coopmap/core/progress.h>

#include <filesystem>
#include <string>
#include <vector>

namespace coopmap::io {

/// Whether this build reads ROS bags.
[[nodiscard]] bool haveRosbag();

struct BagOptions {
    /// sensor_msgs/PointCloud2 topic; empty: the first of /velodyne_points, /points_raw,
    /// /os_cloud_node/points, /ouster/points, /rslidar_points, /lidar/points, else the first
    /// PointCloud2 topic of the bag.
    std::string lidar_topic;
    /// sensor_msgs/Imu topic; empty: /imu/data, /imu, /imu_raw, /imu/data_raw, else the first.
    std::string imu_topic;
    std::string lidar_label = "LIDAR";
    std::string imu_label = "IMU";
    std::string base_frame = "base_link";  ///< robot frame for the /tf_static sensor poses
};

struct BagReport {
    std::string lidar_topic, imu_topic;  ///< used ("" = none)
    std::size_t clouds = 0, points = 0, imu = 0;
    bool lidar_pose_from_tf = false, imu_pose_from_tf = false;
    std::vector<std::string> notes;
};

/// Bag -> rawlog: each PointCloud2 becomes a CObservationVelodyneScan holding only `point_cloud`
/// (x, y, z, intensity clipped to 0..255, per-point timestamp = stamp + time field, laser_id =
/// ring): MRPT 2.5.8 has no other observation that keeps ring and time. Time fields: `time`
/// (float, s from the stamp), `t` / `offset_time` (integer ns), `timestamp` (float, absolute s).
/// Each sensor_msgs/Imu becomes a CObservationIMU. Throws std::runtime_error naming the file on a
/// bad bag, a missing requested topic, or a bag with neither.
BagReport convertBag(const std::filesystem::path& in,
                     const std::filesystem::path& out,
                     const BagOptions& options = {},
                     const core::ProgressFn& progress = {});

/// One topic of a bag.
struct BagTopicSummary {
    std::string topic, type;
    std::size_t count = 0;
    double t_first = 0, t_last = 0;  ///< [s] message stamps in the bag
    std::size_t points_min = 0, points_median = 0, points_max = 0;  ///< PointCloud2: width x height
};

/// Every topic of a bag with its counts and times. Throws std::runtime_error naming the file.
[[nodiscard]] std::vector<BagTopicSummary> summarizeBag(const std::filesystem::path& in);

}  // namespace coopmap::io
