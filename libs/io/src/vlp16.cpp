// SPDX-License-Identifier: BSD-3-Clause
// VLP-16 packet layout (VLP-16 user manual, ch. 9): 12 blocks of 100 bytes [0xFF 0xEE, azimuth
// u16 LE in 0.01 deg, 2 x 16 x (distance u16 LE in 2 mm, reflectivity u8)], then the timestamp
// (u32 LE, us past the hour) at 1200, the return mode at 1204 and the product id at 1205.
#include "coopmap/io/vlp16.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace coopmap::io::vlp16 {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int kBlockSize = 100;
constexpr std::uint32_t kUsPerHour = 3600u * 1000000u;

std::uint16_t u16(const Packet& p, std::size_t at) {
    return static_cast<std::uint16_t>(p[at] | (p[at + 1] << 8));
}
std::uint32_t u32(const Packet& p, std::size_t at) {
    return static_cast<std::uint32_t>(p[at]) | (static_cast<std::uint32_t>(p[at + 1]) << 8) |
           (static_cast<std::uint32_t>(p[at + 2]) << 16) |
           (static_cast<std::uint32_t>(p[at + 3]) << 24);
}
void put16(Packet& p, std::size_t at, std::uint16_t v) {
    p[at] = static_cast<std::uint8_t>(v & 0xFF);
    p[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put32(Packet& p, std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i)
        p[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}

/// Channel c of the VLP-16 fires at elevation -15 + c (c even) or c (c odd) degrees.
double nominalElevationDeg(int c) { return (c % 2 == 0) ? -15.0 + c : static_cast<double>(c); }

}  // namespace

Calibration Calibration::vlp16Nominal() {
    Calibration c;
    for (int i = 0; i < kChannels; ++i) c.elevation[i] = nominalElevationDeg(i) * kDeg;
    return c;
}

Calibration Calibration::vlp16() {
    Calibration c = vlp16Nominal();
    // VLP-16 user manual, table "Laser ID, vertical angle and vertical correction" [mm].
    constexpr std::array<double, kChannels> kVerticalMm = {
        11.2, -0.7, 9.7, -2.2, 8.1, -3.7, 6.6, -5.1, 5.1, -6.6, 3.7, -8.1, 2.2, -9.7, 0.7, -11.2};
    for (int i = 0; i < kChannels; ++i) c.vertical_offset[i] = kVerticalMm[i] * 1e-3;
    return c;
}

std::array<std::uint16_t, kChannels> Calibration::rings() const {
    std::array<int, kChannels> order{};
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(
        order.begin(), order.end(), [&](int a, int b) { return elevation[a] < elevation[b]; });
    std::array<std::uint16_t, kChannels> ring{};
    for (int r = 0; r < kChannels; ++r) ring[order[r]] = static_cast<std::uint16_t>(r);
    return ring;
}

PacketInfo packetInfo(const Packet& packet) {
    for (int b = 0; b < kBlocks; ++b) {
        const std::size_t at = static_cast<std::size_t>(b * kBlockSize);
        if (packet[at] != 0xFF || packet[at + 1] != 0xEE)
            throw std::invalid_argument("not a VLP-16 data packet: block " + std::to_string(b) +
                                        " flag is not 0xFFEE");
        if (u16(packet, at + 2) >= 36000)
            throw std::invalid_argument("VLP-16 packet: block " + std::to_string(b) +
                                        " azimuth out of range");
    }
    PacketInfo info;
    info.gps_us = u32(packet, 1200);
    const std::uint8_t mode = packet[1204];
    if (mode != 0x37 && mode != 0x38 && mode != 0x39)
        throw std::invalid_argument("VLP-16 packet: unknown return mode byte " +
                                    std::to_string(mode));
    info.mode = static_cast<ReturnMode>(mode);
    info.product = packet[1205];
    // 0x22 VLP-16 / Puck LITE, 0x24 Puck Hi-Res share the layout (the Hi-Res has other elevations,
    // given by the calibration).
    if (info.product != 0x22 && info.product != 0x24)
        throw std::invalid_argument("not a VLP-16 packet: product id " +
                                    std::to_string(info.product));
    return info;
}

std::uint16_t blockAzimuth(const Packet& packet, int block) {
    return u16(packet, static_cast<std::size_t>(block * kBlockSize + 2));
}

std::vector<core::LidarPoint> decodePackets(std::span<const Packet> packets,
                                            const Calibration& calibration,
                                            const DecodeOptions& options,
                                            DecodeStats* stats) {
    std::vector<core::LidarPoint> out;
    DecodeStats st;
    if (packets.empty()) {
        if (stats) *stats = st;
        return out;
    }
    out.reserve(packets.size() * kBlocks * kChannels * kFiringsPerBlock);
    const auto ring = calibration.rings();
    std::array<double, kChannels> cos_el{}, sin_el{};
    for (int c = 0; c < kChannels; ++c) {
        cos_el[c] = std::cos(calibration.elevation[c]);
        sin_el[c] = std::sin(calibration.elevation[c]);
    }
    const std::uint32_t t0_us = packetInfo(packets.front()).gps_us;
    const int firings = options.first_firing_only ? 1 : kFiringsPerBlock;
    // A return's azimuth is its block's plus a delta that depends only on the block's rotation
    // (`gap`, whole 0.01 deg units) and the return's firing, channel and azimuth offset. So the
    // point takes cos / sin of the block's azimuth (once a block) rotated by the delta's, kept per
    // gap value (the sensor turns at a steady rate, so a few values serve the whole turn): two
    // sincos a block instead of one a return. Against sincos of the summed angle this differs by
    // rounding only (a few 1e-16 relative; test Vlp16Decode.RotatedAzimuthMatchesTheDirectAngle).
    struct Delta {
        std::array<double, kFiringsPerBlock * kChannels> c, s;
    };
    std::unordered_map<int, Delta> deltas;
    const auto deltaFor = [&](double gap) -> const Delta& {
        const int key = static_cast<int>(std::lround(gap));
        auto [it, fresh] = deltas.try_emplace(key);
        if (fresh) {
            for (int f = 0; f < kFiringsPerBlock; ++f)
                for (int c = 0; c < kChannels; ++c) {
                    const double t_fire = c * kChannelTime + f * kFiringTime;
                    const double d = gap * t_fire / (2 * kFiringTime) * 0.01 * kDeg -
                                     calibration.azimuth_offset[c];
                    it->second.c[f * kChannels + c] = std::cos(d);
                    it->second.s[f * kChannels + c] = std::sin(d);
                }
        }
        return it->second;
    };

    for (std::size_t k = 0; k < packets.size(); ++k) {
        const Packet& p = packets[k];
        const PacketInfo info = packetInfo(p);
        // Packet time relative to the first packet; the counter wraps at the hour.
        const std::uint32_t dt_us = (info.gps_us + kUsPerHour - t0_us) % kUsPerHour;
        const double t_packet = dt_us * 1e-6;
        const bool dual = info.mode == ReturnMode::kDual;
        const int step = dual ? 2 : 1;  // blocks per azimuth
        double last_gap = 0;
        for (int b = 0; b < kBlocks; ++b) {
            if (dual) {
                // Dual mode: even blocks hold the last return, odd ones the strongest.
                const bool is_last = b % 2 == 0;
                if (is_last && !options.keep_last) continue;
                if (!is_last && !options.keep_strongest) continue;
            }
            const std::size_t at = static_cast<std::size_t>(b * kBlockSize);
            const double az = blockAzimuth(p, b);
            // Rotation between this block and the next azimuth (the last block reuses the one
            // before it, as the sensor turns at a steady rate).
            const int b_next = dual ? (b / 2) * 2 + 2 : b + 1;
            double gap = last_gap;
            if (b_next < kBlocks) {
                gap = blockAzimuth(p, b_next) - az;
                if (gap < 0) gap += 36000;
                last_gap = gap;
            } else if (b_next - step >= 0 && b_next - 2 * step >= 0) {
                gap = blockAzimuth(p, b_next - step) - blockAzimuth(p, b_next - 2 * step);
                if (gap < 0) gap += 36000;
            }
            const int seq0 = dual ? (b / 2) * 2 : 2 * b;  // firing sequence index in the packet
            const double a_block = az * 0.01 * kDeg;
            const double cos_b = std::cos(a_block), sin_b = std::sin(a_block);
            const Delta& delta = deltaFor(gap);
            for (int f = 0; f < firings; ++f) {
                for (int c = 0; c < kChannels; ++c) {
                    const std::size_t r_at =
                        at + 4 + static_cast<std::size_t>((f * kChannels + c) * 3);
                    const std::uint16_t raw = u16(p, r_at);
                    ++st.returns;
                    if (raw == 0) continue;
                    ++st.nonzero;
                    if (dual && b % 2 == 1 && options.keep_last) {
                        // Same return in both blocks: keep it once.
                        const std::size_t l_at = r_at - kBlockSize;
                        if (u16(p, l_at) == raw && p[l_at + 2] == p[r_at + 2]) continue;
                    }
                    const double range = raw * kDistanceUnit + calibration.distance_offset[c];
                    if (range < options.min_range || range > options.max_range) continue;
                    const double t_fire = c * kChannelTime + f * kFiringTime;
                    const std::size_t k = static_cast<std::size_t>(f * kChannels + c);
                    // cos / sin of a = a_block + delta
                    const double cos_a = cos_b * delta.c[k] - sin_b * delta.s[k];
                    const double sin_a = sin_b * delta.c[k] + cos_b * delta.s[k];
                    const double xy = range * cos_el[c];
                    core::LidarPoint pt;
                    pt.x = static_cast<float>(xy * cos_a);
                    pt.y = static_cast<float>(-xy * sin_a);
                    pt.z = static_cast<float>(range * sin_el[c] + calibration.vertical_offset[c]);
                    pt.intensity = p[r_at + 2];
                    pt.time = static_cast<float>(t_packet + seq0 * kFiringTime + t_fire);
                    pt.ring = ring[c];
                    out.push_back(pt);
                    ++st.kept;
                }
            }
        }
    }
    if (stats) *stats = st;
    return out;
}

std::vector<Packet> encodePackets(std::span<const Firing> firings, ReturnMode mode) {
    if (mode == ReturnMode::kDual)
        throw std::invalid_argument("encodePackets: dual return mode is not supported");
    constexpr std::size_t kPerPacket = kBlocks * kFiringsPerBlock;
    std::vector<Packet> out;
    out.reserve((firings.size() + kPerPacket - 1) / kPerPacket);
    for (std::size_t first = 0; first < firings.size(); first += kPerPacket) {
        Packet p{};
        for (int b = 0; b < kBlocks; ++b) {
            const std::size_t at = static_cast<std::size_t>(b * kBlockSize);
            p[at] = 0xFF;
            p[at + 1] = 0xEE;
            const std::size_t i0 = first + static_cast<std::size_t>(b * kFiringsPerBlock);
            // Padding blocks continue the rotation of the last real firings (so that the
            // decoder's azimuth interpolation of the last real block stays right).
            const std::size_t n = firings.size();
            double azimuth = firings[std::min(i0, n - 1)].azimuth;
            if (i0 >= n && n >= 2)
                azimuth +=
                    static_cast<double>(i0 - (n - 1)) *
                    std::remainder(firings[n - 1].azimuth - firings[n - 2].azimuth, 2 * M_PI);
            double deg = azimuth / kDeg;
            deg = std::fmod(deg, 360.0);
            if (deg < 0) deg += 360.0;
            put16(p, at + 2, static_cast<std::uint16_t>(std::lround(deg * 100.0) % 36000));
            for (int f = 0; f < kFiringsPerBlock; ++f) {
                const std::size_t i = i0 + static_cast<std::size_t>(f);
                if (i >= firings.size()) continue;
                for (int c = 0; c < kChannels; ++c) {
                    const std::size_t r_at =
                        at + 4 + static_cast<std::size_t>((f * kChannels + c) * 3);
                    const double r = firings[i].range[c];
                    const long counts =
                        std::isfinite(r) && r > 0 ? std::lround(r / kDistanceUnit) : 0;
                    put16(p, r_at, counts > 65535 ? 0 : static_cast<std::uint16_t>(counts));
                    p[r_at + 2] = firings[i].intensity[c];
                }
            }
        }
        const double t = firings[first].time;
        const double us = std::fmod(std::round(t * 1e6), static_cast<double>(kUsPerHour));
        put32(p, 1200, static_cast<std::uint32_t>(us < 0 ? us + kUsPerHour : us));
        p[1204] = static_cast<std::uint8_t>(mode);
        p[1205] = kProductVlp16;
        out.push_back(p);
    }
    return out;
}

double resolveTopOfHour(std::uint32_t us_past_hour, double approx_unix_time) {
    const double hour = std::floor(approx_unix_time / 3600.0) * 3600.0;
    double t = hour + us_past_hour * 1e-6;
    if (t - approx_unix_time > 1800.0) t -= 3600.0;
    if (approx_unix_time - t > 1800.0) t += 3600.0;
    return t;
}

}  // namespace coopmap::io::vlp16
