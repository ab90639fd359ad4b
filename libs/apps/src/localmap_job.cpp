// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/apps/localmap_job.h"

#include <coopmap/core/atomic_file.h>
#include <coopmap/io/ply.h>
#include <coopmap/io/rawlog.h>
#include <coopmap/io/to_observation.h>
#include <coopmap/io/tum.h>
#include <coopmap/localmap/local_map_2d.h>
#include <mrpt/maps/CSimpleMap.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose3DPDFGaussian.h>

#include <chrono>
#include <nlohmann/json.hpp>

namespace coopmap::apps {
namespace fs = std::filesystem;

namespace {
void writeOutputs(const fs::path& out_dir,
                  const localmap::LocalMapBuilder2D& b,
                  const AllParams& params,
                  const LocalMapReport& rep,
                  const fs::path& rawlog) {
    io::saveTum(out_dir / "trajectory.tum", b.trajectory());
    core::Trajectory keys;
    mrpt::maps::CSimpleMap sm;
    std::vector<io::ColoredPoint> cloud;
    for (const auto& k : b.keyframes()) {
        keys.push_back(k.timestamp, k.T_map_sensor);
        const auto& scan = std::get<core::ScanFrame>(k.data);
        const mrpt::poses::CPose3D T_map_robot = k.T_map_sensor + (-scan.T_robot_sensor);
        auto sf = mrpt::obs::CSensoryFrame::Create();
        sf->insert(io::toObservation(scan));
        sm.insert(mrpt::poses::CPose3DPDFGaussian::Create(T_map_robot), sf);
        for (const auto& p : scan.points()) {
            double x, y, z;
            k.T_map_sensor.composePoint(p.x(), p.y(), 0.0, x, y, z);
            cloud.push_back({Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y),
                                             static_cast<float>(z)),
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
    j["path_length_m"] = rep.path_length;
    j["processing_time_s"] = rep.processing_time;
    j["frames_per_s"] = rep.frames_per_second;
    core::writeTextFileAtomically(out_dir / "stats.json", j.dump(2) + "\n");
}
}  // namespace

LocalMapReport runLocalMap(const fs::path& rawlog,
                           const fs::path& out_dir,
                           const AllParams& params,
                           const std::vector<std::string>& labels,
                           const core::ProgressFn& progress) {
    if (!fs::exists(rawlog)) throw std::runtime_error(rawlog.string() + ": no such file");
    const auto t0 = std::chrono::steady_clock::now();
    io::RawlogReadOptions opts;
    io::RawlogReader reader(rawlog, opts);
    localmap::LocalMapBuilder2D builder(params.odometry_2d, params.mapping);
    LocalMapReport rep;
    std::string sensor;  // the laser in use (first seen, or the one asked for)
    while (auto s = reader.next()) {
        if (auto* odo = std::get_if<core::OdometrySample>(&s->data)) {
            builder.addOdometry(*odo);
            ++rep.odometry_samples;
        } else if (auto* scan = std::get_if<core::ScanFrame>(&s->data)) {
            if (!labels.empty() &&
                std::find(labels.begin(), labels.end(), s->sensor_label) == labels.end())
                continue;
            if (sensor.empty()) sensor = s->sensor_label;
            if (s->sensor_label != sensor) continue;
            builder.addScan(*scan);
            if (builder.frames() % 200 == 0) core::report(progress, builder.frames(), 0, "scans");
        } else if (std::holds_alternative<core::LidarFrame>(s->data)) {
            throw std::runtime_error(rawlog.string() +
                                     ": 3D LiDAR local maps are not built yet (issue #5); this "
                                     "version handles 2D laser scans");
        }
    }
    if (builder.frames() == 0)
        throw std::runtime_error(rawlog.string() + ": no 2D laser scans" +
                                 (labels.empty() ? std::string() : " with the requested label") +
                                 " in this rawlog");
    rep.path_kind = "2d";
    rep.frames = builder.frames();
    rep.keyframes = builder.keyframes().size();
    rep.prior_only_frames = builder.priorOnlyFrames();
    rep.path_length = builder.trajectory().pathLength();
    rep.processing_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rep.frames_per_second =
        rep.processing_time > 0 ? static_cast<double>(rep.frames) / rep.processing_time : 0;
    fs::create_directories(out_dir);
    writeOutputs(out_dir, builder, params, rep, rawlog);
    return rep;
}

}  // namespace coopmap::apps
