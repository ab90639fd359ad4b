// SPDX-License-Identifier: BSD-3-Clause
// What coopmap-viewer reviews, loaded without a display: a `coopmap match` folder (or a
// `coopmap run` folder holding one), and the two robots' local maps it refers to.
#pragma once

#include <coopmap/apps/keyframe_source.h>
#include <coopmap/core/keyframe.h>
#include <coopmap/core/progress.h>
#include <coopmap/core/trajectory.h>
#include <coopmap/io/ply.h>
#include <coopmap/similarity/match.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>

#include <Eigen/Core>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace coopmap::viewer {

/// One pair that reached the ICP stage, as match.json lists it.
struct CandidateInfo {
    int a = 0, b = 0;  ///< keyframe indices of robot A and robot B
    double p_av = std::numeric_limits<double>::quiet_NaN();
    double p_dv = std::numeric_limits<double>::quiet_NaN();
    double score = std::numeric_limits<double>::quiet_NaN();  ///< [m^2] ICP score (NaN: none)
    double matched_fraction = std::numeric_limits<double>::quiet_NaN();
    double submap_score = std::numeric_limits<double>::quiet_NaN();  ///< [m^2]
    int quarter_turns = 0;
    bool accepted = false;
    mrpt::poses::CPose2D T_a_b;  ///< B's levelled sensor frame in A's
};

/// A `coopmap match` output folder.
struct MatchSummary {
    std::filesystem::path dir;
    std::filesystem::path localmap_a, localmap_b;  ///< "a" and "b" of match.json
    Eigen::MatrixXf P_av, P_dv;                    ///< rows A, columns B; NaN: not computed
    Eigen::MatrixXf stage;                         ///< similarity::Stage per pair (NaN: unknown)
    similarity::Funnel funnel;
    std::vector<CandidateInfo> candidates;  ///< best (lowest score) first
    int best = -1;                          ///< index into candidates of match.json's best; -1
    std::string no_overlap_reason;

    /// The candidate of pair (a, b), or -1.
    [[nodiscard]] int findCandidate(int a, int b) const;
};

/// Reads match.json, P_av.csv, P_dv.csv and stages.csv (the CSVs are optional; a missing one
/// leaves an empty matrix). Throws std::runtime_error naming the file on bad input.
[[nodiscard]] MatchSummary loadMatchSummary(const std::filesystem::path& match_dir);

/// Reads a CSV matrix written by `coopmap match` (empty cells are NaN). Throws naming the file
/// and line on a malformed or ragged file.
[[nodiscard]] Eigen::MatrixXf loadCsvMatrix(const std::filesystem::path& csv);

/// merge.json of a `coopmap run` / `coopmap merge` folder: the robots' local maps in the global
/// frame.
struct MergeSummary {
    std::filesystem::path file;
    /// T_global_robot per local-map folder (as written in merge.json, made absolute).
    std::map<std::filesystem::path, mrpt::poses::CPose3D> T_global_map;
};

/// Reads the fields of merge.json the viewer uses; nullopt when `file` does not exist. Throws
/// naming the file when it exists and cannot be parsed.
[[nodiscard]] std::optional<MergeSummary> loadMergeSummary(const std::filesystem::path& file);

/// What a folder given to the viewer holds.
struct ReviewInput {
    std::filesystem::path root;       ///< the folder opened
    std::filesystem::path match_dir;  ///< the match folder reviewed
    std::optional<std::filesystem::path> merge_json;
};

/// Resolves a folder: a `coopmap match` output (match.json in it), or a `coopmap run` output
/// (merge.json and/or match folders below it; the first match folder in name order is
/// reviewed). Throws std::runtime_error naming the folder when it is neither.
[[nodiscard]] ReviewInput resolveReviewInput(const std::filesystem::path& folder);

/// A robot's local map.
struct RobotData {
    std::filesystem::path dir;
    std::string name;  ///< folder name
    apps::KeyframeSourceInfo source;
    std::vector<core::Keyframe> keyframes;        ///< in order; keyframes[i].index == i normally
    core::Trajectory trajectory;                  ///< T_map_sensor of every frame (trajectory.tum)
    std::vector<io::ColoredPoint> map;            ///< map.ply (empty if absent)
    std::optional<std::filesystem::path> rawlog;  ///< stats.json "input", when it exists

    /// Position in `keyframes` of keyframe `index`, or -1.
    [[nodiscard]] int positionOf(int index) const;
};

/// Loads a local-map folder (keyframes.simplemap through apps::forEachKeyframe, trajectory.tum,
/// map.ply). `progress` is called per keyframe. Throws naming the file on bad input.
[[nodiscard]] RobotData loadRobot(const std::filesystem::path& localmap_dir,
                                  int keyframe_every,
                                  const core::ProgressFn& progress = {});

}  // namespace coopmap::viewer
