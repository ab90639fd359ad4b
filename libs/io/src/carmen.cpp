// SPDX-License-Identifier: BSD-3-Clause
// CARMEN log lines (carmen/src/logger):
//   FLASER n r_1..r_n x y theta odom_x odom_y odom_theta ipc_timestamp ipc_hostname
//   logger_timestamp ROBOTLASER1 type start_angle fov resolution max_range accuracy remission_mode
//   n r_1..r_n
//       m rem_1..rem_m laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv fwd side
//       turn_axis ipc_timestamp ipc_hostname logger_timestamp
//   ODOM x y theta tv rv accel ipc_timestamp ipc_hostname logger_timestamp
#include "coopmap/io/carmen.h"

#include <bzlib.h>
#include <coopmap/io/rawlog.h>
#include <coopmap/io/tum.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/system/datetime.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace coopmap::io {

struct LineReader::Impl {
    gzFile gz = nullptr;
    FILE* file = nullptr;
    BZFILE* bz = nullptr;
    ~Impl() {
        if (gz) gzclose(gz);
        if (bz) {
            int e;
            BZ2_bzReadClose(&e, bz);
        }
        if (file) std::fclose(file);
    }
};

LineReader::LineReader(const std::filesystem::path& path)
    : impl_(std::make_unique<Impl>()), path_(path) {
    unsigned char magic[3] = {0, 0, 0};
    {
        std::ifstream f(path, std::ios::binary);
        if (!f) throw std::runtime_error(path.string() + ": cannot open");
        f.read(reinterpret_cast<char*>(magic), 3);
    }
    if (magic[0] == 'B' && magic[1] == 'Z' && magic[2] == 'h') {
        impl_->file = std::fopen(path.c_str(), "rb");
        int e = 0;
        if (impl_->file) impl_->bz = BZ2_bzReadOpen(&e, impl_->file, 0, 0, nullptr, 0);
        if (!impl_->bz) throw std::runtime_error(path.string() + ": cannot open bzip2 stream");
    } else {
        // zlib reads plain files transparently.
        impl_->gz = gzopen(path.c_str(), "rb");
        if (!impl_->gz) throw std::runtime_error(path.string() + ": cannot open");
    }
}

LineReader::~LineReader() = default;

bool LineReader::fill() {
    if (eof_) return false;
    char chunk[1 << 16];
    int n = 0;
    if (impl_->gz) {
        n = gzread(impl_->gz, chunk, sizeof(chunk));
        if (n < 0) {
            int err;
            const char* msg = gzerror(impl_->gz, &err);
            throw std::runtime_error(path_.string() + ": line " + std::to_string(line_no_ + 1) +
                                     ": corrupt gzip stream (" + msg + ")");
        }
        if (n == 0) {
            // A gzip stream that stops before its trailer reads as a short file: say so.
            int err;
            gzerror(impl_->gz, &err);
            if (err != Z_OK && err != Z_STREAM_END)
                throw std::runtime_error(path_.string() + ": line " + std::to_string(line_no_ + 1) +
                                         ": truncated gzip stream");
        }
    } else {
        if (!impl_->bz) {
            eof_ = true;
            return false;
        }
        int e = BZ_OK;
        n = BZ2_bzRead(&e, impl_->bz, chunk, sizeof(chunk));
        if (e == BZ_STREAM_END) {
            // Concatenated bzip2 streams: reopen on the unused bytes.
            void* unused = nullptr;
            int n_unused = 0;
            BZ2_bzReadGetUnused(&e, impl_->bz, &unused, &n_unused);
            std::string rest(static_cast<char*>(unused), static_cast<std::size_t>(n_unused));
            BZ2_bzReadClose(&e, impl_->bz);
            impl_->bz = nullptr;
            if (!rest.empty() || std::fgetc(impl_->file) != EOF) {
                if (rest.empty()) std::fseek(impl_->file, -1, SEEK_CUR);
                impl_->bz = BZ2_bzReadOpen(&e,
                                           impl_->file,
                                           0,
                                           0,
                                           rest.empty() ? nullptr : rest.data(),
                                           static_cast<int>(rest.size()));
            }
            if (!impl_->bz) {
                impl_->bz = nullptr;
                eof_ = n <= 0;
            }
        } else if (e != BZ_OK) {
            throw std::runtime_error(
                path_.string() + ": line " + std::to_string(line_no_ + 1) +
                (e == BZ_UNEXPECTED_EOF ? ": truncated bzip2 stream" : ": corrupt bzip2 stream"));
        }
        if (!impl_->bz && n <= 0) {
            eof_ = true;
            return false;
        }
    }
    if (n <= 0) {
        eof_ = true;
        return false;
    }
    buf_.erase(0, pos_);
    pos_ = 0;
    buf_.append(chunk, static_cast<std::size_t>(n));
    return true;
}

