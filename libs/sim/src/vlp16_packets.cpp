// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/sim/vlp16_packets.h"

#include <coopmap/io/vlp16.h>
#include <mrpt/obs/VelodyneCalibration.h>
#include <mrpt/system/datetime.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace coopmap::sim {
namespace {
using Scan = mrpt::obs::CObservationVelodyneScan;
static_assert(sizeof(Scan::TVelodyneRawPacket) == io::vlp16::kPacketSize, "packed VLP-16 packet");
}  // namespace

std::uint16_t packetAzimuth(double bearing) {
    // MRPT decodes x = d cos(az), y = -d sin(az): the azimuth grows clockwise from +x.
    long a = std::lround(-bearing * 18000.0 / M_PI) % 36000;
    if (a < 0) a += 36000;
    return static_cast<std::uint16_t>(a);
}

Scan::Ptr encodeVlp16Turn(const LidarTurn& turn,
                          const std::string& label,
                          const mrpt::poses::CPose3D& T_robot_sensor,
                          double rotation_rate,
                          double min_range,
                          double max_range,
                          bool vertical_offsets) {
    constexpr int kColumnsPerPacket = 2 * Scan::BLOCKS_PER_PACKET;
    if (turn.columns % kColumnsPerPacket != 0)
        throw std::invalid_argument("encodeVlp16Turn: columns must be a multiple of 24");
    auto obs = Scan::Create();
    obs->sensorLabel = label;
    obs->timestamp = mrpt::Clock::fromDouble(turn.timestamp);
    obs->originalReceivedTimestamp = obs->timestamp;
    obs->sensorPose = T_robot_sensor;
    obs->minRange = min_range;
    obs->maxRange = max_range;
    obs->calibration = mrpt::obs::VelodyneCalibration::LoadDefaultCalibration("VLP16");
    if (vertical_offsets) {
        const auto manual = io::vlp16::Calibration::vlp16();
        for (std::size_t i = 0; i < obs->calibration.laser_corrections.size() && i < 16; ++i)
            obs->calibration.laser_corrections[i].verticalOffsetCorrection =
                manual.vertical_offset[i];
    }

    // One firing per column, clockwise azimuth 2 pi c / columns, the project's packet encoder.
    const double column_period = 1.0 / (rotation_rate * turn.columns);
    std::vector<io::vlp16::Firing> firings(static_cast<std::size_t>(turn.columns));
    for (int c = 0; c < turn.columns; ++c) {
        auto& f = firings[static_cast<std::size_t>(c)];
        f.time = turn.timestamp + c * column_period;
        f.azimuth = 2 * M_PI * c / turn.columns;
    }
    for (const auto& r : turn.returns) {
        auto& f = firings[r.column];
        f.range[r.laser] = r.range;
        f.intensity[r.laser] =
            static_cast<std::uint8_t>(std::clamp(std::lround(r.intensity), 0L, 255L));
    }
    const auto packets = io::vlp16::encodePackets(firings);
    obs->scan_packets.resize(packets.size());
    for (std::size_t p = 0; p < packets.size(); ++p)
        std::memcpy(&obs->scan_packets[p], packets[p].data(), io::vlp16::kPacketSize);
    return obs;
}

}  // namespace coopmap::sim
