// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/sim/simulate.h"

#include <coopmap/core/atomic_file.h>
#include <coopmap/io/tum.h>
#include <coopmap/sim/geometry.h>
#include <coopmap/sim/imu.h>
#include <coopmap/sim/lidar.h>
#include <coopmap/sim/motion.h>
#include <coopmap/sim/truth.h>
#include <coopmap/sim/vlp16_packets.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/serialization/CArchive.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace coopmap::sim {
namespace {
using nlohmann::json;

std::uint64_t splitmix(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

Eigen::Isometry3d toIso(const mrpt::poses::CPose3D& p) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = p.getRotationMatrix().asEigen();
    T.translation() = Eigen::Vector3d(p.x(), p.y(), p.z());
    return T;
}

/// [x, y, z, qx, qy, qz, qw] (TUM order).
json poseJson(const mrpt::poses::CPose3D& p) {
    Eigen::Quaterniond q(p.getRotationMatrix().asEigen());
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    return json::array({p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()});
}

std::string kindOf(const Primitive::Kind k, StructureType t) {
    if (t == StructureType::Beam) return "beam";
    if (t == StructureType::Clutter) return "clutter";
    switch (k) {
        case Primitive::Kind::Segment:
            return "wall";
        case Primitive::Kind::Arc:
            return "arc_wall";
        case Primitive::Kind::Cylinder:
            return "round_column";
        case Primitive::Kind::Box:
            return "rect_column";
    }
    return "?";
}
}  // namespace

