// SPDX-License-Identifier: BSD-3-Clause
// Parameters of geometric feature extraction and fitting (paper Sec. III-B, Table 2).
#pragma once

#include <coopmap/core/params.h>

namespace coopmap::features {

/// Keyframe -> 2D clusters: z-correction, height filter, voxel grids, projection, clustering.
struct ExtractionParams {
    double ground_inlier_distance = 0.05;  ///< [m] ground-plane fit inlier band (ours)
    double z_min = 0.1;                    ///< [m] above ground, eq. 5 (Table 2)
    double z_max = 2.5;                    ///< [m] above ground, eq. 5 (Table 2)
    double voxel_3d = 0.15;                ///< [m] eq. 6
    double window_half_size = 10.0;        ///< [m] eq. 7: 20 m x 20 m window
    double voxel_2d = 0.15;                ///< [m] eq. 8
    double cluster_tolerance = 0.3;        ///< [m] Euclidean clustering (METHOD_NOTES B.4)
    int min_cluster_points = 5;            ///< Sec. III-B.1
    double h_min = 1.0;                    ///< [m] tallest point of a kept cluster (Table 2)

    template <class V>
    void visit(V& v) {
        v.field("ground_inlier_distance", ground_inlier_distance, "[m] ground-plane fit band");
        v.field("z_min", z_min, "[m] keep points above this height over the ground (eq. 5)");
        v.field("z_max", z_max, "[m] keep points below this height over the ground (eq. 5)");
        v.field("voxel_3d", voxel_3d, "[m] 3D voxel grid (eq. 6)");
        v.field("window_half_size", window_half_size, "[m] half side of the XY window (eq. 7)");
        v.field("voxel_2d", voxel_2d, "[m] 2D voxel grid (eq. 8)");
        v.field("cluster_tolerance", cluster_tolerance, "[m] Euclidean clustering distance");
        v.field("min_cluster_points", min_cluster_points, "clusters with fewer points are dropped");
        v.field("h_min", h_min, "[m] clusters lower than this are dropped (H_min)");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

/// Cluster -> one of the six feature types (Sec. III-B.2, Table 2).
struct FittingParams {
    double line_error = 0.02;             ///< [m] error_l = sqrt(E/(n-1)) for l_w
    int num_thr = 15;                     ///< clusters below are column candidates
    double circle_error = 0.1;            ///< [m] error_c for a_c and a_w
    double column_angle_min = 80 * M_PI / 180;    ///< [rad] theta_thr, r_c legs (eq. 11)
    double column_angle_max = 100 * M_PI / 180;   ///< [rad]
    double sharpness_min = 60 * M_PI / 180;       ///< [rad] s_thr, foot candidates (eq. 12)
    double sharpness_max = 120 * M_PI / 180;      ///< [rad]
    double polyline_angle_min = 60 * M_PI / 180;  ///< [rad] theta_c, confirmed feet
    double polyline_angle_max = 120 * M_PI / 180; ///< [rad]
    double canonical_size = 10.0;         ///< [m] side of the canonical area (Step 3)

    template <class V>
    void visit(V& v) {
        v.field("line_error", line_error, "[m] max RMS line error for l_w (error_l)");
        v.field("num_thr", num_thr, "clusters with fewer points are column candidates");
        v.field("circle_error", circle_error, "[m] max RMS circle error for a_c, a_w (error_c)");
        v.angle("column_angle_min", column_angle_min, "[deg] r_c leg angle lower bound");
        v.angle("column_angle_max", column_angle_max, "[deg] r_c leg angle upper bound");
        v.angle("sharpness_min", sharpness_min, "[deg] foot candidate sharpness lower bound");
        v.angle("sharpness_max", sharpness_max, "[deg] foot candidate sharpness upper bound");
        v.angle("polyline_angle_min", polyline_angle_min, "[deg] confirmed foot angle lower bound");
        v.angle("polyline_angle_max", polyline_angle_max, "[deg] confirmed foot angle upper bound");
        v.field("canonical_size", canonical_size, "[m] side of the canonical area");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

}  // namespace coopmap::features
