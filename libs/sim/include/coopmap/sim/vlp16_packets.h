// SPDX-License-Identifier: BSD-3-Clause
// A simulated turn as a CObservationVelodyneScan, through the project's packet encoder
// (io::vlp16::encodePackets, strongest return), checked against MRPT's and our decoders.
#pragma once

#include <coopmap/sim/lidar.h>
#include <mrpt/obs/CObservationVelodyneScan.h>

namespace coopmap::sim {

/// Packs a turn into VLP-16 data packets: 12 blocks of two firing sequences (24 columns) per
/// packet, azimuth in hundredths of a degree (clockwise, Velodyne convention as MRPT decodes it),
/// distance in 2 mm units (0 = no return), reflectivity, and the packet time in microseconds past
/// the hour. The calibration is MRPT's default VLP16 one, with the manual's per-laser vertical
/// offsets when the turn was cast with them (`vertical_offsets`, LidarModelParams).
/// `turn.columns` must be a multiple of 24.
[[nodiscard]] mrpt::obs::CObservationVelodyneScan::Ptr encodeVlp16Turn(
    const LidarTurn& turn,
    const std::string& label,
    const mrpt::poses::CPose3D& T_robot_sensor,
    double rotation_rate,
    double min_range,
    double max_range,
    bool vertical_offsets);

/// Sensor-frame azimuth [rad] (counter-clockwise from +x) to the packet's azimuth in 0.01 deg.
[[nodiscard]] std::uint16_t packetAzimuth(double bearing);

}  // namespace coopmap::sim
