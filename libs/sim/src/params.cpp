// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/sim/params.h"

namespace coopmap::sim {
using core::require;

void LidarModelParams::validate() const {
    require(rotation_rate >= 5 && rotation_rate <= 20, "rotation_rate", rotation_rate,
            "VLP-16 turns at 5-20 Hz");
    require(range_noise >= 0, "range_noise", range_noise, "must be >= 0");
    require(min_range >= 0 && min_range < max_range, "min_range", min_range, "must be in [0, max_range)");
    require(dropout >= 0 && dropout < 1, "dropout", dropout, "must be in [0, 1)");
    require(mount_height > 0, "mount_height", mount_height, "must be > 0");
}

void ImuModelParams::validate() const {
    require(rate > 0, "rate", rate, "must be > 0");
    require(gyro_noise >= 0, "gyro_noise", gyro_noise, "must be >= 0");
    require(accel_noise >= 0, "accel_noise", accel_noise, "must be >= 0");
    require(gyro_bias_walk >= 0, "gyro_bias_walk", gyro_bias_walk, "must be >= 0");
    require(accel_bias_walk >= 0, "accel_bias_walk", accel_bias_walk, "must be >= 0");
}

}  // namespace coopmap::sim
