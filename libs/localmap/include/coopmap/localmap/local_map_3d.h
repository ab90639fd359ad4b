// SPDX-License-Identifier: BSD-3-Clause
// A robot's local map from VLP-16 turns and IMU samples (the 3D path of paper Sec. III-A).
#pragma once

#include <coopmap/core/imu_sample.h>
#include <coopmap/core/keyframe.h>
#include <coopmap/core/trajectory.h>
#include <coopmap/localmap/lidar_features.h>
#include <coopmap/localmap/lidar_odometry.h>
#include <coopmap/localmap/params.h>

#include <deque>
#include <optional>
#include <vector>

namespace coopmap::localmap {

/// What one frame did.
struct LidarOdometryStep {
    mrpt::poses::CPose3D T_map_sensor;
    MotionEstimate motion;  ///< frame-to-frame result (identity for the first frame)
    bool mapped = false;    ///< a scan-to-map refinement ran and was accepted
    bool partial = false;   ///< a partial turn (OdometryParams::max_azimuth_gap), skipped
};

/// Feed IMU samples and LiDAR turns in time order. Keeps T_map_sensor of every frame (the map
/// frame is the first sensor pose) and a deskewed keyframe every keyframe_every frames.
class LocalMapBuilder3D {
public:
    LocalMapBuilder3D(const OdometryParams& odometry, const MappingParams& mapping);

    void addImu(const core::ImuSample& s);
    const LidarOdometryStep& addFrame(const core::LidarFrame& frame);

    [[nodiscard]] const core::Trajectory& trajectory() const { return trajectory_; }
    [[nodiscard]] const std::vector<core::Keyframe>& keyframes() const { return keyframes_; }
    [[nodiscard]] std::size_t frames() const { return frames_; }
    /// Mapping frames whose refinement was refused (the odometry pose was kept).
    [[nodiscard]] std::size_t priorOnlyFrames() const { return prior_only_; }
    /// Turns skipped as partial (OdometryParams::max_azimuth_gap): not in frames() nor in the
    /// trajectory.
    [[nodiscard]] std::size_t partialTurns() const { return partial_turns_; }
    /// Scan-to-map refinements run (every mapping_every-th frame and the frames checked out).
    [[nodiscard]] std::size_t refinements() const { return refinements_; }
    /// Refinements in which the level-floor constraint took part, and those it was gated out of.
    [[nodiscard]] std::size_t levelFloorRefinements() const { return floor_used_; }
    [[nodiscard]] std::size_t levelFloorSkipped() const { return floor_skipped_; }
    [[nodiscard]] const FeatureMap& map() const { return map_; }
    /// [rad/s] current gyro bias estimate (IMU frame), subtracted from every sample.
    [[nodiscard]] const Eigen::Vector3d& gyroBias() const { return gyro_bias_; }

private:
    /// The map poses' velocity over the last deskew_velocity_window frames in the sensor frame
    /// (constant twist: the chord between the first and last pose, in the rotation halfway
    /// between theirs), and the time it took; none without two poses or a positive span.
    struct MapMotion {
        Eigen::Vector3d velocity_sensor;  // [m/s]
        double span;                      // [s]
    };
    [[nodiscard]] std::optional<MapMotion> recentMapMotion() const;
    /// Gravity in the map frame from the IMU samples of the last half second, if the robot stood
    /// still over them (imu_translation).
    [[nodiscard]] std::optional<Eigen::Vector3d> standingGravity(
        const mrpt::poses::CPose3D& T_map_cur, const Eigen::Matrix3d& R_sensor_imu) const;
    void updateGyroBias(double t,
                        const mrpt::poses::CPose3D& T_map_cur,
                        const Eigen::Matrix3d& R_sensor_imu);

    OdometryParams odometry_;
    MappingParams mapping_;
    std::deque<core::ImuSample> imu_;
    std::vector<core::ImuSample> imu_scratch_;
    FeatureMap map_;
    std::optional<FrameFeatures> prev_;
    double prev_time_ = 0;
    std::optional<double> prev_prev_time_;  // the frame before prev_ (imu_translation)
    std::optional<Eigen::Vector3d> g_map_;  // [m/s^2] gravity in the map frame (imu_translation)
    mrpt::poses::CPose3D T_prev_cur_;       // last motion, the constant-velocity prior
    mrpt::poses::CPose3D T_map_prev_;
    std::optional<mrpt::poses::CPose3D> last_insert_;
    std::optional<FloorPlane> floor_map_;  // the first turn's floor, map frame (level_floor)
    core::Trajectory trajectory_;
    std::vector<core::Keyframe> keyframes_;
    LidarOdometryStep last_;
    std::size_t frames_ = 0, prior_only_ = 0, floor_used_ = 0, floor_skipped_ = 0, refinements_ = 0;
    std::size_t partial_turns_ = 0;
    Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();
    std::deque<std::pair<double, mrpt::poses::CPose3D>> recent_;  // (time, T_map_sensor): bias
    std::size_t bias_updates_ = 0;
    std::deque<std::pair<double, mrpt::poses::CPose3D>> map_poses_;        // deskew velocity window
    std::optional<std::pair<double, mrpt::poses::CPose3D>> last_refined_;  // prior_from_map
    bool blind_since_refined_ = false;  // a frame since then kept the prior's t_x, t_y, yaw
};

}  // namespace coopmap::localmap
