// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/io/info.h"

#include <coopmap/io/carmen.h>
#include <coopmap/io/convert.h>
#include <coopmap/io/pcap.h>
#include <coopmap/io/rawlog.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>

namespace coopmap::io {

double SensorSummary::rate() const {
    return count > 1 && duration() > 0 ? static_cast<double>(count - 1) / duration() : 0.0;
}

namespace {

/// Accumulates one label.
struct Acc {
    SensorSummary s;
    std::vector<std::size_t> points;
    void add(double t, std::optional<std::size_t> n) {
        if (s.count == 0) s.t_first = s.t_last = t;
        ++s.count;
        s.t_first = std::min(s.t_first, t);
        s.t_last = std::max(s.t_last, t);
        if (n) points.push_back(*n);
    }
    SensorSummary done() {
        if (!points.empty()) {
            s.has_points = true;
            std::sort(points.begin(), points.end());
            s.points_min = points.front();
            s.points_max = points.back();
            s.points_median = points[points.size() / 2];
        }
        return s;
    }
};

struct Table {
    std::map<std::string, Acc> by_label;
    std::vector<std::string> order;
    Acc& at(const std::string& label, const std::string& kind) {
        auto [it, fresh] = by_label.try_emplace(label + "\x1f" + kind);
        if (fresh) {
            it->second.s.label = label;
            it->second.s.kind = kind;
            order.push_back(it->first);
        }
        return it->second;
    }
    std::vector<SensorSummary> done() {
        std::vector<SensorSummary> out;
        for (const auto& k : order) out.push_back(by_label[k].done());
        return out;
    }
};

std::size_t validPoints(const core::ScanFrame& s) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < s.ranges.size(); ++i) n += (i >= s.valid.size() || s.valid[i]);
    return n;
}

}  // namespace

RecordingSummary summarizeRecording(const std::filesystem::path& path,
                                    const Vlp16Params& vlp16,
                                    const CarmenParams& carmen,
                                    const core::ProgressFn& progress) {
    RecordingSummary out;
    out.path = path;
    Table table;
    switch (detectFormat(path)) {
        case InputFormat::kRawlog: {
            out.format = "rawlog";
            RawlogReadOptions opts;
            opts.calibration = vlp16.calibration();
            opts.decode = vlp16.decodeOptions();
            RawlogReader r(path, opts);
            std::size_t n = 0;
            while (auto s = r.next()) {
                std::optional<std::size_t> pts;
                if (const auto* f = std::get_if<core::LidarFrame>(&s->data)) pts = f->points.size();
                if (const auto* f = std::get_if<core::ScanFrame>(&s->data)) pts = validPoints(*f);
                auto& acc = table.at(s->sensor_label, s->mrpt_class);
                acc.s.is_imu = std::holds_alternative<core::ImuSample>(s->data);
                acc.add(s->timestamp, pts);
                if (++n % 1000 == 0) core::report(progress, n, 0, "rawlog objects");
            }
            for (const auto& [cls, k] : r.skipped())
                out.notes.push_back("skipped " + std::to_string(k) + " " + cls +
                                    " (not a LiDAR, scan, IMU or odometry observation)");
            break;
        }
        case InputFormat::kPcap: {
            out.format = "pcap (VLP-16)";
            Vlp16TurnReader r(path);
            const auto cal = vlp16.calibration();
            const auto opts = vlp16.decodeOptions();
            std::size_t full = 0;
            while (auto t = r.next()) {
                vlp16::DecodeStats st;
                (void)vlp16::decodePackets(t->packets, cal, opts, &st);
                table.at("VLP16", "VLP-16 turn").add(t->timestamp, st.kept);
                full += t->complete;
            }
            out.notes.push_back(std::to_string(r.packetsRead()) + " VLP-16 data packets, " +
                                std::to_string(full) + " full turns; " +
                                std::to_string(r.datagramsSkipped()) + " other UDP datagrams");
            break;
        }
        case InputFormat::kCarmen: {
            const auto info = inspectCarmenLog(path);
            out.format = info.corrected ? "CARMEN corrected (poses = ground truth, no odometry)"
                                        : "CARMEN raw";
            const double no_return =
                carmen.no_return_range > 0 ? carmen.no_return_range : info.max_reading;
            CarmenReader r(path);
            while (auto m = r.next()) {
                if (const auto* s = std::get_if<CarmenScan>(&*m)) {
                    std::size_t n = 0;
                    const double lim =
                        s->max_range > 0 ? std::min(s->max_range, no_return) : no_return;
                    for (float v : s->ranges) n += (v > 0 && v < lim - 1e-3);
                    table.at(s->kind == "RLASER" ? "RLASER" : carmen.laser_label, s->kind)
                        .add(s->timestamp, n);
                } else {
                    table.at("ODOMETRY", info.corrected ? "ODOM (not converted)" : "ODOM")
                        .add(std::get<CarmenOdom>(*m).timestamp, {});
                }
            }
            char buf[200];
            std::snprintf(buf,
                          sizeof buf,
                          "%zu-%zu beams a scan over %.0f deg; no return at >= %.2f m "
                          "(%zu readings); %zu scans stamped earlier than the one before",
                          info.beams_min,
                          info.beams_max,
                          carmen.aperture_deg,
                          no_return,
                          info.max_readings,
                          info.scan_time_steps_back);
            out.notes.push_back(buf);
            break;
        }
        default:
            throw std::runtime_error(
                path.string() + ": unknown format (expected .rawlog, .pcap, .clf/.log[.gz|.bz2])");
    }
    out.sensors = table.done();
    return out;
}

std::string formatSummary(const RecordingSummary& s) {
    std::ostringstream os;
    os << s.path.string() << ": " << s.format << '\n';
    char buf[400];
    std::snprintf(buf,
                  sizeof buf,
                  "  %-12s %-28s %8s %9s %10s  %s\n",
                  "label",
                  "class",
                  "count",
                  "rate[Hz]",
                  "duration[s]",
                  "points/frame min/median/max");
    os << buf;
    double imu_rate = -1;
    for (const auto& x : s.sensors) {
        std::string pts = "-";
        if (x.has_points)
            pts = std::to_string(x.points_min) + " / " + std::to_string(x.points_median) + " / " +
                  std::to_string(x.points_max);
        std::snprintf(buf,
                      sizeof buf,
                      "  %-12s %-28s %8zu %9.3f %10.3f  %s\n",
                      x.label.c_str(),
                      x.kind.c_str(),
                      x.count,
                      x.rate(),
                      x.duration(),
                      pts.c_str());
        os << buf;
        if (x.is_imu) imu_rate = std::max(imu_rate, x.rate());
    }
    if (imu_rate >= 0) {
        std::snprintf(buf, sizeof buf, "  IMU rate: %.3f Hz\n", imu_rate);
        os << buf;
    } else {
        os << "  IMU: none\n";
    }
    for (const auto& n : s.notes) os << "  note: " << n << '\n';
    return os.str();
}

}  // namespace coopmap::io