bool LineReader::getline(std::string& line) {
    while (true) {
        const auto nl = buf_.find('\n', pos_);
        if (nl != std::string::npos) {
            line.assign(buf_, pos_, nl - pos_);
            if (!line.empty() && line.back() == '\r') line.pop_back();
            pos_ = nl + 1;
            ++line_no_;
            return true;
        }
        if (!fill()) {
            if (pos_ >= buf_.size()) return false;
            line.assign(buf_, pos_, std::string::npos);
            pos_ = buf_.size();
            ++line_no_;
            return true;
        }
    }
}

// ---------------------------------------------------------------------------------------------
namespace {

/// Whitespace tokens of a line, parsed on demand; errors name file and line.
struct Tokens {
    std::vector<std::string_view> tok;
    const LineReader& src;
    std::size_t i = 1;

    Tokens(const std::string& line, const LineReader& r) : src(r) {
        std::size_t p = 0;
        while (p < line.size()) {
            while (p < line.size() && (line[p] == ' ' || line[p] == '\t')) ++p;
            const std::size_t b = p;
            while (p < line.size() && line[p] != ' ' && line[p] != '\t') ++p;
            if (p > b) tok.emplace_back(line.data() + b, p - b);
        }
    }
    [[noreturn]] void fail(const std::string& what) const {
        throw std::runtime_error(src.path().string() + ":" + std::to_string(src.lineNumber()) +
                                 ": " + std::string(tok.empty() ? "" : tok[0]) + ": " + what);
    }
    double num() {
        if (i >= tok.size()) fail("line ends early (field " + std::to_string(i) + ")");
        const std::string s(tok[i++]);
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (end == s.c_str() || *end != '\0' || !std::isfinite(v)) fail("bad number '" + s + "'");
        return v;
    }
    std::size_t count(std::size_t max) {
        const double v = num();
        if (v < 0 || v > static_cast<double>(max) || v != std::floor(v))
            fail("bad count " + std::to_string(v));
        return static_cast<std::size_t>(v);
    }
    void skip(std::size_t n) {
        if (i + n > tok.size()) fail("line ends early");
        i += n;
    }
};

constexpr std::size_t kMaxBeams = 100000;

}  // namespace

CarmenReader::CarmenReader(const std::filesystem::path& path) : lines_(path) {}

std::optional<CarmenMessage> CarmenReader::next() {
    std::string line;
    while (lines_.getline(line)) {
        if (line.empty() || line[0] == '#') continue;
        Tokens t(line, lines_);
        if (t.tok.empty()) continue;
        const std::string_view kind = t.tok[0];
        if (kind == "FLASER" || kind == "RLASER") {
            CarmenScan s;
            s.kind = std::string(kind);
            s.line = lines_.lineNumber();
            const std::size_t n = t.count(kMaxBeams);
            s.ranges.resize(n);
            for (auto& r : s.ranges) r = static_cast<float>(t.num());
            const double x = t.num(), y = t.num(), th = t.num();
            const double ox = t.num(), oy = t.num(), oth = t.num();
            s.laser_pose = {x, y, th};
            s.odom_pose = {ox, oy, oth};
            s.timestamp = t.num();
            return s;
        }
        if (kind == "ROBOTLASER1") {
            CarmenScan s;
            s.kind = "ROBOTLASER1";
            s.line = lines_.lineNumber();
            t.skip(1);  // laser type
            s.start_angle = t.num();
            s.fov = t.num();
            t.skip(1);  // angular resolution
            s.max_range = t.num();
            t.skip(2);  // accuracy, remission mode
            const std::size_t n = t.count(kMaxBeams);
            s.ranges.resize(n);
            for (auto& r : s.ranges) r = static_cast<float>(t.num());
            t.skip(t.count(kMaxBeams));  // remissions
            const double x = t.num(), y = t.num(), th = t.num();
            const double rx = t.num(), ry = t.num(), rth = t.num();
            s.laser_pose = {x, y, th};
            s.odom_pose = {rx, ry, rth};
            t.skip(5);  // tv rv forward_safety side_safety turn_axis
            s.timestamp = t.num();
            return s;
        }
        if (kind == "ODOM") {
            CarmenOdom o;
            o.line = lines_.lineNumber();
            const double x = t.num(), y = t.num(), th = t.num();
            o.pose = {x, y, th};
            o.tv = t.num();
            t.skip(2);  // rv accel
            o.timestamp = t.num();
            return o;
        }
        if (kind == "NEFF") {
            saw_neff_ = true;
        } else if (kind == "PARAM" && t.tok.size() >= 3 && t.tok[1] == "robot_frontlaser_offset") {
            t.i = 2;
            front_offset_ = t.num();
        }
    }
    return std::nullopt;
}

