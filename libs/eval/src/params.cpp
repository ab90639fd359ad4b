// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/eval/params.h"

namespace coopmap::eval {
using core::require;

void EvalParams::validate() const {
    require(overlap_distance > 0, "overlap_distance", overlap_distance, "must be > 0");
    require(overlap_max_heading > 0 && overlap_max_heading <= M_PI,
            "overlap_max_heading",
            overlap_max_heading * 180 / M_PI,
            "must be in (0, 180] deg");
    require(segment_length > 0, "segment_length", segment_length, "must be > 0");
    require(truth_max_gap > 0, "truth_max_gap", truth_max_gap, "must be > 0");
    require(
        interpolation_max_gap > 0, "interpolation_max_gap", interpolation_max_gap, "must be > 0");
}

void FittingEvalParams::validate() const {
    require(point_tolerance > 0, "point_tolerance", point_tolerance, "must be > 0");
    require(min_point_share > 0 && min_point_share <= 1,
            "min_point_share",
            min_point_share,
            "must be in (0, 1]");
    require(rect_min_faces >= 0 && rect_min_faces <= 4,
            "rect_min_faces",
            rect_min_faces,
            "must be in 0..4");
}

}  // namespace coopmap::eval
