// SPDX-License-Identifier: BSD-3-Clause
// Velodyne VLP-16 data packets: our own decoder (both firings of every block, per-point time and
// ring, the three return modes, per-laser calibration) and the inverse encoder.
//
// Why not MRPT: CObservationVelodyneScan::generatePointCloud in MRPT 2.5.8 decodes only the first
// 16 of the 32 returns of each VLP-16 block (the second firing is dropped: half the data; see
// doc/io.md and the test Vlp16Decode.MrptDropsSecondFiring_RealPacket).
#pragma once

#include <coopmap/core/lidar_frame.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace coopmap::io::vlp16 {

inline constexpr std::size_t kPacketSize = 1206;  ///< UDP payload of a data packet
inline constexpr int kBlocks = 12;                ///< data blocks per packet
inline constexpr int kChannels = 16;              ///< lasers
inline constexpr int kFiringsPerBlock = 2;        ///< firing sequences per block
inline constexpr double kChannelTime = 2.304e-6;  ///< [s] between two lasers of a firing
inline constexpr double kFiringTime = 55.296e-6;  ///< [s] one firing sequence (16 lasers + idle)
inline constexpr double kDistanceUnit = 0.002;    ///< [m] per distance count
inline constexpr std::uint8_t kProductVlp16 = 0x22;
inline constexpr std::uint16_t kUdpPort = 2368;

/// Byte 1204 of a packet.
enum class ReturnMode : std::uint8_t { kStrongest = 0x37, kLast = 0x38, kDual = 0x39 };

/// One raw data packet (the UDP payload, byte for byte).
using Packet = std::array<std::uint8_t, kPacketSize>;

/// Per-laser calibration, indexed by the channel number in the packet (0..15, firing order).
struct Calibration {
    std::array<double, kChannels> elevation{};        ///< [rad] vertical angle of the beam
    std::array<double, kChannels> vertical_offset{};  ///< [m] added to z (VLP-16 manual)
    std::array<double, kChannels> azimuth_offset{};   ///< [rad] subtracted from the azimuth
    std::array<double, kChannels> distance_offset{};  ///< [m] added to the range

    /// The VLP-16 user manual's values: elevations -15,1,-13,3,...,15 deg, and the per-laser
    /// vertical corrections (+11.2 mm for the -15 deg laser ... -11.2 mm for the +15 deg one).
    [[nodiscard]] static Calibration vlp16();
    /// Elevations only, all offsets zero: what MRPT's LoadDefaultCalibration("VLP16") holds.
    [[nodiscard]] static Calibration vlp16Nominal();
    /// ring[channel]: the laser's rank by elevation (0 = lowest beam).
    [[nodiscard]] std::array<std::uint16_t, kChannels> rings() const;
};

/// What to keep while decoding.
struct DecodeOptions {
    double min_range = 0.0;          ///< [m] returns closer than this are dropped (0 = keep all)
    double max_range = 130.0;        ///< [m] returns farther than this are dropped
    bool keep_strongest = true;      ///< dual mode: keep the strongest-return blocks
    bool keep_last = true;           ///< dual mode: keep the last-return blocks
    bool first_firing_only = false;  ///< decode as MRPT 2.5.8 does (only to compare with it)
};

/// Counts over the decoded packets.
struct DecodeStats {
    std::size_t returns = 0;  ///< channel slots read (32 per block)
    std::size_t nonzero = 0;  ///< of those, with a non-zero distance
    std::size_t kept = 0;     ///< points output (after range filters and dual-mode choice)
};

/// Header facts of one packet.
struct PacketInfo {
    std::uint32_t gps_us = 0;  ///< [us] past the hour of the first firing of the packet
    ReturnMode mode = ReturnMode::kStrongest;
    std::uint8_t product = 0;
};

/// Reads and checks the header facts (block flags 0xFFEE, return mode byte, product byte).
/// Throws std::invalid_argument saying what is wrong.
[[nodiscard]] PacketInfo packetInfo(const Packet& packet);

/// Azimuth of block `block` [0.01 deg units, 0..35999].
[[nodiscard]] std::uint16_t blockAzimuth(const Packet& packet, int block);

/// Decodes packets into points in the sensor frame (x forward, z up; azimuth a, clockwise seen
/// from above as the VLP-16 turns, puts a point at (cos a, -sin a), as MRPT does). Times are
/// offsets from the first firing of the first packet, taken from the packets' own microsecond
/// counters (hour wrap handled). Throws std::invalid_argument on a packet that is not VLP-16 data.
[[nodiscard]] std::vector<core::LidarPoint> decodePackets(std::span<const Packet> packets,
                                                          const Calibration& calibration,
                                                          const DecodeOptions& options = {},
                                                          DecodeStats* stats = nullptr);

/// One firing sequence for the encoder: the 16 lasers fired at one azimuth, in channel order.
struct Firing {
    double time = 0;     ///< [s] UNIX time of the firing (channel 0)
    double azimuth = 0;  ///< [rad] Velodyne azimuth of channel 0 (clockwise from +x)
    std::array<float, kChannels> range{};             ///< [m] 0 = no return
    std::array<std::uint8_t, kChannels> intensity{};  ///< reflectivity
};

/// Encodes firings into single-return packets (two firings per block, 24 per packet; a last
/// incomplete packet is padded with empty firings). A block stores the azimuth of its first
/// firing; the decoder interpolates the second one (so give evenly spaced azimuths, as the
/// sensor turns). Ranges are rounded to 2 mm, azimuths to 0.01 deg; ranges over 131 m clip to 0.
[[nodiscard]] std::vector<Packet> encodePackets(std::span<const Firing> firings,
                                                ReturnMode mode = ReturnMode::kStrongest);

/// Resolves a microsecond-past-the-hour counter to UNIX time using an approximate UNIX time
/// (e.g. the capture time) that is within half an hour of the true one.
[[nodiscard]] double resolveTopOfHour(std::uint32_t us_past_hour, double approx_unix_time);

}  // namespace coopmap::io::vlp16
