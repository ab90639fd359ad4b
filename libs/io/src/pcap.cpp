// SPDX-License-Identifier: BSD-3-Clause
// The pcap file format: a 24-byte global header (magic a1b2c3d4 / a1b23c4d for ns, in the writer's
// byte order), then records of a 16-byte header (ts_sec, ts_frac, incl_len, orig_len) + data.
#include "coopmap/io/pcap.h"

#include <cstring>
#include <stdexcept>
#include <string>

namespace coopmap::io {
namespace {
constexpr std::uint32_t kMagicUs = 0xa1b2c3d4, kMagicNs = 0xa1b23c4d;
constexpr std::uint32_t kLinkEthernet = 1, kLinkRaw = 101, kLinkLinuxSll = 113, kLinkRawIp = 228;
constexpr std::uint32_t kMaxRecord = 262144;

std::uint16_t be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
}  // namespace

PcapReader::PcapReader(const std::filesystem::path& path)
    : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw std::runtime_error(path.string() + ": cannot open");
    std::error_code ec;
    file_size_ = std::filesystem::file_size(path, ec);
    std::uint8_t h[24];
    if (!in_.read(reinterpret_cast<char*>(h), 24)) fail(0, "too short for a pcap header");
    std::uint32_t magic;
    std::memcpy(&magic, h, 4);
    if (magic == kMagicUs || magic == kMagicNs) {
        swapped_ = false;
    } else if (__builtin_bswap32(magic) == kMagicUs || __builtin_bswap32(magic) == kMagicNs) {
        swapped_ = true;
        magic = __builtin_bswap32(magic);
    } else if (magic == 0x0a0d0d0a) {
        fail(0, "pcapng is not supported (convert it: editcap -F pcap in.pcapng out.pcap)");
    } else {
        fail(0, "not a pcap file (bad magic number)");
    }
    nanoseconds_ = magic == kMagicNs;
    link_type_ = get32(h + 20) & 0x0FFFFFFF;
    if (link_type_ != kLinkEthernet && link_type_ != kLinkRaw && link_type_ != kLinkLinuxSll &&
        link_type_ != kLinkRawIp)
        fail(20, "unsupported link type " + std::to_string(link_type_));
    offset_ = 24;
}

std::uint32_t PcapReader::get32(const std::uint8_t* p) const {
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return swapped_ ? __builtin_bswap32(v) : v;
}

void PcapReader::fail(std::uint64_t offset, const std::string& what) const {
    throw std::runtime_error(path_.string() + ": byte " + std::to_string(offset) + ": " + what);
}

std::optional<UdpDatagram> PcapReader::next() {
    std::vector<std::uint8_t> data;
    while (true) {
        const std::uint64_t rec = offset_;
        std::uint8_t h[16];
        in_.read(reinterpret_cast<char*>(h), 16);
        const auto got = in_.gcount();
        if (got == 0) return std::nullopt;
        if (got < 16) fail(rec, "truncated record header");
        const std::uint32_t sec = get32(h), frac = get32(h + 4), incl = get32(h + 8);
        if (incl > kMaxRecord) fail(rec, "record length " + std::to_string(incl) + " is corrupt");
        data.resize(incl);
        if (!in_.read(reinterpret_cast<char*>(data.data()), incl))
            fail(rec, "truncated record (" + std::to_string(incl) + " bytes announced)");
        offset_ += 16 + incl;
        ++records_;
        // Link layer -> IPv4 header.
        std::size_t ip = 0;
        std::uint16_t ethertype = 0x0800;
        if (link_type_ == kLinkEthernet) {
            if (incl < 14) continue;
            ethertype = be16(&data[12]);
            ip = 14;
            if (ethertype == 0x8100 && incl >= 18) {  // one VLAN tag
                ethertype = be16(&data[16]);
                ip = 18;
            }
        } else if (link_type_ == kLinkLinuxSll) {
            if (incl < 16) continue;
            ethertype = be16(&data[14]);
            ip = 16;
        }
        if (ethertype != 0x0800 || incl < ip + 20) continue;
        const std::uint8_t* iph = &data[ip];
        if ((iph[0] >> 4) != 4) continue;
        const std::size_t ihl = static_cast<std::size_t>(iph[0] & 0x0F) * 4;
        if (iph[9] != 17 || ihl < 20 || incl < ip + ihl + 8) continue;  // not UDP
        const std::uint16_t frag = be16(iph + 6);
        if ((frag & 0x1FFF) != 0 || (frag & 0x2000) != 0)
            continue;  // fragments are not reassembled
        const std::uint8_t* udp = iph + ihl;
        UdpDatagram d;
        d.time = sec + frac * (nanoseconds_ ? 1e-9 : 1e-6);
        d.src_port = be16(udp);
        d.dst_port = be16(udp + 2);
        const std::size_t udp_len = be16(udp + 4);
        const std::size_t begin = ip + ihl + 8;
        if (udp_len < 8 || begin + (udp_len - 8) > incl)
            fail(rec, "UDP length " + std::to_string(udp_len) + " exceeds the captured frame");
        d.payload.assign(data.begin() + static_cast<std::ptrdiff_t>(begin),
                         data.begin() + static_cast<std::ptrdiff_t>(begin + udp_len - 8));
        d.offset = rec;
        return d;
    }
}

