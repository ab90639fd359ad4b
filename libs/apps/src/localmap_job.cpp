// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/apps/localmap_job.h"

#include <coopmap/core/atomic_file.h>
#include <coopmap/io/ply.h>
#include <coopmap/io/rawlog.h>
#include <coopmap/io/to_observation.h>
#include <coopmap/io/tum.h>
#include <coopmap/localmap/local_map_2d.h>
#include <coopmap/localmap/local_map_3d.h>
#include <mrpt/maps/CPointsMapXYZI.h>
#include <mrpt/maps/CSimpleMap.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose3DPDFGaussian.h>
#include <mrpt/system/datetime.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>

namespace coopmap::apps {
namespace fs = std::filesystem;

namespace {
/// A deskewed keyframe turn as MRPT's CObservationPointCloud (CPointsMapXYZI, sensor frame).
mrpt::obs::CObservationPointCloud::Ptr toPointCloud(const core::LidarFrame& f) {
    auto obs = mrpt::obs::CObservationPointCloud::Create();
    auto pts = mrpt::maps::CPointsMapXYZI::Create();
    pts->reserve(f.points.size());
    for (const auto& p : f.points) {
        const float i = p.intensity / 255.0f;
        pts->insertPointRGB(p.x, p.y, p.z, i, i, i);
    }
    obs->pointcloud = pts;
    obs->sensorPose = f.T_robot_sensor;
    obs->sensorLabel = f.sensor_label;
    obs->timestamp = mrpt::Clock::fromDouble(f.timestamp);
    return obs;
}

void writeOutputs(const fs::path& out_dir,
                  const core::Trajectory& trajectory,
                  const std::vector<core::Keyframe>& keyframes,
                  const AllParams& params,
                  const LocalMapReport& rep,
                  const fs::path& rawlog) {
    io::saveTum(out_dir / "trajectory.tum", trajectory);
    core::Trajectory keys;
    mrpt::maps::CSimpleMap sm;
    std::vector<io::ColoredPoint> cloud;
    for (const auto& k : keyframes) {
        keys.push_back(k.timestamp, k.T_map_sensor);
        if (const auto* turn = std::get_if<core::LidarFrame>(&k.data)) {
            const mrpt::poses::CPose3D T_map_robot = k.T_map_sensor + (-turn->T_robot_sensor);
            auto sf = mrpt::obs::CSensoryFrame::Create();
            sf->insert(toPointCloud(*turn));
            sm.insert(mrpt::poses::CPose3DPDFGaussian::Create(T_map_robot), sf);
            for (const auto& p : turn->points) {
                double x, y, z;
                k.T_map_sensor.composePoint(p.x, p.y, p.z, x, y, z);
                cloud.push_back(
                    {Eigen::Vector3f(
                         static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)),
                     {200, 200, 200}});
            }
            continue;
        }
        const auto& scan = std::get<core::ScanFrame>(k.data);
        const mrpt::poses::CPose3D T_map_robot = k.T_map_sensor + (-scan.T_robot_sensor);
        auto sf = mrpt::obs::CSensoryFrame::Create();
        sf->insert(io::toObservation(scan));
        sm.insert(mrpt::poses::CPose3DPDFGaussian::Create(T_map_robot), sf);
        for (const auto& p : scan.points()) {
            double x, y, z;
            k.T_map_sensor.composePoint(p.x(), p.y(), 0.0, x, y, z);
            cloud.push_back(
                {Eigen::Vector3f(
                     static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)),
                 {200, 200, 200}});
        }
    }
    io::saveTum(out_dir / "keyframes.tum", keys);
    core::writeFileAtomically(out_dir / "keyframes.simplemap", [&](const fs::path& tmp) {
        if (!sm.saveToFile(tmp.string()))
            throw std::runtime_error((out_dir / "keyframes.simplemap").string() + ": cannot write");
    });
    io::savePly(out_dir / "map.ply", io::voxelDownsample(cloud, params.mapping.map_voxel));

    nlohmann::ordered_json j;
    j["input"] = fs::absolute(rawlog).string();
    j["path"] = rep.path_kind;
    j["frames"] = rep.frames;
    j["keyframes"] = rep.keyframes;
    j["keyframe_every"] = params.mapping.keyframe_every;
    j["odometry_samples"] = rep.odometry_samples;
    j["prior_only_frames"] = rep.prior_only_frames;
    if (rep.path_kind == "3d") {
        j["map_refinements"] = rep.map_refinements;
        j["level_floor_refinements"] = rep.level_floor_refinements;
        j["level_floor_skipped"] = rep.level_floor_skipped;
        j["partial_turns_skipped"] = rep.partial_turns;
    }
    if (rep.path_kind == "2d") {
        j["loop_closures"] = rep.loop_closures;
        j["graph_optimisations"] = rep.graph_optimisations;
        j["final_pass_closures"] = rep.final_closures;
    }
    j["path_length_m"] = rep.path_length;
    j["processing_time_s"] = rep.processing_time;
    j["frames_per_s"] = rep.frames_per_second;
    j["odometry_time_s"] = rep.odometry_time;
    j["odometry_frames_per_s"] = rep.odometry_frames_per_second;
    core::writeTextFileAtomically(out_dir / "stats.json", j.dump(2) + "\n");
}

