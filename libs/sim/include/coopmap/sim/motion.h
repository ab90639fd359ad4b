// SPDX-License-Identifier: BSD-3-Clause
// Robot motion along a waypoint route: a differential-drive base with speed, acceleration and
// turn-rate limits (pure pursuit), on a floor with small bumps (roll and pitch).
#pragma once

#include <coopmap/core/trajectory.h>
#include <coopmap/sim/params.h>
#include <coopmap/sim/scene.h>
#include <mrpt/poses/CPose3D.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace coopmap::sim {

/// The planar state of the base at one instant.
struct MotionState {
    double t = 0;  ///< [s] since the robot's start
    double x = 0, y = 0;
    double yaw = 0;  ///< [rad] unwrapped
    double v = 0;    ///< [m/s] forward speed
    double w = 0;    ///< [rad/s] yaw rate
    double s = 0;    ///< [m] distance driven
};

/// A robot's planned motion, sampled at 1 kHz; poses between samples are interpolated.
class RobotMotion {
public:
    /// Plans the run. Throws std::runtime_error naming the robot if it cannot reach its goal.
    /// `seed` sets the phases of the floor bumps.
    RobotMotion(const RobotRoute& route,
                const MotionParams& params,
                double floor_z,
                std::uint64_t seed);

    /// [s] from the start (standing still first) to stopping at the goal.
    [[nodiscard]] double duration() const { return samples_.back().t; }
    /// The planar state at `t` (clamped to [0, duration]).
    [[nodiscard]] MotionState state(double t) const;
    /// The base on the floor in the world (z = floor, roll/pitch from the floor bumps).
    [[nodiscard]] mrpt::poses::CPose3D T_world_robot(double t) const;
    /// Same as an Eigen isometry (faster for ray casting).
    [[nodiscard]] Eigen::Isometry3d isoWorldRobot(double t) const;
    [[nodiscard]] const std::vector<MotionState>& samples() const { return samples_; }
    [[nodiscard]] const std::string& name() const { return name_; }
    /// [m] path length driven.
    [[nodiscard]] double distance() const { return samples_.back().s; }
    /// [m/s] highest speed reached.
    [[nodiscard]] double topSpeed() const;

    static constexpr double kDt = 1e-3;  ///< [s] planning step

private:
    [[nodiscard]] double roll(double s) const;
    [[nodiscard]] double pitch(double s) const;

    std::string name_;
    MotionParams params_;
    double floor_z_ = 0;
    double phase_[4] = {0, 0, 0, 0};
    std::vector<MotionState> samples_;
};

/// The trajectory of a frame mounted on the robot (`T_robot_frame`), sampled every `period`
/// seconds from 0 to the end of the run, with times offset by `t0`.
[[nodiscard]] core::Trajectory sampleTrajectory(const RobotMotion& m,
                                                const mrpt::poses::CPose3D& T_robot_frame,
                                                double t0,
                                                double period);

}  // namespace coopmap::sim
