// SPDX-License-Identifier: BSD-3-Clause
// `coopmap features IN -o OUT`: the geometric features of every keyframe (paper Sec. III-B), and
// with --truth their score against the simulator's truth (the paper's Table 4).
#pragma once

#include <coopmap/apps/all_params.h>
#include <coopmap/core/progress.h>

#include <array>
#include <filesystem>
#include <optional>
#include <string>

namespace coopmap::apps {

/// Options of runFeatures.
struct FeaturesOptions {
    bool png = false;                            ///< one image per keyframe
    std::optional<std::filesystem::path> truth;  ///< a `coopmap simulate` output folder
    std::optional<std::filesystem::path>
        scene;               ///< scene file (default: truth.json's built-in scene)
    int robot = 0;           ///< robot of truth.json (0: from the input's name)
    int keyframe_every = 0;  ///< 0: [localmap.mapping] keyframe_every
};

/// Per-type counts of the Table 4 score.
struct FittingTally {
    std::array<int, 6> truth{}, correct{}, wrong{};
    std::size_t keyframes_scored = 0;
    std::size_t not_scored = 0;  ///< truth items left out (r_c seen with too few faces)
    std::array<int, 6> not_extracted{}, merged{}, noise{},
        other_type{};  ///< misses by reason, per true type
    /// correct / truth of type t (NaN when the type does not occur).
    [[nodiscard]] double accuracy(int t) const;
    /// correct / (truth - not_extracted): the fitting alone, on the structures that gave a
    /// cluster of their own (NaN when none did).
    [[nodiscard]] double fittingAccuracy(int t) const;
    /// Sum of correct over sum of truth (NaN when there is no truth).
    [[nodiscard]] double overallAccuracy() const;
};

/// What runFeatures did.
struct FeaturesReport {
    std::string input_kind;  ///< "localmap" or "rawlog"
    std::size_t keyframes = 0;
    std::array<int, 6> G{};  ///< features of each type over all keyframes
    int noise_clusters = 0;
    double seconds_per_keyframe = 0;  ///< extraction + fitting
    std::optional<FittingTally> eval;
};

/// Computes the features of every keyframe of `input` (local-map folder or rawlog) and writes
/// features.json (and keyframe_NNNN.png with `png`; fitting_eval.json with `truth`) into out_dir,
/// each atomically. Throws std::runtime_error naming the file on bad input.
FeaturesReport runFeatures(const std::filesystem::path& input,
                           const std::filesystem::path& out_dir,
                           const AllParams& params,
                           const FeaturesOptions& options = {},
                           const core::ProgressFn& progress = {});

}  // namespace coopmap::apps
