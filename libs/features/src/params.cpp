// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/features/params.h"

namespace coopmap::features {
using core::require;

void ExtractionParams::validate() const {
    require(ground_inlier_distance > 0, "ground_inlier_distance", ground_inlier_distance, "must be > 0");
    require(z_min < z_max, "z_min", z_min, "must be below z_max");
    require(voxel_3d > 0, "voxel_3d", voxel_3d, "must be > 0");
    require(window_half_size > 0, "window_half_size", window_half_size, "must be > 0");
    require(voxel_2d > 0, "voxel_2d", voxel_2d, "must be > 0");
    require(cluster_tolerance > 0, "cluster_tolerance", cluster_tolerance, "must be > 0");
    require(min_cluster_points >= 1, "min_cluster_points", min_cluster_points, "must be >= 1");
    require(h_min >= 0, "h_min", h_min, "must be >= 0");
}

void FittingParams::validate() const {
    require(line_error > 0, "line_error", line_error, "must be > 0");
    require(num_thr >= 3, "num_thr", num_thr, "must be >= 3");
    require(circle_error > 0, "circle_error", circle_error, "must be > 0");
    require(column_angle_min < column_angle_max, "column_angle_min", column_angle_min * 180 / M_PI,
            "must be below column_angle_max");
    require(sharpness_min < sharpness_max, "sharpness_min", sharpness_min * 180 / M_PI,
            "must be below sharpness_max");
    require(polyline_angle_min < polyline_angle_max, "polyline_angle_min",
            polyline_angle_min * 180 / M_PI, "must be below polyline_angle_max");
    require(canonical_size > 0, "canonical_size", canonical_size, "must be > 0");
}

}  // namespace coopmap::features
