// SPDX-License-Identifier: BSD-3-Clause
// Parameters of the readers and converters (sections io.vlp16 and io.carmen).
#pragma once

#include <coopmap/core/params.h>
#include <coopmap/io/vlp16.h>

namespace coopmap::io {

/// Decoding VLP-16 packets (ours, not MRPT's: doc/io.md).
struct Vlp16Params {
    /// [m] VLP-16 returns closer than this are dropped. The sensor reports returns from 0.3 m
    /// (its housing and mount give spurious ones below that).
    double min_range = 0.3;
    double max_range = 100.0;      ///< [m] the VLP-16's rated range
    bool keep_strongest = true;    ///< dual-return mode: keep the strongest returns
    bool keep_last = true;         ///< dual-return mode: keep the last returns
    bool vertical_offsets = true;  ///< apply the VLP-16 manual's per-laser vertical offsets

    template <class V>
    void visit(V& v) {
        v.field("min_range", min_range, "[m] drop VLP-16 returns closer than this");
        v.field("max_range", max_range, "[m] drop VLP-16 returns farther than this");
        v.field("keep_strongest", keep_strongest, "dual-return mode: keep the strongest returns");
        v.field("keep_last", keep_last, "dual-return mode: keep the last returns");
        v.field("vertical_offsets",
                vertical_offsets,
                "apply the per-laser vertical offsets of the VLP-16 manual");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()

    [[nodiscard]] vlp16::DecodeOptions decodeOptions() const;
    [[nodiscard]] vlp16::Calibration calibration() const;
};

/// Reading CARMEN logs (FLASER / ROBOTLASER1 / ODOM lines).
struct CarmenParams {
    /// [m] readings at or above this are "no return"; 0 = the largest reading in the log (the
    /// value a CARMEN log writes for no return: intel 81.83, fr079 81.91, aces 50.0).
    double no_return_range = 0.0;
    double aperture_deg = 180.0;  ///< [deg] field of view of a 180-beam FLASER scan
    /// FLASER beam angles as CARMEN reads them: beam i of N at -aperture/2 + i aperture/N (the
    /// resolution is aperture/N, the last beam one step short of +aperture/2). Off: the N beams
    /// spread over the whole aperture (MRPT's convention, step aperture/(N-1)), which turns a
    /// 180-beam scan by half a degree and widens it by 0.56 % against the corrected logs.
    bool flaser_carmen_angles = true;
    std::string laser_label = "LASER";  ///< sensor label of the scans
    double laser_x = 0.0;               ///< [m] laser position on the robot (forward)
    /// Some logs integrate the odometry pose from |tv|: the fr079 log's ODOM poses move forward
    /// while the same lines' tv is negative (reversing: 315 of its 320 such readings move over
    /// 1 mm forward, none backward). With this,
    /// an increment that moved forward against a negative tv (< -reverse_min_speed) is turned
    /// backwards and the odometry re-integrated from the increments.
    bool odometry_reverse_by_velocity = true;
    double reverse_min_speed = 0.05;  ///< [m/s]

    template <class V>
    void visit(V& v) {
        v.field("no_return_range",
                no_return_range,
                "[m] readings at or above are no return; 0 = the largest reading in the log");
        v.field("aperture_deg", aperture_deg, "[deg] field of view of the FLASER scans");
        v.field("flaser_carmen_angles",
                flaser_carmen_angles,
                "FLASER beam i of N at -aperture/2 + i aperture/N (CARMEN); off: N beams over "
                "the whole aperture");
        v.field("laser_label", laser_label, "sensor label given to the scans");
        v.field("laser_x", laser_x, "[m] laser position ahead of the robot centre");
        v.field("odometry_reverse_by_velocity",
                odometry_reverse_by_velocity,
                "turn ODOM increments that move forward against a negative tv backwards");
        v.field("reverse_min_speed", reverse_min_speed, "[m/s] |tv| that counts as reversing");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

}  // namespace coopmap::io
