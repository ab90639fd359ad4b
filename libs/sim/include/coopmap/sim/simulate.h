// SPDX-License-Identifier: BSD-3-Clause
// `coopmap simulate`: robots driving through a scene, recorded as MRPT rawlogs with ground truth.
#pragma once

#include <coopmap/core/progress.h>
#include <coopmap/core/trajectory.h>
#include <coopmap/sim/params.h>
#include <coopmap/sim/scene.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace coopmap::sim {

/// How LiDAR turns are stored in the rawlog.
enum class LidarFormat {
    Packets,     ///< CObservationVelodyneScan with raw VLP-16 packets (what a real sensor gives)
    PointCloud,  ///< CObservationPointCloud (CPointsMapXYZI in the sensor frame)
};

/// Everything a simulation run needs besides the scene.
struct SimulateOptions {
    std::filesystem::path out_dir;
    std::uint64_t seed = 1;
    int robots = 0;       ///< how many of the scene's robots (0: the scene's default)
    bool single = false;  ///< one robot from robot 1's start to robot 2's end instead
    LidarFormat lidar_format = LidarFormat::Packets;
    int max_turns = 0;     ///< stop each robot after this many LiDAR turns (0: the whole run)
    bool top_view = true;  ///< also write top_view.png
    LidarModelParams lidar{};
    ImuModelParams imu{};
    MotionParams motion{};
    TruthParams truth{};
};

/// What was written for one robot.
struct RobotRun {
    std::string name;
    std::filesystem::path rawlog, gt_tum;
    int turns = 0;
    int keyframes = 0;
    std::size_t imu_samples = 0;
    std::size_t lidar_points = 0;     ///< returns over all turns
    double duration = 0;              ///< [s] of the recorded part
    double distance = 0;              ///< [m] driven in the recorded part
    double top_speed = 0;             ///< [m/s]
    core::Trajectory T_world_sensor;  ///< ground truth at each turn
};

/// What a run wrote.
struct SimulateResult {
    std::vector<RobotRun> robots;
    std::size_t overlap_pairs =
        0;  ///< keyframe pairs closer than the overlap distance (all robot pairs)
    std::filesystem::path truth_json, top_view_png;
};

/// Simulates the scene's robots and writes robot_<k>.rawlog (gzip, observations only: IMU at
/// `imu.rate`, LiDAR turns), robot_<k>.gt.tum (sensor pose at each turn) and truth.json into
/// out_dir (k from 1), every file written atomically. Deterministic for a given seed.
/// Throws std::runtime_error on a bad option or a file that cannot be written.
SimulateResult simulate(const Scene& scene,
                        const SimulateOptions& options,
                        const core::ProgressFn& progress = {});

/// A top view of the scene with robot paths (one colour per robot) as a PNG, written atomically.
void writeTopView(const Scene& scene,
                  const std::vector<core::Trajectory>& paths,
                  const std::vector<std::string>& names,
                  const std::filesystem::path& png);

}  // namespace coopmap::sim
