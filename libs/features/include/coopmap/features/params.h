// SPDX-License-Identifier: BSD-3-Clause
// Parameters of geometric feature extraction and fitting (paper Sec. III-B, Table 2).
#pragma once

#include <coopmap/core/params.h>

namespace coopmap::features {

/// Keyframe -> 2D clusters: z-correction, height filter, voxel grids, projection, clustering.
struct ExtractionParams {
    double ground_inlier_distance = 0.05;     ///< [m] ground-plane fit inlier band (ours)
    int ground_rings = 4;                     ///< rings below this are ground candidates (ours)
    double ground_max_z = -0.3;               ///< [m] sensor-frame z of ground candidates (ours)
    double ground_max_tilt = 5 * M_PI / 180;  ///< [rad] plane normal vs sensor z (ours)
    int ground_min_inliers = 50;              ///< fewer: ground too sparse, fall back (ours)
    double ground_max_below = 0.1;            ///< max fraction of candidates under the plane (ours)
    int ground_ransac_iterations = 100;       ///< RANSAC plane hypotheses (ours)
    double sensor_height = 0.85;     ///< [m] used when the ground cannot be fitted (Sec. IV)
    double z_min = 0.1;              ///< [m] above ground, eq. 5 (Table 2)
    double z_max = 2.5;              ///< [m] above ground, eq. 5 (Table 2)
    double voxel_3d = 0.15;          ///< [m] eq. 6
    double window_half_size = 10.0;  ///< [m] eq. 7: 20 m x 20 m window
    double voxel_2d = 0.15;          ///< [m] eq. 8
    int min_voxel_returns = 5;       ///< 3D frames: 2D voxels of fewer raw returns dropped (ours)
    /// [m] beyond the paper: farther than this the min_voxel_returns threshold falls as 1 / range
    /// (a far wall's cells get fewer returns), not below 2 (0: the same at every range)
    double min_voxel_returns_range = 4.0;
    /// [m] 3D frames: 2D voxels whose lowest return is above this are dropped (overhead
    /// beams, lintels; 0: off, the paper) (ours)
    double voxel_max_bottom = 2.0;
    double cluster_tolerance = 0.3;  ///< [m] Euclidean clustering (METHOD_NOTES B.4)
    int min_cluster_points = 5;      ///< Sec. III-B.1
    double h_min = 1.0;              ///< [m] tallest point of a kept cluster (Table 2)
    /// [m] beyond the paper: 3D frames with a fitted ground also drop every 2D voxel lower than
    /// this (clutter and parapets that touch a tall structure); 0: whole clusters only (paper)
    double voxel_h_min = 0.9;

