// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/io/split.h"

#include <coopmap/core/atomic_file.h>
#include <coopmap/core/trajectory.h>
#include <coopmap/io/carmen.h>
#include <coopmap/io/convert.h>
#include <coopmap/io/rawlog.h>
#include <coopmap/io/tum.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservationIMU.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationRotatingScan.h>
#include <mrpt/obs/CObservationVelodyneScan.h>
#include <mrpt/system/datetime.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <unordered_map>

namespace coopmap::io {
namespace {
using mrpt::obs::CObservation;
using mrpt::poses::CPose3D;

double parseBound(const std::string& s, bool& by_time, const std::string& whole) {
    std::string v = s;
    if (!v.empty() && v.back() == 's') {
        by_time = true;
        v.pop_back();
    }
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !(x >= 0))
        throw std::invalid_argument("bad range bound '" + s + "' in '" + whole + "'");
    return x;
}

bool isFrame(const CObservation& o) {
    return dynamic_cast<const mrpt::obs::CObservation2DRangeScan*>(&o) ||
           dynamic_cast<const mrpt::obs::CObservationVelodyneScan*>(&o) ||
           dynamic_cast<const mrpt::obs::CObservationPointCloud*>(&o) ||
           dynamic_cast<const mrpt::obs::CObservationRotatingScan*>(&o);
}

/// FNV-1a over the float bit patterns of the readings.
std::uint64_t readingsHash(const float* r, std::size_t n) {
    std::uint64_t h = 1469598103934665603ull;
    for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t b;
        std::memcpy(&b, &r[i], 4);
        for (int k = 0; k < 4; ++k) {
            h ^= (b >> (8 * k)) & 0xFF;
            h *= 1099511628211ull;
        }
    }
    return h ^ n;
}

std::uint64_t scanHash(const CObservation& o) {
    const auto* s = dynamic_cast<const mrpt::obs::CObservation2DRangeScan*>(&o);
    if (!s || s->getScanSize() == 0) return 0;
    return readingsHash(&s->getScanRange(0), s->getScanSize());
}

nlohmann::json poseJson(const CPose3D& p) {
    Eigen::Quaterniond q(p.getRotationMatrix().asEigen());
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    return nlohmann::json::array({p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()});
}

struct Frame {
    double t = 0;
    std::uint64_t hash = 0;
    std::optional<CPose3D> truth;  // T_world_robot
    CPose3D T_robot_sensor;        // the primary sensor's pose on the robot
};

}  // namespace

std::vector<SplitRange> parseRanges(const std::string& text) {
    std::vector<SplitRange> out;
    std::size_t p = 0;
    while (p <= text.size()) {
        const auto comma = text.find(',', p);
        const std::string item =
            text.substr(p, comma == std::string::npos ? std::string::npos : comma - p);
        const auto colon = item.find(':');
        if (colon == std::string::npos)
            throw std::invalid_argument("range '" + item + "' is not A:B (in '" + text + "')");
        SplitRange r;
        bool ta = false, tb = false;
        r.a = parseBound(item.substr(0, colon), ta, text);
        const std::string b = item.substr(colon + 1);
        if (!b.empty()) r.b = parseBound(b, tb, text);
        if (!b.empty() && ta != tb)
            throw std::invalid_argument("range '" + item + "' mixes frames and seconds");
        r.by_time = ta || tb;
        if (!r.by_time &&
            (r.a != std::floor(r.a) || (std::isfinite(r.b) && r.b != std::floor(r.b))))
            throw std::invalid_argument("range '" + item +
                                        "': frame indices must be integers "
                                        "(add 's' for seconds)");
        if (!(r.b > r.a)) throw std::invalid_argument("range '" + item + "' is empty");
        out.push_back(r);
        if (comma == std::string::npos) break;
        p = comma + 1;
    }
    if (out.empty()) throw std::invalid_argument("no ranges given");
    return out;
}