void setOdometryTime(LocalMapReport& rep, std::chrono::steady_clock::duration in_builder) {
    rep.odometry_time = std::chrono::duration<double>(in_builder).count();
    rep.odometry_frames_per_second =
        rep.odometry_time > 0 ? static_cast<double>(rep.frames) / rep.odometry_time : 0;
}
}  // namespace

LocalMapReport runLocalMap(const fs::path& rawlog,
                           const fs::path& out_dir,
                           const AllParams& params,
                           const std::vector<std::string>& labels,
                           const core::ProgressFn& progress) {
    if (!fs::exists(rawlog)) throw std::runtime_error(rawlog.string() + ": no such file");
    const auto t0 = std::chrono::steady_clock::now();
    std::chrono::steady_clock::duration in_builder{};  // inside the builders
    const auto inBuilder = [&](const auto& call) {
        const auto ts = std::chrono::steady_clock::now();
        call();
        in_builder += std::chrono::steady_clock::now() - ts;
    };
    io::RawlogReadOptions opts;
    io::RawlogReader reader(rawlog, opts);
    localmap::LocalMapBuilder2D builder(params.odometry_2d, params.mapping);
    localmap::LocalMapBuilder3D builder3d(params.odometry, params.mapping);
    LocalMapReport rep;
    std::string sensor;  // the laser in use (first seen, or the one asked for)
    bool is3d = false;
    // scans.csv: one line per 2D scan (what the ICP did), for diagnosing the odometry; the poses
    // are the online ones (before any loop closure moved them).
    std::string scan_log =
        "t,icp_used,inliers,iterations,min_constraint,degenerate,keyscan,correction_m,"
        "correction_deg,odometry_scale,odometry_yaw_scale,hypothesis,multi_start,score,"
        "odometry_weight,weak_correction_m,weak_held,weak_along_m,x,y,phi_deg,prior_x,prior_y,"
        "prior_deg,unheld_x,unheld_y,"
        "unheld_deg\n";
    const auto addScan = [&](const core::ScanFrame& scan) {
        const localmap::ScanOdometry2DStep* step = nullptr;
        inBuilder([&] { step = &builder.addScan(scan); });
        const auto& st = *step;
        char line[512];
        std::snprintf(line,
                      sizeof line,
                      "%.6f,%d,%.3f,%d,%.1f,%d,%d,%.4f,%.3f,%.4f,%.4f,%d,%d,%.3f,%.3f,%.4f,%d,%.4f,"
                      "%.4f,%.4f,%.3f,%.4f,%.4f,%.3f,%.4f,%.4f,%.3f\n",
                      scan.timestamp,
                      st.icp_used ? 1 : 0,
                      st.goodness,
                      st.iterations,
                      st.min_constraint,
                      st.degenerate ? 1 : 0,
                      st.keyscan ? 1 : 0,
                      st.T_map_robot.distanceTo(st.prior),
                      std::remainder(st.T_map_robot.phi() - st.prior.phi(), 2 * M_PI) * 180 / M_PI,
                      st.odometry_scale,
                      st.odometry_yaw_scale,
                      st.hypothesis,
                      st.multi_start ? 1 : 0,
                      st.score,
                      builder.odometryWeight(),
                      st.weak_direction.dot(Eigen::Vector2d(st.T_map_robot.x() - st.prior.x(),
                                                            st.T_map_robot.y() - st.prior.y())),
                      st.weak_held ? 1 : 0,
                      st.weak_along,
                      st.T_map_robot.x(),
                      st.T_map_robot.y(),
                      st.T_map_robot.phi() * 180 / M_PI,
                      st.prior.x(),
                      st.prior.y(),
                      st.prior.phi() * 180 / M_PI,
                      st.unheld.x(),
                      st.unheld.y(),
                      st.unheld.phi() * 180 / M_PI);
        scan_log += line;
        if (builder.frames() % 200 == 0) core::report(progress, builder.frames(), 0, "scans");
    };
    // With odometry_interpolate a scan is held until the next odometry reading (or scan).
    std::vector<core::ScanFrame> held;  // at most one
    const auto flush = [&] {
        for (const auto& h : held) addScan(h);
        held.clear();
    };
    // A turn waits for the IMU samples of its own sweep: a recording may store a turn's IMU
    // samples after the turn (which is stamped at its first firing; the simulator writes it so,
    // and a driver that logs a turn once it is complete need not), and the deskew and the next
    // prior integrate the gyro over the turn. Without them the last rate before the turn is held
    // over it: on the simulated bumpy floor (0.5 deg of roll and pitch every 1.5 m) the refined
    // frames' tilt jumped by 0.18 deg RMS, 0.05 deg on a flat floor (doc/localmap.md, round 11).
    // The turn goes to the builder once a sample at or after its last firing is in, or at the
    // next turn, or at the end of the log.
    std::optional<core::LidarFrame> held3d;
    double held3d_end = 0;  // [s] its last firing
    const auto flush3d = [&] {
        if (!held3d) return;
        inBuilder([&] { builder3d.addFrame(*held3d); });
        held3d.reset();
        if (builder3d.frames() % 50 == 0) core::report(progress, builder3d.frames(), 0, "turns");
    };
    while (auto s = reader.next()) {
        if (auto* imu = std::get_if<core::ImuSample>(&s->data)) {
            builder3d.addImu(*imu);
            if (held3d && imu->timestamp >= held3d_end) flush3d();
        } else if (auto* turn = std::get_if<core::LidarFrame>(&s->data)) {
            if (!labels.empty() &&
                std::find(labels.begin(), labels.end(), s->sensor_label) == labels.end())
                continue;
            if (sensor.empty()) {
                sensor = s->sensor_label;
                is3d = true;
            }
            if (s->sensor_label != sensor || !is3d) continue;
            flush3d();
            held3d = std::move(*turn);
            held3d_end = held3d->timestamp + held3d->duration();
        } else if (auto* odo = std::get_if<core::OdometrySample>(&s->data)) {
            builder.addOdometry(*odo);
            ++rep.odometry_samples;
            if (!held.empty() && odo->timestamp >= held.front().timestamp) flush();
        } else if (auto* scan = std::get_if<core::ScanFrame>(&s->data)) {
            if (!labels.empty() &&
                std::find(labels.begin(), labels.end(), s->sensor_label) == labels.end())
                continue;
            if (sensor.empty()) sensor = s->sensor_label;
            if (s->sensor_label != sensor || is3d) continue;
            flush();
            if (builder.holdsScans()) {
                held.push_back(*scan);  // waits for the next odometry reading
            } else {
                addScan(*scan);
            }
        }
    }
    flush();
    flush3d();
    if (is3d) {
        rep.path_kind = "3d";
        rep.frames = builder3d.frames();
        rep.keyframes = builder3d.keyframes().size();
        rep.prior_only_frames = builder3d.priorOnlyFrames();
        rep.partial_turns = builder3d.partialTurns();
        if (rep.frames == 0)
            throw std::runtime_error(rawlog.string() + ": all " +
                                     std::to_string(rep.partial_turns) +
                                     " LiDAR turns are partial (an azimuth gap over "
                                     "[localmap.odometry] max_azimuth_gap): no local map");
        rep.map_refinements = builder3d.refinements();
        rep.level_floor_refinements = builder3d.levelFloorRefinements();
        rep.level_floor_skipped = builder3d.levelFloorSkipped();
        rep.path_length = builder3d.trajectory().pathLength();
        rep.processing_time =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        rep.frames_per_second =
            rep.processing_time > 0 ? static_cast<double>(rep.frames) / rep.processing_time : 0;
        setOdometryTime(rep, in_builder);
        fs::create_directories(out_dir);
        writeOutputs(out_dir, builder3d.trajectory(), builder3d.keyframes(), params, rep, rawlog);
        return rep;
    }
    if (builder.frames() == 0)
        throw std::runtime_error(rawlog.string() + ": no 2D laser scans or LiDAR turns" +
                                 (labels.empty() ? std::string() : " with the requested label") +
                                 " in this rawlog");
    inBuilder([&] { builder.finish(); });
    rep.path_kind = "2d";
    rep.frames = builder.frames();
    rep.keyframes = builder.keyframes().size();
    rep.prior_only_frames = builder.priorOnlyFrames();
    if (const auto* loop = builder.loopClosure()) {
        rep.loop_closures = loop->stats().accepted;
        rep.graph_optimisations = loop->stats().optimisations;
        rep.final_closures = loop->stats().final_accepted;
    }
    rep.path_length = builder.trajectory().pathLength();
    rep.processing_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rep.frames_per_second =
        rep.processing_time > 0 ? static_cast<double>(rep.frames) / rep.processing_time : 0;
    setOdometryTime(rep, in_builder);
    fs::create_directories(out_dir);
    writeOutputs(out_dir, builder.trajectory(), builder.keyframes(), params, rep, rawlog);
    core::writeTextFileAtomically(out_dir / "scans.csv", scan_log);
    if (const auto* loop = builder.loopClosure()) {
        // loops.csv: one line per loop-closure attempt (see LoopClosure2D::Attempt).
        std::string loops =
            "path_m,old_path_m,distance_m,radius_m,inliers,rms_m,min_constraint,correction_x,"
            "correction_y,correction_deg,outcome,round\n";
        for (const auto& a : loop->attempts()) {
            char line[256];
            std::snprintf(line,
                          sizeof line,
                          "%.2f,%.2f,%.2f,%.2f,%.3f,%.4f,%.1f,%.3f,%.3f,%.2f,%d,%d\n",
                          a.path,
                          a.old_path,
                          a.distance,
                          a.radius,
                          a.inliers,
                          a.rms,
                          a.min_constraint,
                          a.correction.x(),
                          a.correction.y(),
                          a.correction.phi() * 180 / M_PI,
                          a.outcome,
                          a.round);
            loops += line;
        }
        core::writeTextFileAtomically(out_dir / "loops.csv", loops);
    }
    return rep;
}

}  // namespace coopmap::apps
