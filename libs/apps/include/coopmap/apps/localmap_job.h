// SPDX-License-Identifier: BSD-3-Clause
// `coopmap localmap`: a rawlog in, a local-map folder out.
#pragma once

#include <coopmap/apps/all_params.h>
#include <coopmap/core/progress.h>

#include <filesystem>
#include <string>
#include <vector>

namespace coopmap::apps {

/// What runLocalMap did.
struct LocalMapReport {
    std::string path_kind;  ///< "2d" (laser scans) or "3d" (LiDAR)
    std::size_t frames = 0;
    std::size_t keyframes = 0;
    std::size_t prior_only_frames = 0;        ///< frames whose scan match was refused
    std::size_t map_refinements = 0;          ///< 3D: scan-to-map refinements run
    std::size_t level_floor_refinements = 0;  ///< 3D: refinements held to the level floor
    std::size_t level_floor_skipped = 0;      ///< 3D: refinements the floor gates left out
    std::size_t partial_turns = 0;            ///< 3D: partial turns skipped (not in frames)
    int loop_closures = 0;                    ///< 2D path: loop edges accepted into the pose graph
    int graph_optimisations = 0;              ///< 2D path: pose-graph optimisations run
    int final_closures = 0;                   ///< 2D path: edges added by the final batch pass
    std::size_t odometry_samples = 0;
    double path_length = 0;      ///< [m]
    double processing_time = 0;  ///< [s] wall time of the odometry (reading included)
    double frames_per_second = 0;
    /// [s] time spent in the builders alone (odometry, mapping, keyframes, the 2D path's final
    /// pose-graph pass; not the reading, decompression and decoding of the rawlog)
    double odometry_time = 0;
    double odometry_frames_per_second = 0;
};

/// Builds the local map of one robot's rawlog and writes, each file atomically, into `out_dir`:
/// trajectory.tum (T_map_sensor of every frame), keyframes.tum, keyframes.simplemap (MRPT
/// CSimpleMap: robot pose + observation of every keyframe), map.ply (voxelised) and stats.json.
/// `labels` selects the sensor (empty: the first scan or LiDAR sensor found). Throws
/// std::runtime_error naming the file on bad input.
LocalMapReport runLocalMap(const std::filesystem::path& rawlog,
                           const std::filesystem::path& out_dir,
                           const AllParams& params,
                           const std::vector<std::string>& labels = {},
                           const core::ProgressFn& progress = {});

}  // namespace coopmap::apps
