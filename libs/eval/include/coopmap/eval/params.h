// SPDX-License-Identifier: BSD-3-Clause
// Parameters of the evaluation against ground truth.
#pragma once

#include <coopmap/core/params.h>

namespace coopmap::eval {

/// What counts as a true overlap, and the segment length of the relative error.
struct EvalParams {
    double overlap_distance = 1.0;                 ///< [m] keyframes closer than this overlap
    double overlap_max_heading = 30 * M_PI / 180;  ///< [rad] for scans narrower than 360 deg
    double segment_length = 10.0;                  ///< [m] relative translation error segments
    double interpolation_max_gap = 0.25;           ///< [s] largest gap a pose is interpolated over
    double truth_max_gap = 5.0;                    ///< [s] sparse truth carried by the odometry
    double false_merge_translation = 1.0;  ///< [m] an edge wrong by more at its best pair is false
    double false_merge_rotation = 5 * M_PI / 180;  ///< [rad]

    template <class V>
    void visit(V& v) {
        v.field("overlap_distance", overlap_distance, "[m] keyframes closer than this overlap");
        v.angle("overlap_max_heading",
                overlap_max_heading,
                "[deg] heading difference allowed for scans narrower than 360 deg");
        v.field("segment_length", segment_length, "[m] segment length of the relative error");
        v.field("interpolation_max_gap",
                interpolation_max_gap,
                "[s] largest time gap a pose is interpolated over when associating trajectories");
        v.field(
            "truth_max_gap",
            truth_max_gap,
            "[s] a keyframe's true pose is the nearest true pose within this time, carried by the "
            "robot's own relative motion");
        v.field("false_merge_translation",
                false_merge_translation,
                "[m] an accepted robot pair whose error at its own best keyframe pair exceeds this "
                "is a "
                "false merge");
        v.angle("false_merge_rotation", false_merge_rotation, "[deg] likewise for the rotation");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

/// How fitted features are associated with true structures (coopmap features --truth).
struct FittingEvalParams {
    double point_tolerance = 0.15;  ///< [m] a point lies on a structure within this 2D distance
    double min_point_share =
        0.5;  ///< a feature belongs to the structure holding this share of its points
    int rect_min_faces =
        2;  ///< r_c seen with fewer vertical faces are not scored (one face is a line)

    template <class V>
    void visit(V& v) {
        v.field("point_tolerance",
                point_tolerance,
                "[m] a feature point lies on a true structure within this 2D distance");
        v.field("min_point_share",
                min_point_share,
                "a feature belongs to the structure that holds at least this share of its points");
        v.field("rect_min_faces",
                rect_min_faces,
                "rectangular columns seen with fewer vertical faces are left out of the score");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

}  // namespace coopmap::eval
