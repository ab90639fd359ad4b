// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/sim/vlp16_packets.h"

#include <mrpt/obs/VelodyneCalibration.h>
#include <mrpt/system/datetime.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace coopmap::sim {
namespace {
using Scan = mrpt::obs::CObservationVelodyneScan;
static_assert(sizeof(Scan::TVelodyneRawPacket) == Scan::PACKET_SIZE, "packed VLP-16 packet");

// MRPT's packet structs keep their fields private (read-only accessors), so packets are written
// byte by byte in the wire layout (little endian).
void put16(std::uint8_t* p, std::uint16_t v) {
    p[0] = static_cast<std::uint8_t>(v & 0xFF);
    p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put32(std::uint8_t* p, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}
}  // namespace

std::uint16_t packetAzimuth(double bearing) {
    // MRPT decodes x = d cos(az), y = -d sin(az): the azimuth grows clockwise from +x.
    long a = std::lround(-bearing * 18000.0 / M_PI) % 36000;
    if (a < 0) a += 36000;
    return static_cast<std::uint16_t>(a);
}

Scan::Ptr encodeVlp16Turn(const LidarTurn& turn, const std::string& label, const mrpt::poses::CPose3D& T_robot_sensor,
                          double rotation_rate, double min_range, double max_range) {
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

    std::vector<int> index(static_cast<std::size_t>(turn.columns) * Vlp16::kLasers, -1);
    for (std::size_t i = 0; i < turn.returns.size(); ++i) {
        const auto& r = turn.returns[i];
        index[static_cast<std::size_t>(r.column) * Vlp16::kLasers + r.laser] = static_cast<int>(i);
    }
    const double column_period = 1.0 / (rotation_rate * turn.columns);
    const int packets = turn.columns / kColumnsPerPacket;
    obs->scan_packets.resize(static_cast<std::size_t>(packets));
    for (int p = 0; p < packets; ++p) {
        auto* bytes = reinterpret_cast<std::uint8_t*>(&obs->scan_packets[p]);
        std::memset(bytes, 0, Scan::PACKET_SIZE);
        for (int b = 0; b < Scan::BLOCKS_PER_PACKET; ++b) {
            std::uint8_t* blk = bytes + b * Scan::SIZE_BLOCK;
            const int c0 = p * kColumnsPerPacket + 2 * b;
            put16(blk, Scan::UPPER_BANK);
            put16(blk + 2, packetAzimuth(-2 * M_PI * rotation_rate * c0 * column_period));
            for (int firing = 0; firing < 2; ++firing) {
                for (int k = 0; k < Vlp16::kLasers; ++k) {
                    std::uint8_t* ret = blk + 4 + (firing * Vlp16::kLasers + k) * Scan::RAW_SCAN_SIZE;
                    const int i = index[static_cast<std::size_t>(c0 + firing) * Vlp16::kLasers + k];
                    if (i < 0) continue;  // no return: distance 0
                    const auto& r = turn.returns[i];
                    const long units = std::lround(r.range / Scan::DISTANCE_RESOLUTION);
                    if (units <= 0 || units > 0xFFFF) continue;
                    put16(ret, static_cast<std::uint16_t>(units));
                    ret[2] = static_cast<std::uint8_t>(std::lround(r.intensity));
                }
            }
        }
        const double t = turn.timestamp + p * kColumnsPerPacket * column_period;
        put32(bytes + 1200, static_cast<std::uint32_t>(std::llround(std::fmod(t, 3600.0) * 1e6)) % 3600000000u);
        bytes[1204] = Scan::RETMODE_STRONGEST;
        bytes[1205] = 0x22;  // VLP-16
    }
    return obs;
}

}  // namespace coopmap::sim
