// SPDX-License-Identifier: BSD-3-Clause
// LeGO-LOAM motion estimation (paper Sec. III-A): two-step Levenberg-Marquardt between consecutive
// turns, and scan-to-map refinement against the surrounding feature map.
#pragma once

#include <coopmap/localmap/lidar_features.h>
#include <coopmap/localmap/params.h>
#include <mrpt/poses/CPose3D.h>

#include <memory>
#include <optional>

namespace coopmap::localmap {

/// Result of the frame-to-frame step.
struct MotionEstimate {
    mrpt::poses::CPose3D T_prev_cur;  ///< current sensor pose in the previous one
    int plane_matches = 0;            ///< F_p points matched to ground plane blocks (step 1)
    int edge_matches = 0;             ///< F_e points matched to edge lines (step 2)
    /// Step 2 had too few matches and kept the prior's [t_x, t_y, yaw] (a view without edges
    /// to measure them, e.g. along a plain corridor).
    bool horizontal_from_prior = true;
};

/// Two-step LM: F_p of `cur` against ground plane blocks of f_p of `prev` gives [t_z, roll,
/// pitch]; then F_e against edge lines of f_e gives [t_x, t_y, yaw] with the first three fixed.
/// Both feature sets deskewed to their turn's start. `prior` starts the search and is a soft
/// constraint (prior_sigma_*; the rotation sigma is the IMU one if `imu_prior`), which holds the
/// directions the features leave free (a corridor's axis). A step without enough matches keeps
/// the prior's values.
[[nodiscard]] MotionEstimate estimateMotion(const FrameFeatures& prev,
                                            const FrameFeatures& cur,
                                            const mrpt::poses::CPose3D& prior,
                                            const OdometryParams& params,
                                            bool imu_prior = false);

/// Result of one scan-to-map refinement.
struct MapMatch {
    mrpt::poses::CPose3D T_map_sensor;
    int plane_matches = 0, edge_matches = 0;
    int iterations = 0;
    bool floor_used = false;  ///< the level-floor constraint took part
    bool ok = false;          ///< enough matches and converged; otherwise T_map_sensor is the prior
};

/// A floor plane n.x + d = 0 (n unit, pointing up: the sensor side has n.x + d > 0).
struct FloorPlane {
    Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
    double d = 0;
    int inliers = 0;
    double rms = 0;  ///< [m]
};

/// The floor plane of a turn's ground points (sensor frame) within `range` of the sensor
/// (horizontally): total least squares, trimmed twice to the points within 3 rms (at least 2 cm);
/// none with fewer than 100 inliers or an rms over 5 cm.
[[nodiscard]] std::optional<FloorPlane> fitFloor(const FeatureCloud& ground, double range);

/// The floor plane seen from a pose: `floor` (in the sensor frame) in the map frame.
[[nodiscard]] FloorPlane toMap(const FloorPlane& floor, const mrpt::poses::CPose3D& T_map_sensor);

/// The surrounding map Q: voxelised planar and edge features in the map frame.
class FeatureMap {
public:
    explicit FeatureMap(const MappingParams& params);
    ~FeatureMap();
    FeatureMap(FeatureMap&&) noexcept;
    FeatureMap& operator=(FeatureMap&&) noexcept;

    /// Adds a deskewed frame's f_p and f_e at T_map_sensor (voxel centroids).
    void insert(const FrameFeatures& f, const mrpt::poses::CPose3D& T_map_sensor);
    /// Point-to-plane (f_p) and point-to-line (f_e) Gauss-Newton against the features within
    /// map_radius of the prior's position; the prior is a soft constraint (map_prior_sigma_*).
    /// With `floor_sensor` (the turn's floor, sensor frame) and `floor_map` (the map's level
    /// floor), the turn's floor is also held to the map's (MappingParams::level_floor_*).
    /// `imu_aided`: the prior's roll and pitch come from an IMU-aided odometry and take
    /// map_prior_sigma_tilt; without an IMU they are no better than its yaw and take
    /// map_prior_sigma_rotation.
    [[nodiscard]] MapMatch refine(const FrameFeatures& f,
                                  const mrpt::poses::CPose3D& prior,
                                  const OdometryParams& odometry,
                                  const FloorPlane* floor_sensor = nullptr,
                                  const FloorPlane* floor_map = nullptr,
                                  bool imu_aided = true);
    [[nodiscard]] std::size_t planarSize() const;
    [[nodiscard]] std::size_t edgeSize() const;

    struct Layer;  ///< voxel centroids of one feature kind and their kd-trees

private:
    MappingParams params_;
    std::unique_ptr<Layer> planar_, edges_;
    Eigen::Vector3f built_at_{0, 0, 0};
};

}  // namespace coopmap::localmap