Vlp16TurnReader::Vlp16TurnReader(const std::filesystem::path& path, std::uint16_t port)
    : pcap_(path), port_(port) {}

std::optional<Vlp16Turn> Vlp16TurnReader::next() {
    if (done_) return std::nullopt;
    while (auto d = pcap_.next()) {
        if (d->dst_port != port_ || d->payload.size() != vlp16::kPacketSize) {
            ++skipped_;
            continue;
        }
        vlp16::Packet p;
        std::memcpy(p.data(), d->payload.data(), vlp16::kPacketSize);
        vlp16::PacketInfo info;
        try {
            info = vlp16::packetInfo(p);
        } catch (const std::invalid_argument& e) {
            throw std::runtime_error(pcap_.path().string() + ": byte " + std::to_string(d->offset) +
                                     ": " + e.what());
        }
        if (packets_ == 0) {
            anchor_time_ = d->time;
        } else {
            elapsed_us_ += (info.gps_us + 3600000000u - prev_us_) % 3600000000u;
        }
        prev_us_ = info.gps_us;
        ++packets_;
        // Where does the azimuth wrap (drop by more than half a turn) inside this packet?
        int wrap = -1;
        for (int b = 0; b < vlp16::kBlocks; ++b) {
            const int az = vlp16::blockAzimuth(p, b);
            if (prev_azimuth_ >= 0 && wrap < 0 && prev_azimuth_ - az > 18000) wrap = b;
            prev_azimuth_ = az;
        }
        std::optional<Vlp16Turn> finished;
        const bool starts_turn = pending_new_turn_ || (wrap >= 0 && wrap <= vlp16::kBlocks / 2);
        pending_new_turn_ = wrap > vlp16::kBlocks / 2;
        if (starts_turn && !current_.packets.empty()) {
            current_.complete = current_started_at_wrap_;
            finished = std::move(current_);
            current_ = {};
        }
        if (current_.packets.empty()) {
            current_started_at_wrap_ = starts_turn;
            current_.capture_time = d->time;
            current_.timestamp = anchor_time_ + static_cast<double>(elapsed_us_) * 1e-6;
        }
        current_.packets.push_back(p);
        if (finished) return finished;
    }
    done_ = true;
    if (packets_ == 0)
        throw std::runtime_error(pcap_.path().string() +
                                 ": no VLP-16 data packets (1206-byte UDP "
                                 "payloads to port " +
                                 std::to_string(port_) + ")");
    if (current_.packets.empty()) return std::nullopt;
    current_.complete = false;
    return std::move(current_);
}

}  // namespace coopmap::io