namespace {
CarmenLogInfo inspect(const std::filesystem::path& path,
                      std::vector<double>* scan_t,
                      std::vector<double>* odom_t) {
    CarmenLogInfo info;
    CarmenReader r(path);
    double prev = -1e300;
    while (auto m = r.next()) {
        if (const auto* s = std::get_if<CarmenScan>(&*m)) {
            if (info.scans == 0) {
                info.beams_min = info.beams_max = s->ranges.size();
                info.t_first = s->timestamp;
            }
            ++info.scans;
            info.beams_min = std::min(info.beams_min, s->ranges.size());
            info.beams_max = std::max(info.beams_max, s->ranges.size());
            for (float v : s->ranges) {
                if (v > info.max_reading) {
                    info.max_reading = v;
                    info.max_readings = 0;
                }
                if (v == static_cast<float>(info.max_reading)) ++info.max_readings;
            }
            if (s->timestamp < prev) ++info.scan_time_steps_back;
            if (scan_t) scan_t->push_back(s->timestamp);
            prev = s->timestamp;
            info.t_last = s->timestamp;
        } else {
            ++info.odometry;
            if (odom_t) odom_t->push_back(std::get<CarmenOdom>(*m).timestamp);
        }
    }
    info.corrected = r.sawNeff() || path.filename().string().find("corrected") != std::string::npos;
    return info;
}
}  // namespace

CarmenLogInfo inspectCarmenLog(const std::filesystem::path& path) {
    return inspect(path, nullptr, nullptr);
}

std::size_t repairTimestamps(std::vector<double>& t) {
    // Late stamps (a message stamped after messages that follow it) are the logger's error:
    // pull every stamp down to the earliest later one (suffix minimum), then spread each run of
    // pulled-down stamps evenly between its unchanged neighbours.
    const std::size_t n = t.size();
    if (n < 2) return 0;
    const std::vector<double> orig = t;
    for (std::size_t i = n - 1; i-- > 0;) t[i] = std::min(t[i], t[i + 1]);
    std::size_t changed = 0;
    for (std::size_t a = 0; a < n;) {
        if (t[a] == orig[a]) {
            ++a;
            continue;
        }
        std::size_t b = a;
        while (b + 1 < n && t[b + 1] != orig[b + 1]) ++b;
        // [a, b] changed; b + 1 is unchanged (the suffix minimum comes from an unchanged stamp).
        const double right = b + 1 < n ? t[b + 1] : t[b];
        const double left = a > 0 ? t[a - 1] : right;
        const double m = static_cast<double>(b - a + 2);
        for (std::size_t k = a; k <= b; ++k)
            t[k] = left + (right - left) * static_cast<double>(k - a + 1) / m;
        changed += b - a + 1;
        a = b + 1;
    }
    return changed;
}

std::filesystem::path truthPathFor(const std::filesystem::path& rawlog) {
    auto p = rawlog;
    if (p.extension() == ".rawlog") p.replace_extension();
    p += ".gt.tum";
    return p;
}

