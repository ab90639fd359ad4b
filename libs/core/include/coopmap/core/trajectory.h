// SPDX-License-Identifier: BSD-3-Clause
// Time-stamped poses, with interpolation.
#pragma once

#include <mrpt/poses/CPose3D.h>

#include <optional>
#include <vector>

namespace coopmap::core {

/// One pose of a trajectory: `T_frame_body` at time `t`.
struct StampedPose {
    double t = 0;  ///< [s]
    mrpt::poses::CPose3D pose;
};

/// A trajectory: the pose of one body (usually the sensor) in one fixed frame, sorted by time.
/// Which frames are meant is said by the variable name, e.g. `Trajectory T_map_sensor`.
class Trajectory {
public:
    Trajectory() = default;
    explicit Trajectory(std::vector<StampedPose> poses);  ///< sorts by time

    void push_back(double t, const mrpt::poses::CPose3D& pose);  ///< t must not decrease
    [[nodiscard]] std::size_t size() const { return poses_.size(); }
    [[nodiscard]] bool empty() const { return poses_.empty(); }
    [[nodiscard]] const StampedPose& operator[](std::size_t i) const { return poses_[i]; }
    [[nodiscard]] const std::vector<StampedPose>& poses() const { return poses_; }
    [[nodiscard]] auto begin() const { return poses_.begin(); }
    [[nodiscard]] auto end() const { return poses_.end(); }

    /// Pose at time t (linear in translation, SLERP in rotation); nullopt outside the time span
    /// or where the bracketing poses are more than `max_gap` seconds apart.
    [[nodiscard]] std::optional<mrpt::poses::CPose3D> interpolate(double t,
                                                                  double max_gap = 1.0) const;
    /// [m] summed distance between consecutive positions.
    [[nodiscard]] double pathLength() const;
    /// Every pose left-multiplied by T (re-expresses the trajectory in another fixed frame).
    [[nodiscard]] Trajectory transformed(const mrpt::poses::CPose3D& T_new_old) const;

private:
    std::vector<StampedPose> poses_;
};

}  // namespace coopmap::core
