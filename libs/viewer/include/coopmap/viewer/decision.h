// SPDX-License-Identifier: BSD-3-Clause
// The operator's decision on a merge and the outputs an accepted merge writes.
#pragma once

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

/// Outcome of recordDecision.
enum class RecordStatus {
    Written,         ///< decision.json (and for an acceptance the merged outputs) written
    WouldOverwrite,  ///< an accepted decision is already in the folder; nothing written
};

/// Writes the decision (and, when it is an acceptance, the merged outputs: global_map.ply with A
/// blue and B orange, robot_1.global.tum and robot_2.global.tum, the robots' trajectories in the
/// global frame) into `out_dir`, each file atomically. A previous accepted decision in out_dir is
/// only replaced when `overwrite`; otherwise nothing is written and WouldOverwrite is returned.
/// A rejection without a reason throws std::invalid_argument.
[[nodiscard]] RecordStatus recordDecision(const std::filesystem::path& out_dir,
                                          Decision decision,
                                          const RobotData& a,
                                          const RobotData& b,
                                          bool overwrite);

/// Current UTC time as ISO 8601 ("2026-01-02T03:04:05Z").
[[nodiscard]] std::string utcNow();

}  // namespace coopmap::viewer