CarmenReport convertCarmen(const std::filesystem::path& in,
                           const std::filesystem::path& out,
                           const CarmenParams& params,
                           const core::ProgressFn& progress) {
    params.validate();
    CarmenReport rep;
    std::vector<double> scan_t, odom_t;
    rep.info = inspect(in, &scan_t, &odom_t);
    if (rep.info.scans == 0) throw std::runtime_error(in.string() + ": no laser scans in this log");
    rep.no_return_range =
        params.no_return_range > 0 ? params.no_return_range : rep.info.max_reading;
    rep.timestamps_repaired = repairTimestamps(scan_t);
    rep.odometry_timestamps_repaired = repairTimestamps(odom_t);
    const bool corrected = rep.info.corrected;

    RawlogWriter writer(out);
    core::Trajectory truth;
    CarmenReader r(in);
    std::size_t k_scan = 0, k_odom = 0;
    std::optional<mrpt::poses::CPose2D> last_raw_odom;  // ODOM pose as read
    mrpt::poses::CPose2D odom;                          // ... as written (re-integrated)
    while (auto m = r.next()) {
        if (auto* s = std::get_if<CarmenScan>(&*m)) {
            const double t = scan_t[k_scan++];
            const double offset = r.frontLaserOffset().value_or(params.laser_x);
            const bool rear = s->kind == "RLASER";
            double fov = s->fov > 0 ? s->fov : params.aperture_deg * M_PI / 180.0;
            const double yaw =
                (s->fov > 0 ? s->start_angle + 0.5 * s->fov : 0.0) + (rear ? M_PI : 0.0);
            // The laser pose CARMEN writes (its heading: the laser's axis).
            const mrpt::poses::CPose3D T_robot_laser(rear ? -offset : offset, 0, 0, yaw, 0, 0);
            double beams_yaw = 0;  // of the beams' middle against the laser's axis
            if (s->fov <= 0 && params.flaser_carmen_angles && s->ranges.size() > 1) {
                // CARMEN: beam i at -fov/2 + i fov/N, so the N beams cover fov - fov/N and
                // their middle is half a step right of the laser's axis.
                const double step = fov / static_cast<double>(s->ranges.size());
                fov -= step;
                beams_yaw = -0.5 * step;
            }
            auto obs = mrpt::obs::CObservation2DRangeScan::Create();
            obs->timestamp = mrpt::Clock::fromDouble(t);
            obs->sensorLabel = rear ? std::string("RLASER") : params.laser_label;
            obs->sensorPose = T_robot_laser + mrpt::poses::CPose3D(0, 0, 0, beams_yaw, 0, 0);
            obs->aperture = static_cast<float>(fov);
            obs->rightToLeft = true;
            const double no_return = s->max_range > 0 ? std::min(s->max_range, rep.no_return_range)
                                                      : rep.no_return_range;
            obs->maxRange = static_cast<float>(no_return);
            obs->resizeScan(s->ranges.size());
            for (std::size_t i = 0; i < s->ranges.size(); ++i) {
                const float v = s->ranges[i];
                obs->setScanRange(i, v);
                obs->setScanRangeValidity(i, v > 0 && v < no_return - 1e-3);
            }
            writer.write(*obs);
            ++rep.scans_written;
            if (corrected && !rear) {
                // The x y theta fields of a corrected log are the corrected laser poses.
                const mrpt::poses::CPose3D T_world_laser(
                    s->laser_pose.x(), s->laser_pose.y(), 0, s->laser_pose.phi(), 0, 0);
                truth.push_back(t, T_world_laser + (-T_robot_laser));
            }
            if (rep.scans_written % 500 == 0)
                core::report(progress, rep.scans_written, rep.info.scans, "CARMEN scans");
        } else {
            const auto& o = std::get<CarmenOdom>(*m);
            const double t = odom_t[k_odom++];
            if (corrected) continue;  // no odometry in a corrected log (data README)
            auto obs = mrpt::obs::CObservationOdometry::Create();
            obs->timestamp = mrpt::Clock::fromDouble(t);
            obs->sensorLabel = "ODOMETRY";
            if (params.odometry_reverse_by_velocity) {
                if (last_raw_odom) {
                    auto inc = o.pose - *last_raw_odom;
                    if (o.tv < -params.reverse_min_speed && inc.x() > 0) {
                        inc = mrpt::poses::CPose2D(-inc.x(), -inc.y(), inc.phi());
                        ++rep.odometry_reversed;
                    }
                    odom = odom + inc;
                } else {
                    odom = o.pose;
                }
                last_raw_odom = o.pose;
                obs->odometry = odom;
            } else {
                obs->odometry = o.pose;
            }
            writer.write(*obs);
            ++rep.odometry_written;
        }
    }
    if (corrected) {
        rep.truth_path = truthPathFor(out);
        rep.truth_poses = truth.size();
        saveTum(rep.truth_path, truth);
    }
    writer.commit();
    return rep;
}

}  // namespace coopmap::io