    template <class V>
    void visit(V& v) {
        v.field("ground_inlier_distance", ground_inlier_distance, "[m] ground-plane fit band");
        v.field("ground_rings", ground_rings, "rings below this index are ground candidates");
        v.field("ground_max_z", ground_max_z, "[m] ground candidates lie below this sensor z");
        v.angle("ground_max_tilt", ground_max_tilt, "[deg] max angle of ground normal to sensor z");
        v.field("ground_min_inliers", ground_min_inliers, "fewer ground inliers: no plane fit");
        v.field("ground_max_below",
                ground_max_below,
                "max fraction of ground candidates below the plane (the floor is lowest)");
        v.field("ground_ransac_iterations", ground_ransac_iterations, "RANSAC plane hypotheses");
        v.field("sensor_height", sensor_height, "[m] sensor height if the ground is not fitted");
        v.field("z_min", z_min, "[m] keep points above this height over the ground (eq. 5)");
        v.field("z_max", z_max, "[m] keep points below this height over the ground (eq. 5)");
        v.field("voxel_3d", voxel_3d, "[m] 3D voxel grid (eq. 6)");
        v.field("window_half_size", window_half_size, "[m] half side of the XY window (eq. 7)");
        v.field("voxel_2d", voxel_2d, "[m] 2D voxel grid (eq. 8)");
        v.field("min_voxel_returns",
                min_voxel_returns,
                "3D frames: 2D voxels made of fewer raw returns are dropped (1: the paper)");
        v.field(
            "min_voxel_returns_range",
            min_voxel_returns_range,
            "[m] 3D frames: beyond this range min_voxel_returns falls as 1 / range, not below 2 "
            "(0: the same at every range)");
        v.field("voxel_max_bottom",
                voxel_max_bottom,
                "[m] 3D frames: 2D voxels with no return below this height are dropped "
                "(overhead beams, lintels; 0: off, the paper)");
        v.field("cluster_tolerance", cluster_tolerance, "[m] Euclidean clustering distance");
        v.field("min_cluster_points", min_cluster_points, "clusters with fewer points are dropped");
        v.field("h_min", h_min, "[m] clusters lower than this are dropped (H_min)");
        v.field("voxel_h_min",
                voxel_h_min,
                "[m] 3D frames, fitted ground: 2D voxels lower than this are dropped before the "
                "clustering (0: off, only the H_min test of whole clusters, the paper)");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

/// Cluster -> one of the six feature types (Sec. III-B.2, Table 2).
struct FittingParams {
    double line_error = 0.02;  ///< [m] error_l = sqrt(E/(n-1)) for l_w
    int num_thr = 15;          ///< clusters below are column candidates
    /// [m] beyond the paper: l_w also up to this error_l when splitting gains nothing (3 cm
    /// range noise puts a wall's voxel centroids at error_l ~ 0.025 m, over Table 2's 0.02)
    double line_noise_error = 0.04;
    double line_split_gain =
        0.8;  ///< beyond the paper: "gains nothing": 2-segment RMS > this x error_l
    double circle_error = 0.1;                     ///< [m] error_c for a_c and a_w
    double column_angle_min = 80 * M_PI / 180;     ///< [rad] theta_thr, r_c legs (eq. 11)
    double column_angle_max = 100 * M_PI / 180;    ///< [rad]
    double sharpness_min = 60 * M_PI / 180;        ///< [rad] s_thr, foot candidates (eq. 12)
    double sharpness_max = 120 * M_PI / 180;       ///< [rad]
    double polyline_angle_min = 60 * M_PI / 180;   ///< [rad] theta_c, confirmed feet
    double polyline_angle_max = 120 * M_PI / 180;  ///< [rad]
    double canonical_size = 10.0;                  ///< [m] side of the canonical area (Step 3)
    double column_radius_min = 0.05;               ///< [m] a_c radius range (ours)
    double column_radius_max = 1.0;                ///< [m] (ours)
    double column_leg_error = 0.04;                ///< [m] RMS of each r_c leg line (ours)
    double column_min_span = 90 * M_PI / 180;      ///< [rad] a_c arc seen from its centre (ours)
    double circle_relative_error = 0.1;     ///< a_c, a_w: error_c / R must be below this (ours)
    bool arc_beats_two_segments = true;     ///< a_c, a_w: circle fits better than 2 segments (ours)
    double arc_radius_min = 0.5;            ///< [m] a_w radius range (ours)
    double arc_radius_max = 20.0;           ///< [m] (ours)
    double arc_min_span = 20 * M_PI / 180;  ///< [rad] a_w angular span seen from the centre (ours)
    double arc_min_sagitta = 0.1;           ///< [m] a_w must bulge this much off its chord (ours)
    double sharpness_span = 0.45;           ///< [m] arc length to the neighbours in eq. 12 (ours)
    double segment_error = 0.04;            ///< [m] RMS of every polyline segment (ours)
    int min_segment_points = 4;             ///< points of a polyline segment (ours)
    /// Beyond the paper: a large cluster that fits no single type (or a polyline with a
    /// column's corner in it) is segmented into several features (doc/features.md).
    bool segment_clusters = true;
    double segment_gap = 0.45;  ///< [m] beyond the paper: segmentation cuts at this gap
    /// Beyond the paper: straight end pieces of a wall arc's cluster are lines of their own when
    /// the rest's circle RMS falls under this times the whole's (0: off)
    double arc_peel_gain = 0.8;
    double arc_peel_min_length = 0.6;  ///< [m] shortest straight end piece taken off an arc
    /// Beyond the paper: in the segmentation, one straight piece that is no line may be a wall
    /// arc (a gently bent arc seen over a few metres fits one piece within segment_error)
    bool single_piece_arcs = true;
    /// Beyond the paper: fewest points of a straight piece of the segmentation (a pier's or a
    /// column's 0.3-0.6 m side face is 2-4 voxels; polylines still need min_segment_points)
    int piece_min_points = 3;
    /// Beyond the paper: a straight piece of the segmentation that fails the line test is still
    /// an l_w when it passes without up to this many stray points at each end, each end's
    /// outermost one more than 2 x segment_error off the line (0: off; at most
    /// min_segment_points - 1). On since the fifteenth session (with the bridging and the
    /// merge's agreement check): a 5 m wall with the first voxel of the next wall at its end
    /// was noise in one voxel-grid alignment (FrameRotation.KeepsG_RandomPoses, trial 4); the
    /// 57 Radish splits go from 43 to 47 within 10 cm, with no false merge (doc/features.md)
    int line_end_trim = 3;
    double corner_max_gap = 0.3;  ///< [m] beyond the paper: foot to joint point for a corner
    /// [m] beyond the paper: clusters this small are column candidates at any point count
    double column_max_extent = 1.3;
    /// Beyond the paper: a column candidate is a_c when its circle's RMS is at most this times
    /// the best two segments' (and the r_c legs') RMS (1: the circle must fit better).
    /// Off by default, like column_blunt_angle: with 1.15 / 105 deg / column_min_span 70 deg the
    /// simulator's a_c rose 91.8 -> 96.2 %, but the fr079 split's best pair went wrong and the
    /// ACES split was no longer merged (doc/features.md, feat6).
    double column_circle_ratio = 1.0;
    /// [rad] beyond the paper: ... or when those two segments meet at an interior angle of at
    /// least this (an arc's two chords, not a square corner; 0: off)
    double column_blunt_angle = 0;
    double column_max_side = 0.95;  ///< [m] beyond the paper: longest r_c leg inside a cluster
    /// Beyond the paper: a column-sized cluster that fails the column tests may be a polyline
    /// of legs no longer than column_max_side (false: a_c if its circle passes without the
    /// comparison with two segments, else noise). On by default: false lifts the simulator's
    /// a_c 93.1 -> 94.4 %, but see line_end_trim for what the pair does to the real splits
    bool column_sized_polylines = true;
    /// Beyond the paper: line-like features whose facing end segments are collinear (their
    /// union within segment_error, the ends within bridge_max_offset of it) are one feature
    /// when the gap between them, up to bridge_max_gap, has no stretch longer than
    /// bridge_free_gap that nothing nearer to the sensor shadows (0: off). Only for clusters
    /// seen from one viewpoint (fitFeatures' Viewpoint::One; the similarity stage fits its
    /// gathered neighbourhood clouds with Viewpoint::Several). On since the fifteenth session
    /// (doc/features.md, "Bridging")
    double bridge_max_gap = 6.0;
    double bridge_free_gap = 0.5;     ///< [m] longest unshadowed stretch (a door is 0.9 m)
    double bridge_max_offset = 0.06;  ///< [m] facing end points off the union line
    /// Beyond the paper: two polylines may be bridged too (0: one of the two must be an l_w)
    bool bridge_polylines = true;
    /// [m] bridged: a facing end segment shorter than this (a stub next to a corner, its
    /// direction poorly fitted) need not be parallel; the union line test decides
    double bridge_short_segment = 0.5;
    /// Beyond the paper: a segmentation is kept only if its straight pieces hold this share
    double segment_min_coverage = 0.9;
    double direction_tolerance = 10 * M_PI / 180;  ///< [rad] parallel/perpendicular band (ours)

    template <class V>
    void visit(V& v) {
        v.field("line_error", line_error, "[m] max RMS line error for l_w (error_l)");
        v.field("num_thr", num_thr, "clusters with fewer points are column candidates");
        v.field("line_noise_error",
                line_noise_error,
                "[m] l_w also up to this error_l when the best two segments fit no better than "
                "line_split_gain x error_l (0: only line_error, the paper)");
        v.field("line_split_gain",
                line_split_gain,
                "two-segment RMS / error_l above which the residual is noise, not a bend");
        v.field("circle_error", circle_error, "[m] max RMS circle error for a_c, a_w (error_c)");
        v.angle("column_angle_min", column_angle_min, "[deg] r_c leg angle lower bound");
        v.angle("column_angle_max", column_angle_max, "[deg] r_c leg angle upper bound");
        v.angle("sharpness_min", sharpness_min, "[deg] foot candidate sharpness lower bound");
        v.angle("sharpness_max", sharpness_max, "[deg] foot candidate sharpness upper bound");
        v.angle("polyline_angle_min", polyline_angle_min, "[deg] confirmed foot angle lower bound");
        v.angle("polyline_angle_max", polyline_angle_max, "[deg] confirmed foot angle upper bound");
        v.field("canonical_size", canonical_size, "[m] side of the canonical area");
        v.field("column_radius_min", column_radius_min, "[m] smallest a_c radius");
        v.field("column_radius_max", column_radius_max, "[m] largest a_c radius");
        v.field("column_leg_error", column_leg_error, "[m] max RMS of each r_c leg");
        v.angle("column_min_span", column_min_span, "[deg] smallest a_c angular span");
        v.field(
            "circle_relative_error", circle_relative_error, "max error_c / radius for a_c and a_w");
        v.field("arc_beats_two_segments",
                arc_beats_two_segments,
                "a_c and a_w only if the circle fits better than the best two segments");
        v.field("arc_radius_min", arc_radius_min, "[m] smallest a_w radius");
        v.field("arc_radius_max", arc_radius_max, "[m] largest a_w radius");
        v.angle("arc_min_span", arc_min_span, "[deg] smallest a_w angular span");
        v.field("arc_min_sagitta", arc_min_sagitta, "[m] smallest a_w bulge off its chord");
        v.field("sharpness_span", sharpness_span, "[m] neighbour distance for sharpness (eq. 12)");
        v.field("segment_error", segment_error, "[m] max RMS of each polyline segment");
        v.field("min_segment_points", min_segment_points, "fewest points of a polyline segment");
        v.field("segment_clusters",
                segment_clusters,
                "split a cluster that fits no single type into several features (0: the paper)");
        v.field(
            "segment_gap", segment_gap, "[m] segmentation cuts where points are this far apart");
        v.field("arc_peel_gain",
                arc_peel_gain,
                "a wall arc's straight end piece is a line when the rest's circle RMS is under "
                "this x the whole's (0: off)");
        v.field("arc_peel_min_length",
                arc_peel_min_length,
                "[m] shortest straight end piece taken off a wall arc");
        v.field("single_piece_arcs",
                single_piece_arcs,
                "segmentation: one straight piece that is no line may be a wall arc (0: runs of "
                ">= 2 pieces only)");
        v.field("piece_min_points",
                piece_min_points,
                "fewest points of a straight piece of the segmentation");
        v.field("line_end_trim",
                line_end_trim,
                "segmentation: a piece is a line if it passes the line test without up to this "
                "many stray points at each end (0: off)");
        v.field("corner_max_gap",
                corner_max_gap,
                "[m] segmentation: largest distance of a foot from the joint point");
        v.field("column_max_extent",
                column_max_extent,
                "[m] clusters of this diameter or less are column candidates at any point count "
                "(0: only num_thr)");
        v.field("column_circle_ratio",
                column_circle_ratio,
                "a column candidate is a_c when its circle's RMS is at most this times the "
                "best two segments' and the r_c legs' RMS");
        v.angle("column_blunt_angle",
                column_blunt_angle,
                "[deg] ... or when those two segments meet at this interior angle or more (an "
                "arc's two chords, not a square corner; 0: off)");
        v.field("column_max_side", column_max_side, "[m] longest leg of an r_c inside a cluster");
        v.field("column_sized_polylines",
                column_sized_polylines,
                "a column-sized cluster failing the column tests may be a polyline of legs up to "
                "column_max_side (false: a_c if its circle passes without the two-segment "
                "comparison, else noise)");
        v.field(
            "bridge_max_gap",
            bridge_max_gap,
            "[m] collinear line features are bridged across a shadowed gap up to this (0: off)");
        v.field("bridge_free_gap",
                bridge_free_gap,
                "[m] ... when no stretch of the gap longer than this is unshadowed");
        v.field("bridge_max_offset",
                bridge_max_offset,
                "[m] bridged: the facing end points within this of the union line");
        v.field("bridge_polylines",
                bridge_polylines,
                "two polylines may be bridged too (false: one of the two must be an l_w)");
        v.field("bridge_short_segment",
                bridge_short_segment,
                "[m] bridged: an end segment shorter than this need not be parallel");

        v.field("segment_min_coverage",
                segment_min_coverage,
                "a segmentation is kept only if its straight pieces hold this share of the points");
        v.angle("direction_tolerance", direction_tolerance, "[deg] parallel/perpendicular band");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

}  // namespace coopmap::features
