// SPDX-License-Identifier: BSD-3-Clause
// Parameters of the simulated sensors and robots (coopmap's own; VLP-16 and LPMS-IG1 data sheets).
#pragma once

#include <coopmap/core/params.h>

namespace coopmap::sim {

/// VLP-16 model: geometry and timing are the sensor's; noise and dropouts are ours.
struct LidarModelParams {
    double rotation_rate = 10.0;   ///< [Hz] turns per second
    double range_noise = 0.03;     ///< [m] Gaussian range sigma
    double min_range = 0.4;        ///< [m]
    double max_range = 100.0;      ///< [m]
    double dropout = 0.01;         ///< probability that a return is lost
    double mount_height = 0.85;    ///< [m] sensor above the floor (paper Sec. IV)

    template <class V>
    void visit(V& v) {
        v.field("rotation_rate", rotation_rate, "[Hz] turns per second");
        v.field("range_noise", range_noise, "[m] range noise sigma");
        v.field("min_range", min_range, "[m] closest return");
        v.field("max_range", max_range, "[m] farthest return");
        v.field("dropout", dropout, "probability that a return is lost");
        v.field("mount_height", mount_height, "[m] sensor height above the floor");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

/// IMU model (LPMS-IG1-like): white noise and bias random walk.
struct ImuModelParams {
    double rate = 200.0;            ///< [Hz]
    double gyro_noise = 0.002;      ///< [rad/s] white noise sigma per sample
    double accel_noise = 0.02;      ///< [m/s^2] white noise sigma per sample
    double gyro_bias_walk = 2e-5;   ///< [rad/s/sqrt(s)] bias random walk
    double accel_bias_walk = 2e-4;  ///< [m/s^2/sqrt(s)] bias random walk

    template <class V>
    void visit(V& v) {
        v.field("rate", rate, "[Hz] sample rate");
        v.field("gyro_noise", gyro_noise, "[rad/s] gyro white noise sigma");
        v.field("accel_noise", accel_noise, "[m/s^2] accelerometer white noise sigma");
        v.field("gyro_bias_walk", gyro_bias_walk, "[rad/s/sqrt(s)] gyro bias random walk");
        v.field("accel_bias_walk", accel_bias_walk, "[m/s^2/sqrt(s)] accel bias random walk");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

}  // namespace coopmap::sim
