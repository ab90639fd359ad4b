// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/io/velodyne_obs.h"

#include <mrpt/system/datetime.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace coopmap::io {

using mrpt::obs::CObservationVelodyneScan;
static_assert(sizeof(CObservationVelodyneScan::TVelodyneRawPacket) == vlp16::kPacketSize);

std::vector<vlp16::Packet> packetsOf(const CObservationVelodyneScan& obs) {
    std::vector<vlp16::Packet> out(obs.scan_packets.size());
    for (std::size_t i = 0; i < out.size(); ++i)
        std::memcpy(out[i].data(), &obs.scan_packets[i], vlp16::kPacketSize);
    return out;
}

vlp16::Calibration fromMrpt(const mrpt::obs::VelodyneCalibration& calibration) {
    if (calibration.laser_corrections.size() != vlp16::kChannels)
        throw std::invalid_argument("Velodyne calibration has " +
                                    std::to_string(calibration.laser_corrections.size()) +
                                    " lasers, a VLP-16 has 16");
    vlp16::Calibration c;
    for (int i = 0; i < vlp16::kChannels; ++i) {
        const auto& l = calibration.laser_corrections[static_cast<std::size_t>(i)];
        c.elevation[i] = l.verticalCorrection * M_PI / 180.0;
        c.azimuth_offset[i] = l.azimuthCorrection * M_PI / 180.0;
        c.distance_offset[i] = l.distanceCorrection;
        c.vertical_offset[i] = l.verticalOffsetCorrection;
    }
    return c;
}

core::LidarFrame toLidarFrame(const CObservationVelodyneScan& obs,
                              const vlp16::Calibration& calibration,
                              const vlp16::DecodeOptions& options,
                              vlp16::DecodeStats* stats) {
    core::LidarFrame f;
    f.timestamp = mrpt::Clock::toDouble(obs.timestamp);
    f.sensor_label = obs.sensorLabel;
    f.T_robot_sensor = obs.sensorPose;
    f.num_rings = vlp16::kChannels;
    if (obs.scan_packets.empty() && obs.point_cloud.size() > 0) {
        // No packets, a decoded cloud (e.g. a ROS PointCloud2 converted by `coopmap convert`):
        // take its per-point fields as they are.
        const auto& pc = obs.point_cloud;
        const std::size_t n = pc.size();
        const bool has_t = pc.timestamp.size() == n, has_i = pc.intensity.size() == n,
                   has_r = pc.laser_id.size() == n;
        int max_ring = -1;
        f.points.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            auto& p = f.points[i];
            p.x = pc.x[i];
            p.y = pc.y[i];
            p.z = pc.z[i];
            if (has_i) p.intensity = pc.intensity[i];
            if (has_t)
                p.time = static_cast<float>(mrpt::Clock::toDouble(pc.timestamp[i]) - f.timestamp);
            if (has_r && pc.laser_id[i] >= 0) {
                p.ring = static_cast<std::uint16_t>(pc.laser_id[i]);
                max_ring = std::max(max_ring, static_cast<int>(pc.laser_id[i]));
            }
        }
        f.num_rings = has_r ? max_ring + 1 : 0;
        if (stats) *stats = {n, n, n};
        return f;
    }
    const auto packets = packetsOf(obs);
    f.points = vlp16::decodePackets(packets, calibration, options, stats);
    return f;
}

CObservationVelodyneScan::Ptr makeVelodyneScan(std::span<const vlp16::Packet> packets,
                                               double timestamp,
                                               const std::string& sensor_label,
                                               const mrpt::poses::CPose3D& T_robot_sensor) {
    auto obs = CObservationVelodyneScan::Create();
    obs->timestamp = mrpt::Clock::fromDouble(timestamp);
    obs->originalReceivedTimestamp = obs->timestamp;
    obs->has_satellite_timestamp = false;
    obs->sensorLabel = sensor_label;
    obs->sensorPose = T_robot_sensor;
    obs->minRange = 0.0;
    obs->maxRange = 130.0;
    obs->calibration = mrpt::obs::VelodyneCalibration::LoadDefaultCalibration("VLP16");
    obs->scan_packets.resize(packets.size());
    for (std::size_t i = 0; i < packets.size(); ++i)
        std::memcpy(&obs->scan_packets[i], packets[i].data(), vlp16::kPacketSize);
    return obs;
}

}  // namespace coopmap::io
