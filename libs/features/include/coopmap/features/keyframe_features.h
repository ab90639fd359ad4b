// SPDX-License-Identifier: BSD-3-Clause
// The geometric features of one keyframe (paper Sec. III-B): what the similarity stage needs.
#pragma once

#include <coopmap/core/keyframe.h>
#include <coopmap/core/scan_frame.h>
#include <coopmap/features/extraction.h>
#include <coopmap/features/params.h>
#include <mrpt/poses/CPose2D.h>

#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>
#include <vector>

namespace coopmap::features {

/// The six feature types, in the order of the attribute vector G = [a, b, c, d, e, f].
enum class FeatureType {
    l_w = 0,  ///< straight line of a wall
    a_w = 1,  ///< arc of a wall
    p_f = 2,  ///< polyline with one foot (corner)
    p_F = 3,  ///< polyline with several feet
    a_c = 4,  ///< arc of a cylinder (round column)
    r_c = 5,  ///< rectangle of a cylinder (rectangular column: two legs)
};
inline constexpr int kNumFeatureTypes = 6;

/// The paper's name: "l_w", "a_w", "p_f", "p_F", "a_c", "r_c".
[[nodiscard]] const char* toString(FeatureType t);

/// A feature's shape in one 2D frame.
struct FeatureGeometry {
    /// l_w: {start, end}; p_f, p_F, r_c: start, feet..., end; a_w, a_c: {arc start, arc end}.
    std::vector<Eigen::Vector2d> vertices;
    std::vector<Eigen::Vector2d> feet;                 ///< foot points (p_f, p_F, r_c)
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< a_w, a_c
    double radius = 0;                                 ///< [m] a_w, a_c
    double span = 0;  ///< [rad] a_w, a_c: counter-clockwise from vertices[0] to vertices[1]
};

/// One fitted feature.
struct Feature {
    FeatureType type = FeatureType::l_w;
    int cluster = -1;    ///< index into the extraction's clusters
    int num_points = 0;  ///< 2D voxel points it was fitted to
    /// Indices into the cluster's points of the points it was fitted to: all of them, unless
    /// the cluster was segmented into several features (doc/features.md, "Segmentation").
    std::vector<int> points;
    /// Beyond the paper: points of other clusters (or more of this one) that the feature was
    /// bridged to across an occlusion gap (doc/features.md, "Bridging"); num_points counts them.
    struct Part {
        int cluster = -1;
        std::vector<int> points;
    };
    std::vector<Part> joined;
    double fit_error = 0;       ///< [m] error_l, error_c, or the polyline / legs RMS
    double max_height = 0;      ///< [m] tallest original point above ground (NaN for 2D input)
    FeatureGeometry sensor;     ///< in the z-corrected sensor frame
    FeatureGeometry canonical;  ///< in the canonical frame (Step 3)
    /// [m] length: of the line, of the polyline, of the arc.
    [[nodiscard]] double length() const;
};

/// Direction relation of two line-like elements (paper Sec. III-C.2).
enum class Direction { Parallel = 0, Perpendicular = 1, Oblique = 2 };
/// "parallel", "perpendicular", "oblique".
[[nodiscard]] const char* toString(Direction d);

/// A relation between line element `seg_a` of feature `a` and `seg_b` of feature `b` (a < b).
/// Line elements: an l_w's line, each segment of p_f / p_F, each leg of r_c.
struct DirectionRelation {
    int a = 0, seg_a = 0, b = 0, seg_b = 0;
    Direction kind = Direction::Oblique;
    double angle = 0;  ///< [rad] acute angle between the two directions, [0, pi/2]
};

/// Per-keyframe result of extraction and fitting.
struct KeyframeFeatures {
    GroundStatus ground_status = GroundStatus::NoCorrection;
    GroundPlane ground;
    ExtractionCounts counts;
    std::vector<Feature> features;
    std::array<int, kNumFeatureTypes> G{};  ///< counts of l_w, a_w, p_f, p_F, a_c, r_c
    int noise_clusters = 0;                 ///< clusters that fitted no type

    /// Main line (Step 3): feature index (-1: none) and its line element.
    int main_feature = -1;
    int main_segment = 0;
    /// Canonical frame (Step 3): rotation about the sensor that makes the main line parallel to
    /// the x axis (none without a main line), then a translation that centres the bounding box
    /// of the features' points in the canonical square [0, canonical_size]^2 (no feature: the
    /// sensor goes to the square's centre). p_canon = T_canon_sensor (+) p_sensor.
    mrpt::poses::CPose2D T_canon_sensor;

    std::vector<DirectionRelation> relations;
    /// Bit k set when a relation of kind Direction(k) exists.
    unsigned relation_kinds = 0;
};

/// Where the clusters were seen from. `One`: one sensor pose at the origin (a keyframe), so
/// what lies nearer to the sensor shadows what lies behind it, and collinear line features
/// may be bridged across such shadows (FittingParams::bridge_max_gap, doc/features.md
/// "Bridging"). `Several`: a cloud gathered from several poses (the similarity stage's
/// neighbourhoods), where nearer points shadow nothing: never bridged.
enum class Viewpoint { Several, One };

/// Fitting (Sec. III-B.2, the four steps) on the clusters of one keyframe (`Viewpoint::One`,
/// the default) or of a cloud gathered from several poses (`Several`).
[[nodiscard]] KeyframeFeatures fitFeatures(std::span<const Cluster> clusters,
                                           const FittingParams& p,
                                           Viewpoint viewpoint = Viewpoint::One);

/// Extraction + fitting of a 3D keyframe.
[[nodiscard]] KeyframeFeatures computeFeatures(
    std::span<const core::LidarPoint> points,
    const ExtractionParams& ep,
    const FittingParams& fp,
    const std::optional<Eigen::Vector3d>& gravity_up = std::nullopt);

/// Extraction + fitting of a planar scan (points in the sensor frame).
[[nodiscard]] KeyframeFeatures computeFeatures2D(std::span<const Eigen::Vector2d> points,
                                                 const ExtractionParams& ep,
                                                 const FittingParams& fp);

/// Extraction + fitting of a planar scan's valid returns.
[[nodiscard]] KeyframeFeatures computeFeatures(const core::ScanFrame& scan,
                                               const ExtractionParams& ep,
                                               const FittingParams& fp);

/// Extraction + fitting of a keyframe (3D turn or 2D scan). `gravity_up` as for 3D frames.
[[nodiscard]] KeyframeFeatures computeFeatures(
    const core::Keyframe& kf,
    const ExtractionParams& ep,
    const FittingParams& fp,
    const std::optional<Eigen::Vector3d>& gravity_up = std::nullopt);

}  // namespace coopmap::features
