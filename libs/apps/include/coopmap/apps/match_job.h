// SPDX-License-Identifier: BSD-3-Clause
// `coopmap match A.localmap B.localmap -o DIR`: the most similar keyframe pair of two robots.
#pragma once

#include <coopmap/apps/all_params.h>
#include <coopmap/core/keyframe.h>
#include <coopmap/core/progress.h>
#include <coopmap/features/extraction.h>
#include <coopmap/features/keyframe_features.h>
#include <coopmap/similarity/match.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace coopmap::apps {

/// What the feature and similarity stages make of one keyframe.
struct KeyframeAnalysis {
    features::ExtractionResult extraction;
    features::KeyframeFeatures features;        ///< with the extraction's ground status and counts
    similarity::KeyframeDescriptor descriptor;  ///< T_map_sensor: the keyframe's, projected
};

/// Extraction, fitting and describeKeyframe of one keyframe (a LiDAR turn or a laser scan),
/// exactly as `coopmap match` computes them.
[[nodiscard]] KeyframeAnalysis analyzeKeyframe(const core::Keyframe& kf, const AllParams& params);

/// The similarity descriptors of every keyframe of a local-map folder (features computed from
/// keyframes.simplemap). Throws std::runtime_error naming the folder or file on bad input.
/// `up_in_map`, if given, receives the floor normal of every 3D keyframe whose ground plane was
/// fitted, in the local map's frame (the map's up direction as each keyframe sees it).
[[nodiscard]] std::vector<similarity::KeyframeDescriptor> loadKeyframeDescriptors(
    const std::filesystem::path& localmap_dir,
    const AllParams& params,
    std::vector<Eigen::Vector3d>* up_in_map = nullptr);

/// What runMatch did.
/// How far the merge (and so `coopmap match`, which runs matchAndMerge) widens its ICP stage:
/// to at most [merge] fallback_keep_best pairs, the accept score kept (score_share 1: the
/// merge's own checks judge the candidates). The caller sets `enough` (the pair merges).
[[nodiscard]] similarity::Widening matchWidening(const AllParams& params);

struct MatchReport {
    similarity::MatchResult result;
    std::size_t keyframes_a = 0, keyframes_b = 0;
    double features_time = 0;  ///< [s] feature extraction and fitting of both robots
    int widened_to = 0;        ///< ICP stage widened to this many pairs (0: not widened)
};

/// Matches two local maps as the merge does (matchAndMerge: match.json's funnel, candidates and
/// widened_to are the merge's match) and writes match.json, P_av.csv, P_dv.csv, stages.csv (the
/// stage each pair reached, similarity::Stage), P_av.png and P_dv.png (heatmaps: rows robot A,
/// columns robot B, colour bar, the best pair marked) into out_dir.
MatchReport runMatch(const std::filesystem::path& localmap_a,
                     const std::filesystem::path& localmap_b,
                     const std::filesystem::path& out_dir,
                     const AllParams& params);

/// Writes the outputs of runMatch for a match already computed (a, b: the descriptors of the
/// local maps in folders localmap_a, localmap_b). `merge_reason`: the best pair was verified by
/// the merge (empty: it merged; else why not, and then there is no best pair); none: not asked.
void writeMatchOutputs(const std::filesystem::path& out_dir,
                       const std::filesystem::path& localmap_a,
                       const std::filesystem::path& localmap_b,
                       std::span<const similarity::KeyframeDescriptor> a,
                       std::span<const similarity::KeyframeDescriptor> b,
                       const similarity::MatchResult& r,
                       double features_time,
                       int widened_to = 0,
                       const std::optional<std::string>& merge_reason = std::nullopt);

/// Writes a matrix as a heatmap PNG (NaN cells grey), with a colour bar from `lo` to `hi`, an
/// optional marked cell, and the title; atomically.
void saveHeatmap(const std::filesystem::path& png,
                 const Eigen::MatrixXf& m,
                 float lo,
                 float hi,
                 const std::string& title,
                 std::optional<std::pair<int, int>> mark = std::nullopt);

}  // namespace coopmap::apps
