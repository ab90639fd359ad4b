// SPDX-License-Identifier: BSD-3-Clause
// Extraction of geometric features (paper Sec. III-B.1): one keyframe -> 2D clusters.
#pragma once

#include <coopmap/core/lidar_frame.h>
#include <coopmap/features/params.h>

#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

namespace coopmap::features {

/// How the z-axis correction (eq. 4) was obtained.
enum class GroundStatus {
    Fitted,           ///< ground plane fitted to the frame's ground points
    GravityFallback,  ///< too little ground: the given gravity vector levels the frame
    NoCorrection,     ///< too little ground and no gravity: frame used as is
    NotApplicable,    ///< 2D input (no heights)
};

/// Human-readable name of a GroundStatus ("fitted", "gravity", "none", "2d").
[[nodiscard]] const char* toString(GroundStatus s);

/// Ground plane n.p + d = 0 in the sensor frame, n pointing up (n.z > 0), d = sensor height.
struct GroundPlane {
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    double d = 0;     ///< [m] height of the sensor above the plane
    int inliers = 0;  ///< ground points that support the plane
    double rms = 0;   ///< [m] RMS distance of the inliers to the plane
};

/// One Euclidean cluster of 2D voxel centroids (z-corrected sensor frame, projected).
struct Cluster {
    std::vector<Eigen::Vector2d> points;  ///< [m] 2D voxel centroids
    double max_height = 0;  ///< [m] tallest original point above ground (NaN for 2D input)
};

/// Point counts after each stage (for reports and tests).
struct ExtractionCounts {
    int input = 0;  ///< points given
    int ground_candidates = 0;
    int height_kept = 0;      ///< after eq. 5
    int window_kept = 0;      ///< after eq. 7 (counted on raw points)
    int voxels_3d = 0;        ///< after eq. 6
    int voxels_2d = 0;        ///< after eq. 8 (min_voxel_returns, voxel_max_bottom, voxel_h_min)
    int voxels_overhead = 0;  ///< 2D voxels dropped: no return below voxel_max_bottom
    int voxels_low = 0;       ///< 2D voxels dropped: lower than h_min (voxel_h_min)
    int clusters_found = 0;   ///< before the two cluster filters
    int clusters_small = 0;   ///< dropped: fewer than min_cluster_points
    int clusters_low = 0;     ///< dropped: lower than h_min
};

/// Extraction result of one keyframe.
struct ExtractionResult {
    GroundStatus ground_status = GroundStatus::NoCorrection;
    GroundPlane ground;  ///< valid when ground_status == Fitted; else the assumed plane
    Eigen::Matrix3d R_calib = Eigen::Matrix3d::Identity();  ///< eq. 4: levels the sensor frame
    std::vector<Cluster> clusters;                          ///< kept clusters, largest first
    ExtractionCounts counts;
};

/// Fits the ground plane to the ground candidates (rings < ground_rings, or all points if the
/// frame has no ring information, and z < ground_max_z): deterministic RANSAC with the normal
/// within ground_max_tilt of the sensor z axis, then a least-squares refit on the inliers.
/// std::nullopt when fewer than ground_min_inliers support it.
[[nodiscard]] std::optional<GroundPlane> fitGroundPlane(std::span<const core::LidarPoint> points,
                                                        const ExtractionParams& p);

/// Rotation that takes the unit vector `up` to (0,0,1) (the smallest such rotation).
[[nodiscard]] Eigen::Matrix3d levelingRotation(const Eigen::Vector3d& up);

/// The whole extraction of a 3D frame (eq. 4-8, 2D voxels of fewer than min_voxel_returns raw
/// returns dropped, clustering, the two cluster filters).
/// `gravity_up`: the sensor-frame up direction from an IMU, used when the ground is too sparse.
[[nodiscard]] ExtractionResult extractClusters(
    std::span<const core::LidarPoint> points,
    const ExtractionParams& p,
    const std::optional<Eigen::Vector3d>& gravity_up = std::nullopt);

/// The 2D part (eq. 7-8, clustering, size filter) for a planar scan's points in the sensor
/// frame; the H_min filter does not apply (no heights).
[[nodiscard]] ExtractionResult extractClusters2D(std::span<const Eigen::Vector2d> points,
                                                 const ExtractionParams& p);

/// Euclidean clustering of 2D points with distance `tolerance` (grid hash, linear time).
/// Returns the clusters as index lists, in order of their first point.
[[nodiscard]] std::vector<std::vector<int>> euclideanClusters(
    std::span<const Eigen::Vector2d> points, double tolerance);

}  // namespace coopmap::features
