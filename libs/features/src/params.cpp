// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/features/params.h"

namespace coopmap::features {
using core::require;

void ExtractionParams::validate() const {
    require(ground_inlier_distance > 0,
            "ground_inlier_distance",
            ground_inlier_distance,
            "must be > 0");
    require(ground_rings >= 0, "ground_rings", ground_rings, "must be >= 0");
    require(ground_max_tilt > 0 && ground_max_tilt < M_PI / 2,
            "ground_max_tilt",
            ground_max_tilt * 180 / M_PI,
            "must be in (0, 90) deg");
    require(ground_min_inliers >= 3, "ground_min_inliers", ground_min_inliers, "must be >= 3");
    require(ground_max_below >= 0 && ground_max_below <= 1,
            "ground_max_below",
            ground_max_below,
            "must be in [0, 1]");
    require(ground_ransac_iterations >= 1,
            "ground_ransac_iterations",
            ground_ransac_iterations,
            "must be >= 1");
    require(sensor_height >= 0, "sensor_height", sensor_height, "must be >= 0");
    require(z_min < z_max, "z_min", z_min, "must be below z_max");
    require(voxel_3d > 0, "voxel_3d", voxel_3d, "must be > 0");
    require(window_half_size > 0, "window_half_size", window_half_size, "must be > 0");
    require(voxel_2d > 0, "voxel_2d", voxel_2d, "must be > 0");
    require(min_voxel_returns >= 1, "min_voxel_returns", min_voxel_returns, "must be >= 1");
    require(voxel_max_bottom >= 0, "voxel_max_bottom", voxel_max_bottom, "must be >= 0");
    require(cluster_tolerance > 0, "cluster_tolerance", cluster_tolerance, "must be > 0");
    require(min_cluster_points >= 1, "min_cluster_points", min_cluster_points, "must be >= 1");
    require(h_min >= 0, "h_min", h_min, "must be >= 0");
    require(min_voxel_returns_range >= 0,
            "min_voxel_returns_range",
            min_voxel_returns_range,
            "must be >= 0");
}

void FittingParams::validate() const {
    require(line_error > 0, "line_error", line_error, "must be > 0");
    require(num_thr >= 3, "num_thr", num_thr, "must be >= 3");
    require(line_noise_error >= 0, "line_noise_error", line_noise_error, "must be >= 0");
    require(line_split_gain > 0 && line_split_gain <= 1,
            "line_split_gain",
            line_split_gain,
            "must be in (0, 1]");
    require(circle_error > 0, "circle_error", circle_error, "must be > 0");
    require(column_angle_min < column_angle_max,
            "column_angle_min",
            column_angle_min * 180 / M_PI,
            "must be below column_angle_max");
    require(sharpness_min < sharpness_max,
            "sharpness_min",
            sharpness_min * 180 / M_PI,
            "must be below sharpness_max");
    require(polyline_angle_min < polyline_angle_max,
            "polyline_angle_min",
            polyline_angle_min * 180 / M_PI,
            "must be below polyline_angle_max");
    require(canonical_size > 0, "canonical_size", canonical_size, "must be > 0");
    require(column_radius_min > 0 && column_radius_min < column_radius_max,
            "column_radius_min",
            column_radius_min,
            "must be in (0, column_radius_max)");
    require(column_min_span >= 0, "column_min_span", column_min_span * 180 / M_PI, "must be >= 0");
    require(
        circle_relative_error > 0, "circle_relative_error", circle_relative_error, "must be > 0");
    require(column_leg_error > 0, "column_leg_error", column_leg_error, "must be > 0");
    require(arc_radius_min > 0 && arc_radius_min < arc_radius_max,
            "arc_radius_min",
            arc_radius_min,
            "must be in (0, arc_radius_max)");
    require(arc_min_span >= 0, "arc_min_span", arc_min_span * 180 / M_PI, "must be >= 0");
    require(arc_min_sagitta >= 0, "arc_min_sagitta", arc_min_sagitta, "must be >= 0");
    require(sharpness_span > 0, "sharpness_span", sharpness_span, "must be > 0");
    require(segment_error > 0, "segment_error", segment_error, "must be > 0");
    require(min_segment_points >= 2, "min_segment_points", min_segment_points, "must be >= 2");
    require(segment_gap > 0, "segment_gap", segment_gap, "must be > 0");
    require(piece_min_points >= 2, "piece_min_points", piece_min_points, "must be >= 2");
    require(line_end_trim >= 0, "line_end_trim", line_end_trim, "must be >= 0");
    require(corner_max_gap >= 0, "corner_max_gap", corner_max_gap, "must be >= 0");
    require(column_circle_ratio > 0, "column_circle_ratio", column_circle_ratio, "must be > 0");
    require(column_blunt_angle >= 0 && column_blunt_angle <= M_PI,
            "column_blunt_angle",
            column_blunt_angle,
            "must be in [0, 180] deg");
    require(column_max_extent >= 0, "column_max_extent", column_max_extent, "must be >= 0");
    require(column_max_side > 0, "column_max_side", column_max_side, "must be > 0");
    require(segment_min_coverage >= 0 && segment_min_coverage <= 1,
            "segment_min_coverage",
            segment_min_coverage,
            "must be in [0, 1]");
    require(direction_tolerance > 0 && direction_tolerance < M_PI / 4,
            "direction_tolerance",
            direction_tolerance * 180 / M_PI,
            "must be in (0, 45) deg");
}

}  // namespace coopmap::features
