// SPDX-License-Identifier: BSD-3-Clause
// CObservationVelodyneScan <-> our VLP-16 decoder/encoder.
#pragma once

#include <coopmap/core/lidar_frame.h>
#include <coopmap/io/vlp16.h>
#include <mrpt/obs/CObservationVelodyneScan.h>

#include <span>
#include <string>
#include <vector>

namespace coopmap::io {

/// The raw packets of an observation, byte for byte.
[[nodiscard]] std::vector<vlp16::Packet> packetsOf(const mrpt::obs::CObservationVelodyneScan& obs);

/// Our calibration from MRPT's (elevation, azimuth, distance and vertical offset per laser).
/// Throws std::invalid_argument unless it has 16 lasers.
[[nodiscard]] vlp16::Calibration fromMrpt(const mrpt::obs::VelodyneCalibration& calibration);

/// Decodes the observation with our decoder. The frame's timestamp is the observation's (the
/// first firing of its first packet), T_robot_sensor its sensorPose, the points in the sensor
/// frame with times relative to the timestamp. An observation without packets but with a
/// `point_cloud` (how `convert` stores a ROS PointCloud2: MRPT 2.5.8 has no other observation
/// that keeps ring and per-point time) gives that cloud (laser_id = ring).
[[nodiscard]] core::LidarFrame toLidarFrame(const mrpt::obs::CObservationVelodyneScan& obs,
                                            const vlp16::Calibration& calibration,
                                            const vlp16::DecodeOptions& options = {},
                                            vlp16::DecodeStats* stats = nullptr);

/// An observation holding these packets. `timestamp` [s UNIX] is the first firing of the first
/// packet; the calibration stored is MRPT's default VLP-16 one (so MRPT tools can read it).
[[nodiscard]] mrpt::obs::CObservationVelodyneScan::Ptr makeVelodyneScan(
    std::span<const vlp16::Packet> packets,
    double timestamp,
    const std::string& sensor_label,
    const mrpt::poses::CPose3D& T_robot_sensor = {});

}  // namespace coopmap::io
