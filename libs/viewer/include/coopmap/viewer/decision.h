// SPDX-License-Identifier: BSD-3-Clause
// The operator's decision on a merge and the outputs an accepted merge writes.
#pragma once

#include <coopmap/apps/all_params.h>
#include <mrpt/poses/CPose2D.h>
#include <mrpt/poses/CPose3D.h>

#include <filesystem>
#include <optional>
#include <string>

#include "coopmap/viewer/review_data.h"

namespace coopmap::viewer {

/// What the operator decided about one pair and transform.
struct Decision {
    bool accepted = false;
    std::string reason;               ///< why (required for a rejection)
    std::filesystem::path match_dir;  ///< the match reviewed
    int a = 0, b = 0;                 ///< the keyframe pair
    mrpt::poses::CPose2D T_a_b;       ///< the transform decided on (after nudges and ICP)
    mrpt::poses::CPose3D T_global_b;  ///< robot B's map frame in the global (A's map) frame
    bool nudged = false;              ///< the operator moved the transform by hand
    bool refined = false;             ///< the final ICP was re-run
    std::optional<double> score;      ///< [m^2] the ICP score of the decided transform
    std::string time;                 ///< UTC, ISO 8601 (filled in by writeDecision if empty)
};

/// The decision recorded in `dir`/decision.json, if any. Throws naming the file if unreadable.
[[nodiscard]] std::optional<Decision> readDecision(const std::filesystem::path& dir);

/// Whether recordDecision wrote anything.
enum class RecordStatus {
    Written,         ///< decision.json (and for an acceptance the merged outputs) written
    WouldOverwrite,  ///< an accepted decision is already in the folder; nothing written
};

/// What `coopmap merge` (apps::runMerge) made of an accepted pair and transform.
struct MergeOutcome {
    bool joined = false;                             ///< robot B was placed in the global frame
    std::string reason;                              ///< why not, when not joined
    std::optional<mrpt::poses::CPose3D> T_global_b;  ///< B's map frame after merging
    double score = 0;                                ///< [m^2] final submap score
};

/// Outcome of recordDecision.
struct RecordResult {
    RecordStatus status = RecordStatus::Written;
    std::optional<MergeOutcome> merge;  ///< for a written acceptance
};

/// Records the decision in `out_dir`. An acceptance first writes the merged outputs with
/// apps::runMerge from the decided keyframe pair and T_global_b (merge.json, global_map.ply,
/// global_map.png, robot_0.global.tum, robot_1.global.tum, timing.json, report.html; each file
/// atomically), then decision.json with the merge's outcome; decision.json is always written
/// last. A previous accepted decision in out_dir is only replaced when `overwrite`; otherwise
/// nothing is written and the status is WouldOverwrite. A rejection without a reason throws
/// std::invalid_argument; a merge that fails throws (decision.json is then not written).
[[nodiscard]] RecordResult recordDecision(const std::filesystem::path& out_dir,
                                          Decision decision,
                                          const RobotData& a,
                                          const RobotData& b,
                                          const apps::AllParams& params,
                                          bool overwrite);

/// Current UTC time as ISO 8601 ("2026-01-02T03:04:05Z").
[[nodiscard]] std::string utcNow();

}  // namespace coopmap::viewer