SimulateResult simulate(const Scene& scene,
                        const SimulateOptions& opt,
                        const core::ProgressFn& progress) {
    opt.lidar.validate();
    opt.imu.validate();
    opt.motion.validate();
    opt.truth.validate();
    if (opt.out_dir.empty()) throw std::runtime_error("simulate: no output folder given");
    if (opt.max_turns < 0) throw std::runtime_error("simulate: max_turns must be >= 0");
    if (Vlp16::columns(opt.lidar.rotation_rate) % 24 != 0 &&
        opt.lidar_format == LidarFormat::Packets)
        throw std::runtime_error(
            "simulate: packets need a column count divisible by 24 (rotation_rate)");

    std::vector<RobotRoute> routes;
    if (opt.single) {
        routes.push_back(singleRoute(scene));
    } else {
        const int n = opt.robots > 0 ? opt.robots : scene.default_robots;
        if (n > static_cast<int>(scene.robots.size()))
            throw std::runtime_error(scene.source.string() + ": scene '" + scene.name + "' has " +
                                     std::to_string(scene.robots.size()) + " robots, " +
                                     std::to_string(n) + " asked for");
        routes.assign(scene.robots.begin(), scene.robots.begin() + n);
    }

    const SceneGeometry geometry(scene, opt.truth.corner_angle_min, opt.truth.corner_angle_max);
    const Vlp16Simulator lidar(geometry, opt.lidar);
    const mrpt::poses::CPose3D T_robot_sensor(0, 0, opt.lidar.mount_height, 0, 0, 0);
    const mrpt::poses::CPose3D T_robot_imu = T_robot_sensor;  // the IMU sits in the LiDAR's base
    const Eigen::Isometry3d T_rs = toIso(T_robot_sensor);
    const double period = 1.0 / opt.lidar.rotation_rate;

    // A route through a wall or a bench would make a meaningless recording: check the planned
    // path (every 0.1 s, 24 horizontal rays at 0.3 m and 1.5 m above the floor).
    const auto checkClearance = [&](const RobotMotion& m, const RobotRoute& route) {
        if (opt.motion.clearance <= 0) return;
        for (double t = 0; t <= m.duration(); t += 0.1) {
            const MotionState st = m.state(t);
            for (const double h : {0.3, 1.5}) {
                for (int k = 0; k < 24; ++k) {
                    const double a = k * M_PI / 12;
                    const auto hit = geometry.castRay({st.x, st.y, scene.floor_z + h},
                                                      {std::cos(a), std::sin(a), 0},
                                                      opt.motion.clearance);
                    if (!hit) continue;
                    const std::string what =
                        hit->primitive >= 0
                            ? "'" +
                                  geometry
                                      .structures()[geometry.primitives()[hit->primitive].structure]
                                      .id +
                                  "'"
                            : "the floor or ceiling";
                    std::ostringstream os;
                    os << scene.source.string() << ": robot '" << route.name << "' comes within "
                       << opt.motion.clearance << " m of " << what << " at (" << st.x << ", "
                       << st.y << ") after " << t << " s (check its waypoints)";
                    throw std::runtime_error(os.str());
                }
            }
        }
    };

    // Plan every robot first (to know the total work for progress).
    std::vector<RobotMotion> motions;
    std::vector<int> turns;
    std::size_t total_turns = 0;
    for (std::size_t k = 0; k < routes.size(); ++k) {
        motions.emplace_back(routes[k], opt.motion, scene.floor_z, splitmix(opt.seed * 1000 + k));
        checkClearance(motions.back(), routes[k]);
        int n = static_cast<int>(std::floor(motions.back().duration() / period + 1e-9));
        if (opt.max_turns > 0) n = std::min(n, opt.max_turns);
        turns.push_back(n);
        total_turns += static_cast<std::size_t>(n);
    }

    SimulateResult result;
    json truth;
    truth["scene"] = scene.name;
    truth["seed"] = opt.seed;
    truth["single"] = opt.single;
    truth["lidar_format"] = opt.lidar_format == LidarFormat::Packets ? "packets" : "pointcloud";
    truth["pose_format"] = "x y z qx qy qz qw";
    truth["keyframe_every"] = opt.truth.keyframe_every;
    truth["feature_types"] = json::array({"l_w", "a_w", "p_f", "p_F", "a_c", "r_c"});
    json structures = json::array();
    {
        std::vector<Primitive::Kind> kind_of(geometry.structures().size(),
                                             Primitive::Kind::Segment);
        for (const auto& p : geometry.primitives()) kind_of[p.structure] = p.kind;
        for (std::size_t i = 0; i < geometry.structures().size(); ++i) {
            const auto& s = geometry.structures()[i];
            structures.push_back({{"id", s.id},
                                  {"type", std::string(typeName(s.type))},
                                  {"kind", kindOf(kind_of[i], s.type)}});
        }
    }
    truth["structures"] = structures;

    std::vector<std::vector<Eigen::Vector2d>> kf_positions(routes.size());
    json robots_json = json::array();
    std::size_t done = 0;
    for (std::size_t k = 0; k < routes.size(); ++k) {
        const RobotMotion& motion = motions[k];
        const std::uint64_t seed_k = splitmix(opt.seed * 1000 + k + 17);
        const double t0 = scene.start_time + routes[k].start_time;
        RobotRun run;
        run.name = routes[k].name;
        run.turns = turns[k];
        run.duration = run.turns * period;
        run.distance = motion.state(run.duration).s;
        for (const auto& st : motion.samples())
            if (st.t <= run.duration) run.top_speed = std::max(run.top_speed, st.v);
        const std::string stem = "robot_" + std::to_string(k + 1);
        run.rawlog = opt.out_dir / (stem + ".rawlog");
        run.gt_tum = opt.out_dir / (stem + ".gt.tum");

        std::mt19937_64 imu_rng(seed_k ^ 0x1A2B3C4Dull);
        auto imu = simulateImu(motion, T_robot_imu, opt.imu, t0, imu_rng);
        while (!imu.empty() && imu.back().timestamp >= t0 + run.duration - 1e-9) imu.pop_back();
        run.imu_samples = imu.size();

        json keyframes = json::array();
        core::writeFileAtomically(run.rawlog, [&](const std::filesystem::path& tmp) {
            mrpt::io::CFileGZOutputStream out;
            if (!out.open(tmp.string()))
                throw std::runtime_error("cannot write " + run.rawlog.string());
            auto arch = mrpt::serialization::archiveFrom(out);
            std::size_t next_imu = 0;
            for (int i = 0; i < run.turns; ++i) {
                const double t = i * period;
                std::mt19937_64 rng(splitmix(seed_k + static_cast<std::uint64_t>(i) * 7919));
                const LidarTurn turn = lidar.simulateTurn(motion, T_rs, t, t0, rng);
                for (; next_imu < imu.size() && imu[next_imu].timestamp < turn.timestamp;
                     ++next_imu)
                    arch << *toObservation(imu[next_imu], "IMU");
                if (opt.lidar_format == LidarFormat::Packets) {
                    arch << *encodeVlp16Turn(turn,
                                             "VLP16",
                                             T_robot_sensor,
                                             opt.lidar.rotation_rate,
                                             opt.lidar.min_range,
                                             opt.lidar.max_range,
                                             opt.lidar.vertical_offsets);
                } else {
                    arch << *toPointCloudObservation(turn, "VLP16", T_robot_sensor);
                }
                run.lidar_points += turn.returns.size();
                const mrpt::poses::CPose3D T_ws = motion.T_world_robot(t) + T_robot_sensor;
                run.T_world_sensor.push_back(turn.timestamp, T_ws);
                if (i % opt.truth.keyframe_every == 0) {
                    const auto visible = visibleStructures(turn, geometry, toIso(T_ws), opt.truth);
                    json vis = json::array();
                    for (const auto& v : visible) {
                        json e = {{"id", geometry.structures()[v.structure].id},
                                  {"type", std::string(typeName(v.type))},
                                  {"cells", v.cells}};
                        if (v.type == StructureType::RectColumn) e["faces"] = v.faces;
                        if (v.piece >= 0) {
                            e["piece"] = v.piece;
                            e["segments"] = json::array({v.first_part, v.last_part});
                        }
                        if (!v.joined.empty()) {
                            json j = json::array();
                            for (const auto& w : v.joined)
                                j.push_back({{"id", geometry.structures()[w.structure].id},
                                             {"piece", w.piece},
                                             {"segments", {w.first_part, w.last_part}}});
                            e["joined"] = j;
                        }
                        vis.push_back(e);
                    }
                    const auto G = attributeVector(visible);
                    keyframes.push_back({{"index", run.keyframes},
                                         {"frame", i},
                                         {"t", turn.timestamp},
                                         {"T_world_sensor", poseJson(T_ws)},
                                         {"G", G},
                                         {"visible", vis}});
                    kf_positions[k].emplace_back(T_ws.x(), T_ws.y());
                    ++run.keyframes;
                }
                core::report(progress, ++done, total_turns, run.name);
            }
            for (; next_imu < imu.size(); ++next_imu) arch << *toObservation(imu[next_imu], "IMU");
            out.close();
        });
        io::saveTum(run.gt_tum, run.T_world_sensor);
        robots_json.push_back(
            {{"index", k + 1},
             {"name", run.name},
             {"rawlog", run.rawlog.filename().string()},
             {"gt_tum", run.gt_tum.filename().string()},
             {"gt_frame", "world"},  // gt.tum holds T_world_sensor
             {"start_time", t0},
             {"T_world_robot_start", poseJson(motion.T_world_robot(0))},
             {"T_world_sensor_start", poseJson(motion.T_world_robot(0) + T_robot_sensor)},
             // The local map's frame is the first sensor pose.
             {"T_world_map", poseJson(motion.T_world_robot(0) + T_robot_sensor)},
             {"T_robot_sensor", poseJson(T_robot_sensor)},
             {"T_robot_imu", poseJson(T_robot_imu)},
             {"turns", run.turns},
             {"duration", run.duration},
             {"distance", run.distance},
             {"keyframes", keyframes}});
        result.robots.push_back(std::move(run));
    }
    truth["robots"] = robots_json;

    json overlap = json::array();
    for (std::size_t a = 0; a < routes.size(); ++a)
        for (std::size_t b = a + 1; b < routes.size(); ++b) {
            const auto pairs =
                overlapPairs(kf_positions[a], kf_positions[b], opt.truth.overlap_distance);
            json list = json::array();
            for (const auto& p : pairs)
                list.push_back(json::array({p.keyframe_a, p.keyframe_b, p.distance}));
            overlap.push_back({{"robots", json::array({a + 1, b + 1})},
                               {"distance", opt.truth.overlap_distance},
                               {"pairs", list}});
            result.overlap_pairs += pairs.size();
        }
    truth["overlap"] = overlap;
    result.truth_json = opt.out_dir / "truth.json";
    core::writeTextFileAtomically(result.truth_json, truth.dump(1) + "\n");

    if (opt.top_view) {
        std::vector<core::Trajectory> paths;
        std::vector<std::string> names;
        for (const auto& r : result.robots) {
            paths.push_back(r.T_world_sensor);
            names.push_back(r.name);
        }
        result.top_view_png = opt.out_dir / "top_view.png";
        writeTopView(scene, paths, names, result.top_view_png);
    }
    return result;
}

}  // namespace coopmap::sim
