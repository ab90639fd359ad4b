// SPDX-License-Identifier: BSD-3-Clause
// A libpcap capture file reader (the classic format: either byte order, micro- or nanosecond
// timestamps; Ethernet, Linux cooked, or raw IPv4 links) that yields the UDP datagrams, and the
// grouping of VLP-16 data packets into turns.
#pragma once

#include <coopmap/io/vlp16.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <vector>

namespace coopmap::io {

/// One UDP datagram of a capture.
struct UdpDatagram {
    double time = 0;  ///< [s] UNIX capture time
    std::uint16_t src_port = 0;
    std::uint16_t dst_port = 0;
    std::vector<std::uint8_t> payload;
    std::uint64_t offset = 0;  ///< byte offset of the record in the file
};

/// Streams the UDP datagrams of a pcap file (other frames are skipped). Errors
/// (std::runtime_error) name the file and the byte offset.
class PcapReader {
public:
    explicit PcapReader(const std::filesystem::path& path);
    /// The next UDP datagram, or nullopt at the end of the file.
    [[nodiscard]] std::optional<UdpDatagram> next();
    [[nodiscard]] const std::filesystem::path& path() const { return path_; }
    [[nodiscard]] std::uint64_t recordsRead() const { return records_; }

private:
    [[noreturn]] void fail(std::uint64_t offset, const std::string& what) const;
    std::uint32_t get32(const std::uint8_t* p) const;

    std::filesystem::path path_;
    std::ifstream in_;
    bool swapped_ = false;
    bool nanoseconds_ = false;
    std::uint32_t link_type_ = 0;
    std::uint64_t offset_ = 0;
    std::uint64_t file_size_ = 0;
    std::uint64_t records_ = 0;
};

/// The packets of one sensor turn, split at the azimuth wrap (to packet granularity: a packet in
/// which the wrap falls goes to the turn holding most of its blocks).
struct Vlp16Turn {
    /// [s] UNIX time of the first firing: the sensor's microsecond counter (unwrapped at the
    /// hour), anchored to the capture clock at the first packet of the file. (Without GPS the
    /// counter runs from power-on, so its "hour" says nothing about UNIX time.)
    double timestamp = 0;
    double capture_time = 0;  ///< [s] capture time of the first packet
    std::vector<vlp16::Packet> packets;
    bool complete = false;  ///< begins and ends at an azimuth wrap (not the partial first/last)
};

/// Reads VLP-16 data packets (UDP port `port`, 1206 bytes) of a pcap and groups them into turns.
/// The last turn is returned at the end of the file, not lost.
class Vlp16TurnReader {
public:
    explicit Vlp16TurnReader(const std::filesystem::path& path,
                             std::uint16_t port = vlp16::kUdpPort);
    /// The next turn, or nullopt at the end. Throws std::runtime_error (file and offset) on a
    /// corrupt file, and at the end if no VLP-16 data packet was found at all.
    [[nodiscard]] std::optional<Vlp16Turn> next();
    [[nodiscard]] std::size_t packetsRead() const { return packets_; }
    [[nodiscard]] std::size_t datagramsSkipped() const { return skipped_; }

private:
    PcapReader pcap_;
    std::uint16_t port_;
    Vlp16Turn current_;
    bool current_started_at_wrap_ = false;
    bool pending_new_turn_ = false;  ///< the next packet starts a turn
    int prev_azimuth_ = -1;
    double anchor_time_ = 0;        ///< capture time of the first packet
    std::uint32_t prev_us_ = 0;     ///< counter of the previous packet
    std::uint64_t elapsed_us_ = 0;  ///< unwrapped counter since the first packet
    std::size_t packets_ = 0;
    std::size_t skipped_ = 0;
    bool done_ = false;
};

}  // namespace coopmap::io
