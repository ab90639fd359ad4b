// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/sim/params.h"

namespace coopmap::sim {
using core::require;

void LidarModelParams::validate() const {
    require(rotation_rate >= 5 && rotation_rate <= 20,
            "rotation_rate",
            rotation_rate,
            "VLP-16 turns at 5-20 Hz");
    require(range_noise >= 0, "range_noise", range_noise, "must be >= 0");
    require(min_range >= 0 && min_range < max_range,
            "min_range",
            min_range,
            "must be in [0, max_range)");
    require(dropout >= 0 && dropout < 1, "dropout", dropout, "must be in [0, 1)");
    require(mount_height > 0, "mount_height", mount_height, "must be > 0");
}

void ImuModelParams::validate() const {
    require(rate > 0, "rate", rate, "must be > 0");
    require(gyro_noise >= 0, "gyro_noise", gyro_noise, "must be >= 0");
    require(accel_noise >= 0, "accel_noise", accel_noise, "must be >= 0");
    require(gyro_bias_walk >= 0, "gyro_bias_walk", gyro_bias_walk, "must be >= 0");
    require(accel_bias_walk >= 0, "accel_bias_walk", accel_bias_walk, "must be >= 0");
    require(gyro_bias_init >= 0, "gyro_bias_init", gyro_bias_init, "must be >= 0");
    require(accel_bias_init >= 0, "accel_bias_init", accel_bias_init, "must be >= 0");
}

void MotionParams::validate() const {
    require(max_speed > 0 && max_speed <= 3, "max_speed", max_speed, "must be in (0, 3]");
    require(max_accel > 0, "max_accel", max_accel, "must be > 0");
    require(max_decel > 0, "max_decel", max_decel, "must be > 0");
    require(max_yaw_rate > 0, "max_yaw_rate", max_yaw_rate, "must be > 0");
    require(max_yaw_accel > 0, "max_yaw_accel", max_yaw_accel, "must be > 0");
    require(lookahead > 0.05, "lookahead", lookahead, "must be > 0.05");
    require(max_lateral_accel > 0, "max_lateral_accel", max_lateral_accel, "must be > 0");
    require(goal_tolerance > 0, "goal_tolerance", goal_tolerance, "must be > 0");
    require(still_time >= 0, "still_time", still_time, "must be >= 0");
    require(bump_roll >= 0 && bump_roll < 0.2, "bump_roll", bump_roll, "must be in [0, 11.5 deg)");
    require(
        bump_pitch >= 0 && bump_pitch < 0.2, "bump_pitch", bump_pitch, "must be in [0, 11.5 deg)");
    require(bump_wavelength > 0.1, "bump_wavelength", bump_wavelength, "must be > 0.1");
    require(clearance >= 0, "clearance", clearance, "must be >= 0");
}

void TruthParams::validate() const {
    require(keyframe_every >= 1, "keyframe_every", keyframe_every, "must be >= 1");
    require(overlap_distance > 0, "overlap_distance", overlap_distance, "must be > 0");
    require(window_half_size > 0, "window_half_size", window_half_size, "must be > 0");
    require(z_min < z_max, "z_min", z_min, "must be < z_max");
    require(cell_size > 0, "cell_size", cell_size, "must be > 0");
    require(min_cells >= 1, "min_cells", min_cells, "must be >= 1");
    require(corner_angle_min < corner_angle_max,
            "corner_angle_min",
            corner_angle_min,
            "must be < corner_angle_max");
    require(wall_join_distance >= 0, "wall_join_distance", wall_join_distance, "must be >= 0");
}

}  // namespace coopmap::sim
