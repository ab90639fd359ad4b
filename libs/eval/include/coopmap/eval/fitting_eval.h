// SPDX-License-Identifier: BSD-3-Clause
// Scoring of the feature fitting against the simulator's truth, as the paper's Table 4: per type,
// the true structures a keyframe sees, those fitted with the right type, and the wrong fits.
#pragma once

#include <coopmap/eval/params.h>
#include <coopmap/features/keyframe_features.h>
#include <coopmap/sim/geometry.h>

#include <Eigen/Core>
#include <array>
#include <span>
#include <string>
#include <vector>

namespace coopmap::eval {

/// A structure, or one run of consecutive segments of a wall, that a keyframe sees (truth.json).
struct TruthItem {
    std::string id;
    int structure = -1;  ///< index into SceneGeometry::structures
    sim::StructureType type = sim::StructureType::WallLine;
    int piece = -1;  ///< walls: the piece and its segments first..last (last < first: wraps)
    int first_part = -1, last_part = -1;
    int faces = 0;  ///< rectangular columns: vertical faces seen
    /// walls: runs of other walls joined to this one at a seen common vertex (one feature)
    struct Run {
        int structure = -1, piece = -1, first_part = -1, last_part = -1;
    };
    std::vector<Run> joined;
};

/// Why a true structure was not fitted with its type.
enum class MissReason {
    None,          ///< fitted right
    NotExtracted,  ///< no cluster has 5 or more points on it (too few returns, too far)
    Merged,        ///< points of a cluster are on it, but its cluster is mostly on something else
    Noise,         ///< its cluster fitted no type
    OtherType,     ///< its cluster fitted another type
    NotScored,     ///< left out (r_c with fewer than rect_min_faces faces)
};
/// "none", "not_extracted", "merged", "noise", "other_type", "not_scored".
[[nodiscard]] const char* toString(MissReason r);

/// The score of one keyframe.
struct KeyframeFitScore {
    std::vector<int> feature_item;      ///< per feature: the truth item it belongs to (-1: none)
    std::vector<bool> feature_correct;  ///< per feature: the right type on its item (one per item)
    std::vector<int> cluster_item;      ///< per cluster: the truth item it belongs to (-1: none)
    std::vector<int> item_feature;      ///< per truth item: the feature fitted right (-1: none)
    std::vector<MissReason> item_miss;  ///< per truth item
    std::array<int, features::kNumFeatureTypes> truth{}, correct{}, wrong{};
};

/// Scores one keyframe. `cluster_points_world` holds every cluster's points (the extraction's
/// clusters, in order) in the world's XY plane. Each point goes to the nearest primitive of the
/// scene that reaches the 0.1-2.5 m band, if within point_tolerance, and through it to the truth
/// item (wall run or structure) that contains it. A cluster, and a feature (through its own points,
/// Feature::points; all of its cluster's if empty), belongs to the item holding at least
/// min_point_share of its points. A true structure is correct when a feature of its type belongs
/// to it (the one with most points if several); every other feature of a type is wrong for it
/// (a spurious feature, a duplicate on a split structure, or a structure of another type).
[[nodiscard]] KeyframeFitScore scoreKeyframe(
    const features::KeyframeFeatures& kf,
    const std::vector<std::vector<Eigen::Vector2d>>& cluster_points_world,
    const sim::SceneGeometry& geometry,
    std::span<const TruthItem> items,
    const FittingEvalParams& params);

/// [m] 2D distance from p to a primitive (segment, arc, cylinder surface or box outline).
[[nodiscard]] double distanceToPrimitive(const sim::Primitive& prim, const Eigen::Vector2d& p);

}  // namespace coopmap::eval
