// SPDX-License-Identifier: BSD-3-Clause
// `coopmap merge A.localmap B.localmap [...] -o OUT`: the robots' local maps in one global frame
// (paper Sec. III-D, IV-E; METHOD_NOTES D).
#pragma once

#include <coopmap/apps/all_params.h>
#include <coopmap/core/progress.h>
#include <coopmap/core/trajectory.h>
#include <coopmap/merge/pair_merge.h>
#include <coopmap/merge/robot_graph.h>
#include <coopmap/similarity/descriptor.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace coopmap::apps {

/// A robot's local-map folder, loaded once: keyframe descriptors (features computed), the
/// trajectory of every frame and the keyframes' 3D poses.
struct LocalMapData {
    std::filesystem::path dir;
    std::vector<similarity::KeyframeDescriptor> keyframes;
    core::Trajectory trajectory;      ///< trajectory.tum: T_map_sensor of every frame
    core::Trajectory keyframe_poses;  ///< keyframes.tum
    double features_time = 0;         ///< [s] to compute the descriptors
    /// Levels the map frame (the first sensor pose, which may be tilted): a pure rotation taking
    /// the map's up direction (the mean floor normal of the 3D keyframes) to +z. Identity for
    /// 2D maps or when no floor was fitted.
    mrpt::poses::CPose3D T_level_map;
    std::size_t floor_normals = 0;  ///< keyframes whose floor normal went into T_level_map
};

/// Loads a local-map folder. Throws std::runtime_error naming the folder or file on bad input.
[[nodiscard]] LocalMapData loadLocalMap(const std::filesystem::path& dir, const AllParams& params);

/// How to merge.
struct MergeOptions {
    /// Case 1: the robot pairs known to overlap (indices into the local maps). Empty: case 2,
    /// every pair is tried.
    std::vector<std::pair<int, int>> pairs;
    /// Two robots only (the viewer): merge from this keyframe pair (descriptor positions) and
    /// this initial T_mapa_mapb instead of the match's best pair.
    std::optional<std::pair<int, int>> keyframe_pair;
    std::optional<mrpt::poses::CPose2D> initial_T_mapa_mapb;
    bool write_match_folders = true;  ///< match_<a>_<b>/ (match.json, CSVs, heatmaps) per pair
    /// Start of the wall time reported as timing.json's wall_to_global_map (default: the call).
    std::optional<std::chrono::steady_clock::time_point> wall_start;
};

/// One robot pair that was tried.
struct PairOutcome {
    int a = 0, b = 0;
    similarity::MatchResult match;
    merge::PairMerge merge;
    double z_offset = 0;                    ///< [m] height of B's map origin in A's map
    double match_time = 0, merge_time = 0;  ///< [s]
};

/// The funnel and the merge of one robot pair, as `coopmap merge` and `coopmap match` run them:
/// the merge is tried on the paper's ICP stage, then (no merge) on the stage widened until the
/// pair merges (matchWidening's steps, the accept score kept: the merge's own checks judge the
/// candidates; [merge] ambiguity_ratio judges whole merges).
struct MatchedMerge {
    similarity::MatchResult match;
    merge::PairMerge merge;
    double match_time = 0, merge_time = 0;  ///< [s]
};
[[nodiscard]] MatchedMerge matchAndMerge(std::span<const similarity::KeyframeDescriptor> a,
                                         std::span<const similarity::KeyframeDescriptor> b,
                                         const AllParams& params,
                                         bool full_distribution);

/// What runMerge did.
struct MergeReport {
    std::vector<PairOutcome> pairs;
    std::vector<merge::RobotEdge> edges;  ///< after the loop check (accepted / reason)
    merge::GlobalFrames frames;
    double load_time = 0, match_time = 0, merge_time = 0, write_time = 0;  ///< [s]
    double refine_time = 0;  ///< [s] the joint refinement (included in merge_time)
};

/// The robot pairs of case 1 from "0-1,1-2". Throws std::invalid_argument on a malformed list
/// or an index outside [0, n).
[[nodiscard]] std::vector<std::pair<int, int>> parseRobotPairs(const std::string& list, int n);

/// Merges the local maps and writes into out_dir (each file atomically): merge.json,
/// global_map.ply (voxelised, coloured by robot), global_map.png (top view),
/// robot_<k>.global.tum (k = position in `localmaps`, robots of the global component only),
/// timing.json, report.html, and match_<a>_<b>/ per pair tried. Robots that cannot be joined
/// are reported in merge.json, not forced. `extra_timing` entries are added to timing.json.
MergeReport runMerge(const std::vector<std::filesystem::path>& localmaps,
                     const std::filesystem::path& out_dir,
                     const AllParams& params,
                     const MergeOptions& options = {},
                     const std::vector<std::pair<std::string, double>>& extra_timing = {});

/// The same on local maps already loaded.
MergeReport runMerge(const std::vector<LocalMapData>& robots,
                     const std::filesystem::path& out_dir,
                     const AllParams& params,
                     const MergeOptions& options = {},
                     const std::vector<std::pair<std::string, double>>& extra_timing = {});

}  // namespace coopmap::apps
