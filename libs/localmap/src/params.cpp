// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/params.h"

namespace coopmap::localmap {
using core::require;

void OdometryParams::validate() const {
    require(num_columns >= 360, "num_columns", num_columns, "must be >= 360");
    require(num_sectors >= 1 && num_columns % num_sectors == 0,
            "num_sectors",
            num_sectors,
            "must divide num_columns");
    require(ground_rings >= 1, "ground_rings", ground_rings, "must be >= 1");
    require(ground_max_pitch > 0, "ground_max_pitch", ground_max_pitch * 180 / M_PI, "must be > 0");
    require(segment_theta > 0, "segment_theta", segment_theta * 180 / M_PI, "must be > 0");
    require(min_segment_points >= 1, "min_segment_points", min_segment_points, "must be >= 1");
    require(edge_threshold > 0, "edge_threshold", edge_threshold, "must be > 0");
    require(parallel_beam_ratio >= 0, "parallel_beam_ratio", parallel_beam_ratio, "must be >= 0");
    require(surf_threshold > 0, "surf_threshold", surf_threshold, "must be > 0");
    require(sharp_edges_per_sector >= 0 && sharp_edges_per_sector <= edges_per_sector,
            "sharp_edges_per_sector",
            sharp_edges_per_sector,
            "must be in [0, edges_per_sector]");
    require(flat_per_sector >= 0, "flat_per_sector", flat_per_sector, "must be >= 0");
    require(min_range >= 0, "min_range", min_range, "must be >= 0");
    require(max_azimuth_gap > 0, "max_azimuth_gap", max_azimuth_gap * 180 / M_PI, "must be > 0");
    require(planar_voxel > 0, "planar_voxel", planar_voxel, "must be > 0");
    require(gyro_bias_window >= 0, "gyro_bias_window", gyro_bias_window, "must be >= 0");
    require(deskew_velocity_window >= 0,
            "deskew_velocity_window",
            deskew_velocity_window,
            "must be >= 0");
    require(lm_iterations >= 1, "lm_iterations", lm_iterations, "must be >= 1");
    require(max_correspondence > 0, "max_correspondence", max_correspondence, "must be > 0");
    require(max_motion_change > 0, "max_motion_change", max_motion_change, "must be > 0");
    require(measurement_sigma > 0, "measurement_sigma", measurement_sigma, "must be > 0");
    require(prior_sigma_translation > 0,
            "prior_sigma_translation",
            prior_sigma_translation,
            "must be > 0");
    require(prior_sigma_rotation > 0,
            "prior_sigma_rotation",
            prior_sigma_rotation * 180 / M_PI,
            "must be > 0");
    require(prior_sigma_rotation_imu > 0,
            "prior_sigma_rotation_imu",
            prior_sigma_rotation_imu * 180 / M_PI,
            "must be > 0");
}

void MappingParams::validate() const {
    require(keyframe_every >= 1, "keyframe_every", keyframe_every, "must be >= 1");
    require(mapping_every >= 1, "mapping_every", mapping_every, "must be >= 1");
    require(map_radius > 0, "map_radius", map_radius, "must be > 0");
    require(map_voxel > 0, "map_voxel", map_voxel, "must be > 0");
    require(icp_max_iterations >= 1, "icp_max_iterations", icp_max_iterations, "must be >= 1");
    require(icp_threshold_dist > 0, "icp_threshold_dist", icp_threshold_dist, "must be > 0");
    require(icp_alfa > 0 && icp_alfa < 1, "icp_alfa", icp_alfa, "must be in (0, 1)");
    require(icp_smallest_threshold_dist > 0,
            "icp_smallest_threshold_dist",
            icp_smallest_threshold_dist,
            "must be > 0");
    require(map_edge_voxel > 0, "map_edge_voxel", map_edge_voxel, "must be > 0");
    require(level_floor_weight >= 0, "level_floor_weight", level_floor_weight, "must be >= 0");
    require(level_floor_range > 0, "level_floor_range", level_floor_range, "must be > 0");
    require(level_floor_max_tilt > 0, "level_floor_max_tilt", level_floor_max_tilt, "must be > 0");
    require(level_floor_max_offset > 0,
            "level_floor_max_offset",
            level_floor_max_offset,
            "must be > 0");
    require(map_scan_voxel > 0, "map_scan_voxel", map_scan_voxel, "must be > 0");
    require(map_prior_sigma_translation > 0,
            "map_prior_sigma_translation",
            map_prior_sigma_translation,
            "must be > 0");
    require(map_prior_sigma_rotation > 0,
            "map_prior_sigma_rotation",
            map_prior_sigma_rotation * 180 / M_PI,
            "must be > 0");
    require(map_prior_sigma_tilt >= 0,
            "map_prior_sigma_tilt",
            map_prior_sigma_tilt * 180 / M_PI,
            "must be >= 0");
    require(map_iterations >= 1, "map_iterations", map_iterations, "must be >= 1");
    require(map_insert_distance >= 0, "map_insert_distance", map_insert_distance, "must be >= 0");
    require(map_insert_rotation >= 0,
            "map_insert_rotation",
            map_insert_rotation * 180 / M_PI,
            "must be >= 0");
}

void ScanOdometry2DParams::validate() const {
    require(keyscan_distance > 0, "keyscan_distance", keyscan_distance, "must be > 0");
    require(keyscan_rotation > 0, "keyscan_rotation", keyscan_rotation * 180 / M_PI, "must be > 0");
    require(map_radius > 0, "map_radius", map_radius, "must be > 0");
    require(max_map_keyscans >= 1, "max_map_keyscans", max_map_keyscans, "must be >= 1");
    require(map_voxel > 0, "map_voxel", map_voxel, "must be > 0");
    require(point_spacing >= 0, "point_spacing", point_spacing, "must be >= 0");
    require(icp_max_iterations >= 1, "icp_max_iterations", icp_max_iterations, "must be >= 1");
    require(icp_max_distance_end > 0, "icp_max_distance_end", icp_max_distance_end, "must be > 0");
    require(icp_max_distance_start >= icp_max_distance_end,
            "icp_max_distance_start",
            icp_max_distance_start,
            "must be >= icp_max_distance_end");
    require(icp_huber > 0, "icp_huber", icp_huber, "must be > 0");
    require(prior_sigma_xy > 0, "prior_sigma_xy", prior_sigma_xy, "must be > 0");
    require(prior_sigma_yaw > 0, "prior_sigma_yaw", prior_sigma_yaw * 180 / M_PI, "must be > 0");
    require(no_odometry_prior_scale >= 1,
            "no_odometry_prior_scale",
            no_odometry_prior_scale,
            "must be >= 1");
    require(min_inlier_fraction >= 0 && min_inlier_fraction <= 1,
            "min_inlier_fraction",
            min_inlier_fraction,
            "must be in [0, 1]");
    require(max_correction > 0, "max_correction", max_correction, "must be > 0");
    require(
        prior_sigma_xy_per_m >= 0, "prior_sigma_xy_per_m", prior_sigma_xy_per_m, "must be >= 0");
    require(prior_sigma_yaw_per_rad >= 0,
            "prior_sigma_yaw_per_rad",
            prior_sigma_yaw_per_rad,
            "must be >= 0");
    require(
        degenerate_min_points >= 0, "degenerate_min_points", degenerate_min_points, "must be >= 0");
    require(
        weak_gate_min_points >= 0, "weak_gate_min_points", weak_gate_min_points, "must be >= 0");
    require(weak_gate_sigmas > 0, "weak_gate_sigmas", weak_gate_sigmas, "must be > 0");
    require(calibration_window > 0, "calibration_window", calibration_window, "must be > 0");
    require(calibration_min_points >= 0,
            "calibration_min_points",
            calibration_min_points,
            "must be >= 0");
    require(calibration_max_factor >= 1,
            "calibration_max_factor",
            calibration_max_factor,
            "must be >= 1");
    require(
        interpolate_max_speed > 0, "interpolate_max_speed", interpolate_max_speed, "must be > 0");
    require(interpolate_max_turn_rate > 0,
            "interpolate_max_turn_rate",
            interpolate_max_turn_rate * 180 / M_PI,
            "must be > 0");
    require(interpolate_clean_readings >= 0,
            "interpolate_clean_readings",
            interpolate_clean_readings,
            "must be >= 0");
    require(hypothesis_min_distance >= 0,
            "hypothesis_min_distance",
            hypothesis_min_distance,
            "must be >= 0");
    require(hypothesis_min_angle >= 0,
            "hypothesis_min_angle",
            hypothesis_min_angle * 180 / M_PI,
            "must be >= 0");
    require(map_path_length >= 0, "map_path_length", map_path_length, "must be >= 0");
    require(deskew_sweep_time >= 0 && deskew_sweep_time < 1,
            "deskew_sweep_time",
            deskew_sweep_time,
            "must be in [0, 1) s");
    require(deskew_stamp_at >= 0 && deskew_stamp_at <= 1,
            "deskew_stamp_at",
            deskew_stamp_at,
            "must be in [0, 1]");
    require(deskew_velocity_window > 0,
            "deskew_velocity_window",
            deskew_velocity_window,
            "must be > 0");
    require(multi_start_steps >= 0, "multi_start_steps", multi_start_steps, "must be >= 0");
    require(multi_start_yaw_step > 0,
            "multi_start_yaw_step",
            multi_start_yaw_step * 180 / M_PI,
            "must be > 0");
    require(multi_start_tight_gate > 0,
            "multi_start_tight_gate",
            multi_start_tight_gate,
            "must be > 0");
    require(multi_start_bin > 0, "multi_start_bin", multi_start_bin * 180 / M_PI, "must be > 0");
    require(multi_start_free_margin >= 0,
            "multi_start_free_margin",
            multi_start_free_margin,
            "must be >= 0");
    require(jitter_xy >= 0, "jitter_xy", jitter_xy, "must be >= 0");
    require(jitter_yaw >= 0, "jitter_yaw", jitter_yaw * 180 / M_PI, "must be >= 0");
    require(loop_node_distance > 0, "loop_node_distance", loop_node_distance, "must be > 0");
    require(loop_node_rotation > 0,
            "loop_node_rotation",
            loop_node_rotation * 180 / M_PI,
            "must be > 0");
    require(loop_min_path > 0, "loop_min_path", loop_min_path, "must be > 0");
    require(loop_check_every > 0, "loop_check_every", loop_check_every, "must be > 0");
    require(loop_search_radius > 0, "loop_search_radius", loop_search_radius, "must be > 0");
    require(loop_max_search_radius >= loop_search_radius,
            "loop_max_search_radius",
            loop_max_search_radius,
            "must be >= loop_search_radius");
    require(loop_submap_path > 0, "loop_submap_path", loop_submap_path, "must be > 0");
    require(loop_icp_max_distance_start >= icp_max_distance_end,
            "loop_icp_max_distance_start",
            loop_icp_max_distance_start,
            "must be >= icp_max_distance_end");
    require(loop_min_inliers > 0 && loop_min_inliers <= 1,
            "loop_min_inliers",
            loop_min_inliers,
            "must be in (0, 1]");
    require(loop_max_rms > 0, "loop_max_rms", loop_max_rms, "must be > 0");
    require(loop_final_rounds >= 0, "loop_final_rounds", loop_final_rounds, "must be >= 0");
    require(loop_final_radius > 0, "loop_final_radius", loop_final_radius, "must be > 0");
    require(loop_final_icp_max_distance_start >= icp_max_distance_end,
            "loop_final_icp_max_distance_start",
            loop_final_icp_max_distance_start,
            "must be >= icp_max_distance_end");
    require(loop_odometry_sigma_xy > 0 && loop_odometry_sigma_yaw > 0 && loop_sigma_xy > 0 &&
                loop_sigma_yaw > 0,
            "loop_odometry_sigma_xy",
            loop_odometry_sigma_xy,
            "the loop sigmas must be > 0");
}

}  // namespace coopmap::localmap