SplitReport splitRecording(const std::filesystem::path& in,
                           const std::filesystem::path& out_dir,
                           const SplitOptions& options,
                           const core::ProgressFn& progress) {
    namespace fs = std::filesystem;
    if (options.ranges.empty()) throw std::invalid_argument("split: no ranges given");
    fs::create_directories(out_dir);
    SplitReport rep;

    // A CARMEN input is converted first (its corrected poses, if any, become the truth file).
    fs::path rawlog = in;
    fs::path own_truth;
    struct TempFiles {
        std::vector<fs::path> files;
        ~TempFiles() {
            std::error_code ec;
            for (const auto& f : files) fs::remove(f, ec);
        }
    } temps;
    const InputFormat fmt = detectFormat(in);
    if (fmt == InputFormat::kCarmen) {
        rawlog = out_dir / ".split_input.rawlog";
        temps.files = {rawlog, truthPathFor(rawlog)};
        const auto c = convertCarmen(in, rawlog, options.carmen, progress);
        if (c.truth_poses) own_truth = c.truth_path;
    } else if (fmt == InputFormat::kRawlog) {
        if (fs::exists(truthPathFor(in))) own_truth = truthPathFor(in);
    } else {
        throw std::runtime_error(in.string() + ": split reads rawlogs and CARMEN logs");
    }

    // Pass 1: the primary frames.
    std::vector<Frame> frames;
    {
        RawlogReader r(rawlog);
        while (auto o = r.nextObservation()) {
            if (!isFrame(*o)) continue;
            if (rep.primary_label.empty() &&
                (options.label.empty() || o->sensorLabel == options.label))
                rep.primary_label = o->sensorLabel;
            if (o->sensorLabel != rep.primary_label) continue;
            CPose3D T_robot_sensor;
            o->getSensorPose(T_robot_sensor);
            frames.push_back(
                {mrpt::Clock::toDouble(o->timestamp), scanHash(*o), {}, T_robot_sensor});
        }
    }
    if (frames.empty())
        throw std::runtime_error(
            in.string() + ": no LiDAR frames or scans" +
            (options.label.empty() ? "" : " labelled '" + options.label + "'"));
    rep.frames_total = frames.size();

    // Ground truth per frame.
    const fs::path truth = options.truth.empty() ? own_truth : options.truth;
    if (!truth.empty()) {
        if (detectFormat(truth) == InputFormat::kCarmen) {
            // Corrected scans are raw scans with identical readings (data README): match in order.
            rep.truth_source = truth.filename().string() + " (matched by identical readings)";
            std::unordered_map<std::uint64_t, std::deque<std::size_t>> by_hash;
            for (std::size_t i = 0; i < frames.size(); ++i) by_hash[frames[i].hash].push_back(i);
            CarmenReader cr(truth);
            std::size_t last = 0;
            bool any = false;
            while (auto m = cr.next()) {
                const auto* s = std::get_if<CarmenScan>(&*m);
                if (!s || s->kind == "RLASER" || s->ranges.empty()) continue;
                auto it = by_hash.find(readingsHash(s->ranges.data(), s->ranges.size()));
                if (it == by_hash.end()) continue;
                auto& q = it->second;
                while (!q.empty() && any && q.front() <= last) q.pop_front();
                if (q.empty()) continue;
                const std::size_t i = q.front();
                q.pop_front();
                const double off = cr.frontLaserOffset().value_or(options.carmen.laser_x);
                frames[i].truth =
                    CPose3D(s->laser_pose.x(), s->laser_pose.y(), 0, s->laser_pose.phi(), 0, 0) +
                    CPose3D(-off, 0, 0, 0, 0, 0);
                last = i;
                any = true;
            }
        } else {
            rep.truth_source = options.truth.empty() && fmt == InputFormat::kCarmen
                                   ? in.filename().string() + " (its own corrected poses)"
                                   : truth.filename().string() + " (TUM, by time)";
            const auto gt = loadTum(truth);
            for (auto& f : frames) {
                // Exact stamps first (a converted corrected log), else interpolation.
                const auto it = std::lower_bound(
                    gt.begin(), gt.end(), f.t, [](const core::StampedPose& p, double t) {
                        return p.t < t;
                    });
                if (it != gt.end() && std::abs(it->t - f.t) < 1e-6)
                    f.truth = it->pose;
                else
                    f.truth = gt.interpolate(f.t, options.truth_max_gap);
            }
        }
        for (const auto& f : frames) rep.frames_with_truth += f.truth.has_value();
        if (rep.frames_with_truth == 0)
            throw std::runtime_error(truth.string() + ": no ground-truth pose matches a frame of " +
                                     in.string());
    }

    // Robots: resolve ranges to frame indices, snap starts to a frame with a true pose.
    const double t0 = frames.front().t;
    for (std::size_t k = 0; k < options.ranges.size(); ++k) {
        const auto& r = options.ranges[k];
        SplitRobot robot;
        robot.name = "robot_" + std::to_string(k + 1);
        std::size_t a, b;
        if (r.by_time) {
            auto idx = [&](double s) {
                return static_cast<std::size_t>(
                    std::lower_bound(frames.begin(),
                                     frames.end(),
                                     t0 + s,
                                     [](const Frame& f, double t) { return f.t < t; }) -
                    frames.begin());
            };
            a = idx(r.a);
            b = std::isfinite(r.b) ? idx(r.b) : frames.size();
        } else {
            a = static_cast<std::size_t>(r.a);
            b = std::isfinite(r.b) ? std::min(frames.size(), static_cast<std::size_t>(r.b))
                                   : frames.size();
        }
        robot.requested_first = a;
        if (rep.frames_with_truth > 0)
            while (a < b && !frames[a].truth) ++a;
        if (a >= b)
            throw std::invalid_argument("range " + std::to_string(k + 1) + " holds no frame" +
                                        (rep.frames_with_truth ? " with a ground-truth pose" : "") +
                                        " (" + std::to_string(frames.size()) + " frames in total)");
        robot.first_frame = a;
        robot.end_frame = b;
        robot.t_start = frames[a].t;
        robot.t_end = frames[b - 1].t;
        robot.T_world_robot = frames[a].truth;
        robot.rawlog = out_dir / (robot.name + ".rawlog");
        robot.gt_tum = out_dir / (robot.name + ".gt.tum");
        rep.robots.push_back(robot);
    }

    // Pass 2: copy each robot's own data: its primary frames, IMU and odometry within its time
    // span (odometry re-expressed from its own first reading); nothing else (no pose of any kind).
    {
        std::vector<std::unique_ptr<RawlogWriter>> writers;
        std::vector<std::optional<mrpt::poses::CPose2D>> odom0(rep.robots.size());
        for (const auto& robot : rep.robots)
            writers.push_back(std::make_unique<RawlogWriter>(robot.rawlog));
        RawlogReader r(rawlog);
        std::size_t frame_index = 0, n = 0;
        while (auto o = r.nextObservation()) {
            const double t = mrpt::Clock::toDouble(o->timestamp);
            const bool frame = isFrame(*o);
            const bool primary = frame && o->sensorLabel == rep.primary_label;
            auto* odo = dynamic_cast<mrpt::obs::CObservationOdometry*>(o.get());
            const bool imu = dynamic_cast<mrpt::obs::CObservationIMU*>(o.get()) != nullptr;
            for (std::size_t k = 0; k < rep.robots.size(); ++k) {
                auto& robot = rep.robots[k];
                if (primary) {
                    if (frame_index < robot.first_frame || frame_index >= robot.end_frame) continue;
                    writers[k]->write(*o);
                    ++robot.frames;
                } else if ((imu || odo) && t >= robot.t_start && t <= robot.t_end) {
                    if (odo) {
                        if (!odom0[k]) odom0[k] = odo->odometry;
                        auto copy = mrpt::obs::CObservationOdometry::Create(*odo);
                        copy->odometry = odo->odometry - *odom0[k];  // odom0^-1 (+) odometry
                        writers[k]->write(*copy);
                        ++robot.odometry;
                    } else {
                        writers[k]->write(*o);
                        ++robot.imu;
                    }
                }
            }
            if (primary) ++frame_index;
            if (++n % 2000 == 0) core::report(progress, frame_index, frames.size(), "split");
        }
        for (auto& w : writers) w->commit();
    }

    // Ground truth of each robot, from its own first pose.
    nlohmann::json robots = nlohmann::json::array();
    for (std::size_t k = 0; k < rep.robots.size(); ++k) {
        auto& robot = rep.robots[k];
        nlohmann::json j = {{"index", k + 1},
                            {"name", robot.name},
                            {"rawlog", robot.rawlog.filename().string()},
                            {"sensor_label", rep.primary_label},
                            {"frames", robot.frames},
                            {"first_frame", robot.first_frame},
                            {"end_frame", robot.end_frame},
                            {"requested_first_frame", robot.requested_first},
                            {"start_time", robot.t_start},
                            {"duration", robot.t_end - robot.t_start}};
        if (robot.T_world_robot) {
            core::Trajectory gt;
            // Sensor poses from the robot's first sensor pose, the origin of its local map (as
            // trajectory.tum): T_map_sensor = (T_world_robot0 (+) T_rs)^-1 (+) T_world_robot (+)
            // T_rs.
            const CPose3D T_world_map =
                *robot.T_world_robot + frames[robot.first_frame].T_robot_sensor;
            for (std::size_t i = robot.first_frame; i < robot.end_frame; ++i)
                if (frames[i].truth)
                    gt.push_back(frames[i].t,
                                 (*frames[i].truth + frames[i].T_robot_sensor) - T_world_map);
            robot.truth_poses = gt.size();
            robot.distance = gt.pathLength();
            saveTum(robot.gt_tum, gt);
            j["gt_tum"] = robot.gt_tum.filename().string();
            j["gt_frame"] = "map";  // gt.tum holds T_map_sensor; T_world_map places it
            j["T_world_robot"] = poseJson(*robot.T_world_robot);
            j["T_world_robot_start"] = poseJson(*robot.T_world_robot);
            j["T_world_map"] = poseJson(T_world_map);
            j["truth_poses"] = robot.truth_poses;
            j["distance"] = robot.distance;
        } else {
            robot.gt_tum.clear();
        }
        robots.push_back(j);
    }
    nlohmann::json truth_json = {{"source", in.filename().string()},
                                 {"truth", rep.truth_source},
                                 {"pose_format", "[x, y, z, qx, qy, qz, qw]"},
                                 {"robots", robots}};
    rep.truth_json = out_dir / "truth.json";
    core::writeTextFileAtomically(rep.truth_json, truth_json.dump(1) + "\n");
    return rep;
}

}  // namespace coopmap::io
