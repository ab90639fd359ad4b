// SPDX-License-Identifier: BSD-3-Clause
// The 2D path of local map construction: scan-to-map ICP odometry for planar laser scans.
#pragma once

#include <coopmap/core/imu_sample.h>
#include <coopmap/core/scan_frame.h>
#include <coopmap/localmap/params.h>
#include <mrpt/poses/CPose2D.h>

#include <functional>
#include <memory>
#include <optional>
#include <vector>

namespace coopmap::localmap {

/// What one scan did to the estimate.
struct ScanOdometry2DStep {
    mrpt::poses::CPose2D T_map_robot;  ///< robot pose in the local map after this scan
    bool icp_used = false;             ///< false: the prior was kept (first scan, poor match)
    double goodness = 0;               ///< share of scan points matched (inliers)
    int iterations = 0;
    bool keyscan = false;     ///< the scan was added to the local map
    bool degenerate = false;  ///< a translation direction was left to the prior (corridor)
    /// ICP start that won: 0 = odometry, 1 = constant velocity, 2 = rescue, 3 = multi-start
    int hypothesis = 0;
    bool multi_start = false;   ///< the match was doubtful and retried from several starts
    double score = 0;           ///< multi-start score of the result kept (when multi_start)
    double min_constraint = 0;  ///< ICP's weakest translational constraint (effective points)
    /// Unit direction (map frame) of that weakest constraint, signed to point ahead of the prior.
    Eigen::Vector2d weak_direction = Eigen::Vector2d::UnitX();
    mrpt::poses::CPose2D prior;     ///< T_map_robot predicted from odometry before the ICP
    double odometry_scale = 1;      ///< translation factor of the odometry calibration
    double odometry_yaw_scale = 1;  ///< yaw factor of the odometry calibration
    bool doubtful = false;          ///< a large correction without a clearly better fit (refused)
    /// The correction along the weakest direction was beyond the odometry gate and that direction
    /// was held at the start (ScanOdometry2DParams::weak_gate_min_points).
    bool weak_held = false;
    /// [m] the chosen ICP result's move along its weakest direction from the gate's reference
    /// (the odometry prior; the constant-velocity prediction when that start won outright),
    /// before the gate, signed like weak_direction; 0 when the ICP did not run.
    double weak_along = 0;
    mrpt::poses::CPose2D unheld;  ///< T_map_robot of the chosen ICP result before the gate
    double path = 0;              ///< [m] path travelled up to this scan (estimate)
    /// Covariance (x, y, phi) of the scan-to-map ICP result (Icp2DResult::covariance); large
    /// when the ICP was not used.
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity() * 1e6;
    std::vector<Eigen::Vector2d> points;  ///< the scan's (thinned) points in the robot frame
};

/// The valid returns of `scan` in the robot frame at the scan's stamp, each beam moved by the
/// robot's motion between its own time and the stamp: constant velocity `v` = (vx, vy, omega)
/// [m/s, rad/s] in the robot frame, beam i of N taken at stamp + (i / (N - 1) - stamp_at)
/// sweep_time. With sweep_time = 0 (or v = 0): the returns as they are.
std::vector<Eigen::Vector2d> deskewedRobotPoints(const core::ScanFrame& scan,
                                                 const Eigen::Vector3d& v,
                                                 double sweep_time,
                                                 double stamp_at);

/// Scan-to-map odometry: each scan is aligned (point-to-line ICP, icp_2d.h) to the voxelised map
/// of the recent keyscans around the robot, starting from and weakly tied to the wheel-odometry
/// increment (or a constant-velocity guess without odometry). The first scan defines the map frame:
/// its robot pose is the origin. Stateful; feed scans in time order.
class ScanOdometry2D {
public:
    explicit ScanOdometry2D(const ScanOdometry2DParams& params);
    ~ScanOdometry2D();
    ScanOdometry2D(const ScanOdometry2D&) = delete;
    ScanOdometry2D& operator=(const ScanOdometry2D&) = delete;

    /// Processes one scan; `T_odom_robot` is the wheel odometry at the scan's time, if any.
    ScanOdometry2DStep process(const core::ScanFrame& scan,
                               const std::optional<mrpt::poses::CPose2D>& T_odom_robot);

    /// The current local map (keyscan points in the map frame).
    [[nodiscard]] std::vector<Eigen::Vector2d> mapPoints() const;

    /// Moves the estimate (the current pose and every keyscan of the local map, each given with
    /// the path travelled when it was taken) into a corrected frame, e.g. after a loop closure,
    /// and rebuilds the local map from the moved keyscans.
    void remap(const std::function<mrpt::poses::CPose2D(const mrpt::poses::CPose2D&, double)>& f);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace coopmap::localmap
