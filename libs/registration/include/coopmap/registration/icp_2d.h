// SPDX-License-Identifier: BSD-3-Clause
// Point-to-line ICP in 2D (Gauss-Newton, Huber weights, optional pose prior).
//
// Why not mrpt::slam::CICP: its 2D methods are point-to-point. On walls sampled differently by two
// scans that leaves a bias (the synthetic loop in scan_odometry_2d_test drifts 0.15 m at 3 cm noise
// with tuned CICP, under 0.05 m with this); point-to-line also converges in fewer iterations and
// a prior keeps corridors (unconstrained along their axis) from sliding.
#pragma once

#include <mrpt/poses/CPose2D.h>

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace coopmap::registration {

/// Reference points with normals, and a kd-tree over them (MRPT's nanoflann wrapper).
class LineMap2D {
public:
    /// Builds the normals from the `neighbours` nearest points (PCA); points whose neighbourhood
    /// is not line-like (corners, clutter) keep a lower weight.
    explicit LineMap2D(std::vector<Eigen::Vector2d> points, int neighbours = 6);
    ~LineMap2D();
    LineMap2D(LineMap2D&&) noexcept;
    LineMap2D& operator=(LineMap2D&&) noexcept;

    [[nodiscard]] std::size_t size() const { return points_.size(); }
    [[nodiscard]] const std::vector<Eigen::Vector2d>& points() const { return points_; }
    [[nodiscard]] const std::vector<Eigen::Vector2d>& normals() const { return normals_; }
    /// Index of the nearest point and its squared distance; nullopt if the map is empty.
    [[nodiscard]] std::optional<std::pair<std::size_t, double>> nearest(
        const Eigen::Vector2d& q) const;

private:
    std::vector<Eigen::Vector2d> points_, normals_;
    std::vector<double> weights_;
    struct Tree;
    std::unique_ptr<Tree> tree_;
    friend struct Icp2DSolver;
};

/// Settings of alignPointToLine.
struct Icp2DSettings {
    int max_iterations = 30;
    double max_distance_start = 1.0;  ///< [m] correspondence gate at the first iteration
    double max_distance_end = 0.2;    ///< [m] gate reached after a few iterations
    double huber = 0.05;              ///< [m] Huber threshold on the point-to-line residual
    double point_sigma = 0.03;        ///< [m] residual sigma: weighs the points against the prior
    /// Prior on the pose (information matrix over x, y, phi in the map frame); zero = none.
    Eigen::Matrix3d prior_information = Eigen::Matrix3d::Zero();
    /// Degeneracy handling (0 = off): translation directions in which the scan's constraint,
    /// sum over matches of w (n . u)^2 (an effective number of line-like points facing u), is
    /// below this are left to the prior (solution remapping after Zhang et al., ICRA 2016).
    /// Needs a prior. In a corridor the along-axis constraint comes only from the noise of the
    /// map normals and pulls the estimate towards the map's own (lagging) copy of the walls.
    double degenerate_min_points = 0;
};

/// Outcome of alignPointToLine.
struct Icp2DResult {
    mrpt::poses::CPose2D pose;  ///< T_map_scan
    int iterations = 0;
    double inlier_fraction = 0;  ///< share of scan points matched within max_distance_end
    double rms = 0;              ///< [m] RMS point-to-line residual of those inliers
    bool converged = false;
    /// Smallest translational constraint of the final inliers (effective points, see
    /// Icp2DSettings::degenerate_min_points); always computed.
    double min_constraint = 0;
    /// Unit translation direction (map frame) of that smallest constraint; its sign is arbitrary.
    Eigen::Vector2d weak_direction = Eigen::Vector2d::UnitX();
    bool degenerate = false;  ///< a translation direction was left to the prior (last iteration)
    /// Covariance of `pose` (x, y, phi) from the final correspondences: sigma^2 (J^T W J)^-1 with
    /// sigma the inlier residual RMS; directions the scan does not constrain (a corridor's
    /// axis) get a large variance (1e6 when singular). Treats points as independent, so it is
    /// optimistic by the correlation of neighbouring points, and noise that tilts the PCA normals
    /// makes a corridor look slightly constrained along its axis (see the test).
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity() * 1e6;
};

/// Aligns `scan` (points in its own frame) to `map`, starting from `initial` = T_map_scan, which is
/// also the prior's mean.
[[nodiscard]] Icp2DResult alignPointToLine(const LineMap2D& map,
                                           std::span<const Eigen::Vector2d> scan,
                                           const mrpt::poses::CPose2D& initial,
                                           const Icp2DSettings& settings);

/// Agreement of a scan with a map at a pose: nearest-neighbour distances of the scan points.
struct AlignmentScore {
    double mean_squared = 0;      ///< [m^2] mean squared distance of the matched points
    double matched_fraction = 0;  ///< share of scan points with a map point within the gate
    std::size_t matched = 0;
};

/// Scores `scan` placed at `T_map_scan` against `map`: points farther than `max_distance` from
/// any map point are unmatched. The similarity stage's ICP score (METHOD_NOTES C.3).
[[nodiscard]] AlignmentScore scoreAlignment(const LineMap2D& map,
                                            std::span<const Eigen::Vector2d> scan,
                                            const mrpt::poses::CPose2D& T_map_scan,
                                            double max_distance);

/// How well a scan placed at a pose explains a local map, for choosing between ICP results from
/// different starts (ICP's own residual cannot: each result fits its own inliers). Two parts:
/// - `tight_fraction`: share of scan points within `near` of a map point and within
///   `tight_gate` of its line (the map point's normal): a 5 deg yaw error in a small room still
///   matches everything at ICP's 0.2 m gate, not at 3 cm;
/// - `see_through`: share of the map points in the scan's view that lie in space the scan sees
///   as free (closer to the sensor than the scan's return in their bearing bin by more than
///   `free_margin`): a wrong pose puts walls in front of the returns (seen through walls).
struct ScanMatchScore {
    double tight_fraction = 0;
    double see_through = 0;
    std::size_t in_view = 0;     ///< map points in a bearing bin with a return, within range
    std::size_t violations = 0;  ///< of those, the ones in free space
};

/// Scores `scan` (points in the robot frame; the sensor at `sensor_robot` in that frame) placed at
/// `T_map_robot` against `map`. Bearing bins of `bin` [rad] around the sensor hold the nearest
/// return of the scan; map points farther than the farthest return are ignored.
[[nodiscard]] ScanMatchScore scoreScanMatch(const LineMap2D& map,
                                            std::span<const Eigen::Vector2d> scan,
                                            const mrpt::poses::CPose2D& T_map_robot,
                                            const Eigen::Vector2d& sensor_robot,
                                            double tight_gate,
                                            double near,
                                            double free_margin,
                                            double bin);

/// Agreement of two clouds both ways (the similarity and merge stages' ICP score).
struct TwoWayScore {
    /// [m^2] mean squared nearest-neighbour distance over the points of both clouds, each looked
    /// up in the other; unmatched points (farther than the gate) count at the gate.
    double score = 0;
    double matched_fraction = 0;  ///< the smaller share of either cloud matched within the gate
};

/// Scores cloud B placed at `T_a_b` against cloud A, both ways, with distance gate `gate`.
[[nodiscard]] TwoWayScore twoWayScore(const LineMap2D& map_a,
                                      const LineMap2D& map_b,
                                      const mrpt::poses::CPose2D& T_a_b,
                                      double gate);

}  // namespace coopmap::registration
