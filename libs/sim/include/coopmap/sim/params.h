// SPDX-License-Identifier: BSD-3-Clause
// Parameters of the simulated sensors and robots (coopmap's own; VLP-16 and LPMS-IG1 data sheets).
#pragma once

#include <coopmap/core/params.h>

#include <cmath>

namespace coopmap::sim {

/// VLP-16 model: geometry and timing are the sensor's; noise and dropouts are ours.
struct LidarModelParams {
    double rotation_rate = 10.0;  ///< [Hz] turns per second
    double range_noise = 0.03;    ///< [m] Gaussian range sigma
    double min_range = 0.4;       ///< [m]
    double max_range = 100.0;     ///< [m]
    double dropout = 0.01;        ///< probability that a return is lost
    double mount_height = 0.85;   ///< [m] sensor above the floor (paper Sec. IV)
    /// Each laser fires from its vertical offset in the head (VLP-16 manual, 11.2 mm for the
    /// -15 deg laser ... -11.2 mm for the +15 deg one), as a real sensor does and as the decoder
    /// assumes by default ([io.vlp16] vertical_offsets). Without it the decoded floor is a
    /// cone, about 0.07 deg steep between 3 and 10 m.
    bool vertical_offsets = true;

    template <class V>
    void visit(V& v) {
        v.field("rotation_rate", rotation_rate, "[Hz] turns per second");
        v.field("range_noise", range_noise, "[m] range noise sigma");
        v.field("min_range", min_range, "[m] closest return");
        v.field("max_range", max_range, "[m] farthest return");
        v.field("dropout", dropout, "probability that a return is lost");
        v.field("mount_height", mount_height, "[m] sensor height above the floor");
        v.field("vertical_offsets",
                vertical_offsets,
                "each laser fires from its vertical offset of the VLP-16 manual (as [io.vlp16] "
                "vertical_offsets decodes)");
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
    double gyro_bias_init = 1e-3;   ///< [rad/s] sigma of the turn-on gyro bias
    double accel_bias_init = 0.02;  ///< [m/s^2] sigma of the turn-on accelerometer bias

    template <class V>
    void visit(V& v) {
        v.field("rate", rate, "[Hz] sample rate");
        v.field("gyro_noise", gyro_noise, "[rad/s] gyro white noise sigma");
        v.field("accel_noise", accel_noise, "[m/s^2] accelerometer white noise sigma");
        v.field("gyro_bias_walk", gyro_bias_walk, "[rad/s/sqrt(s)] gyro bias random walk");
        v.field("accel_bias_walk", accel_bias_walk, "[m/s^2/sqrt(s)] accel bias random walk");
        v.field("gyro_bias_init", gyro_bias_init, "[rad/s] turn-on gyro bias sigma");
        v.field("accel_bias_init", accel_bias_init, "[m/s^2] turn-on accel bias sigma");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

/// Robot motion: a differential-drive base following its waypoints (pure pursuit with speed,
/// acceleration and turn-rate limits), on a floor with small bumps.
struct MotionParams {
    double max_speed = 1.3;                   ///< [m/s] paper Sec. IV: robots up to 1.3 m/s
    double max_accel = 0.5;                   ///< [m/s^2] forward acceleration limit
    double max_decel = 0.7;                   ///< [m/s^2] braking limit
    double max_yaw_rate = 60 * M_PI / 180;    ///< [rad/s]
    double max_yaw_accel = 120 * M_PI / 180;  ///< [rad/s^2]
    double lookahead = 0.8;                   ///< [m] pure-pursuit lookahead distance
    double max_lateral_accel = 0.6;           ///< [m/s^2] limits speed in turns (v^2 * curvature)
    double goal_tolerance = 0.05;          ///< [m] the run ends when stopped this close to the goal
    double still_time = 1.0;               ///< [s] standing still before starting to move
    double bump_roll = 0.5 * M_PI / 180;   ///< [rad] amplitude of floor-induced roll (0: flat)
    double bump_pitch = 0.5 * M_PI / 180;  ///< [rad] amplitude of floor-induced pitch (0: flat)
    double bump_wavelength = 1.5;          ///< [m] typical spacing of floor bumps along the path
    double clearance = 0.25;  ///< [m] a route closer than this to a structure is an error

    template <class V>
    void visit(V& v) {
        v.field("max_speed", max_speed, "[m/s] top speed");
        v.field("max_accel", max_accel, "[m/s^2] forward acceleration limit");
        v.field("max_decel", max_decel, "[m/s^2] braking limit");
        v.angle("max_yaw_rate", max_yaw_rate, "[deg/s] turn rate limit");
        v.angle("max_yaw_accel", max_yaw_accel, "[deg/s^2] turn acceleration limit");
        v.field("lookahead", lookahead, "[m] pure-pursuit lookahead distance");
        v.field("max_lateral_accel", max_lateral_accel, "[m/s^2] lateral acceleration limit");
        v.field("goal_tolerance", goal_tolerance, "[m] goal reached when stopped this close");
        v.field("still_time", still_time, "[s] standing still before moving off");
        v.angle("bump_roll", bump_roll, "[deg] floor bump roll amplitude (0: flat floor)");
        v.angle("bump_pitch", bump_pitch, "[deg] floor bump pitch amplitude (0: flat floor)");
        v.field("bump_wavelength", bump_wavelength, "[m] floor bump spacing along the path");
        v.field(
            "clearance", clearance, "[m] routes must keep this far from structures (0: no check)");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

/// Ground truth written to truth.json: keyframes, visible structures, overlap.
struct TruthParams {
    int keyframe_every = 10;        ///< one turn in ten is a keyframe (paper Sec. III-B)
    double overlap_distance = 1.0;  ///< [m] keyframes of two robots closer than this overlap
    double window_half_size =
        10.0;                 ///< [m] a structure counts if seen within this x/y window (eq. 7)
    double z_min = 0.1;       ///< [m] band of heights above the floor that counts (eq. 5)
    double z_max = 2.5;       ///< [m]
    double cell_size = 0.15;  ///< [m] hits are counted in 2D cells of this size (eq. 8)
    int min_cells = 5;        ///< a structure (or polyline leg) is visible with this many cells
    double h_min = 1.0;       ///< [m] lower structures are not features (Table 2: H_min)
    double corner_angle_min =
        60 * M_PI / 180;  ///< [rad] a polyline vertex is a foot in 60..120 deg
    double corner_angle_max = 120 * M_PI / 180;  ///< [rad]
    /// [m] two seen legs of a wall join into one feature only if both have hit cells this close
    /// to their shared vertex (a corner hidden behind a column or outside the window is not
    /// seen: the legs are separate lines)
    double corner_seen_distance = 0.45;
    /// [m] the ends of two different wall structures closer than this are one vertex: the scene
    /// files model an L of walls as two polylines, but a keyframe that sees both legs and their
    /// common vertex sees one corner (one feature), as within one polyline
    double wall_join_distance = 0.05;
    /// A wall ending on another wall's face (a T: an office partition on the back wall) where
    /// the other wall is seen on one side of it only, up to it: the slice shows one corner (the
    /// other side is behind the partition), so the two runs are one feature, as at an L
    bool join_tees = true;
    /// [m] a vertex joins two seen legs only if it lies within the window (eq. 7) widened by
    /// this: the slice holds nothing beyond the window (< 0: no such test)
    double vertex_window_margin = 0.0;

    template <class V>
    void visit(V& v) {
        v.field("keyframe_every", keyframe_every, "one LiDAR turn in this many is a keyframe");
        v.field(
            "overlap_distance", overlap_distance, "[m] keyframe pairs closer than this overlap");
        v.field("window_half_size", window_half_size, "[m] half side of the visibility window");
        v.field("z_min", z_min, "[m] lowest hit height above the floor that counts");
        v.field("z_max", z_max, "[m] highest hit height above the floor that counts");
        v.field("cell_size", cell_size, "[m] 2D cell size for counting hits");
        v.field("min_cells", min_cells, "cells of hits for a structure or leg to be visible");
        v.field(
            "feature_min_height", h_min, "[m] structures lower than this are not features (H_min)");
        v.angle("corner_angle_min", corner_angle_min, "[deg] foot angle lower bound");
        v.angle("corner_angle_max", corner_angle_max, "[deg] foot angle upper bound");
        v.field("corner_seen_distance",
                corner_seen_distance,
                "[m] wall legs join only if both have hits this close to their vertex");
        v.field("wall_join_distance",
                wall_join_distance,
                "[m] ends of two walls this close are one vertex (their seen legs join)");
        v.field("join_tees",
                join_tees,
                "a wall ending on another's face joins the run seen up to it on one side");
        v.field("vertex_window_margin",
                vertex_window_margin,
                "[m] legs join only at a vertex within the window widened by this (< 0: off)");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

}  // namespace coopmap::sim
