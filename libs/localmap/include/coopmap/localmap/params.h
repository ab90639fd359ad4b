// SPDX-License-Identifier: BSD-3-Clause
// Parameters of local map construction (paper Sec. III-A after LeGO-LOAM; METHOD_NOTES A).
#pragma once

#include <coopmap/core/params.h>

namespace coopmap::localmap {

/// Range image, ground labelling, segmentation and feature selection (3D path).
struct OdometryParams {
    int num_columns = 1800;                     ///< range image width (eq. 1)
    int ground_rings = 8;                       ///< lowest rings searched for ground (LeGO-LOAM)
    double ground_max_pitch = 10 * M_PI / 180;  ///< [rad] eq. 2
    /// [rad] range-image BFS angle. LeGO-LOAM's 60 deg assumes range noise well under the
    /// 0.2 deg column spacing (1.7 cm at 5 m); with 3 cm noise (VLP-16 spec, our simulator) it
    /// cuts every wall into slivers under 30 points and the features vanish: 10 deg measured.
    double segment_theta = 10 * M_PI / 180;
    int min_segment_points = 30;  ///< smaller clusters are noise
    int num_sectors = 6;          ///< 6 sub-images of 300 columns
    double edge_threshold = 0.1;  ///< smoothness C above: edge candidate
    /// Eq. 3 as printed sums |r_j - r_k|, so any steep range slope scores: a plain wall seen at
    /// a grazing angle gives the largest C of its sector, and those "edges" lie where the beams
    /// graze, a place that moves with the sensor. true: |sum (r_j - r_k)| as in LOAM (eq. 1)
    /// and LeGO-LOAM's code, where a linear slope cancels and corners and depth jumps remain.
    bool smoothness_signed_sum = false;
    /// LeGO-LOAM's parallel-beam test: a point whose range differs from both ring neighbours'
    /// by more than this share of its range lies on a surface nearly parallel to the beam and is
    /// no feature (0.02 in LeGO-LOAM; 0: off).
    double parallel_beam_ratio = 0.0;
    double surf_threshold = 0.1;     ///< smoothness C below: planar candidate
    int sharp_edges_per_sector = 2;  ///< |F_e| per ring and sector
    int edges_per_sector = 20;       ///< |f_e| per ring and sector
    int flat_per_sector = 4;         ///< |F_p| per ring and sector
    double min_range = 0.4;          ///< [m] closer returns are dropped
    /// [rad] turns with a wider azimuth span without any return are partial (a capture's first
    /// or last turn) and skipped; 2 pi keeps every turn
    double max_azimuth_gap = 90 * M_PI / 180;
    bool use_imu = true;             ///< IMU deskew and rotation prior
    bool deskew = true;              ///< remove the motion distortion of each point
    bool deskew_translation = true;  ///< deskew the translation too (doc/localmap.md)
    /// Frames over which the map poses give the translation-deskew velocity (0: the
    /// frame-to-frame motion, which feeds back through the deskew on featureless stretches).
    int deskew_velocity_window = 5;
    double planar_voxel = 0.2;        ///< [m] voxel of f_p (LeGO-LOAM downsampling)
    int gyro_bias_window = 0;         ///< standing frames compared with the gyro (0: no bias)
    int lm_iterations = 10;           ///< iteration cap of each Levenberg-Marquardt step
    double max_correspondence = 1.0;  ///< [m] farther feature matches are ignored
    double measurement_sigma = 0.03;  ///< [m] point-to-feature residual sigma
    double max_motion_change = 0.05;  ///< [m] per frame off the prior: refine on the map now
    /// After a scan-to-map refinement that ends frames whose edges could not measure the motion
    /// (beyond the paper), the prior's t_x, t_y are the map's velocity since the previous refined
    /// frame; false: the frame-to-frame motion (the prior it kept).
    bool prior_from_map = true;
    double prior_sigma_translation = 0.05;  ///< [m] constant-velocity prior, per frame
    /// [rad] constant-velocity rotation prior without IMU, per frame. 1 deg let a standing real
    /// VLP-16 (einride capture) roll and pitch by 0.4-0.5 deg between refinements; 0.2 deg
    /// halves that, and the simulated runs with use_imu = false are as good or better
    /// (doc/localmap.md, round 8).
    double prior_sigma_rotation = 0.2 * M_PI / 180;
    double prior_sigma_rotation_imu = 0.05 * M_PI / 180;  ///< [rad] IMU rotation prior, per frame
    /// Beyond the paper: the translation prior adds the accelerometer's change of velocity to
    /// the previous motion (imuTranslation), once gravity is known from a standing start.
    bool imu_translation = false;
    /// Beyond the paper: a frame-to-frame result over max_motion_change from the map poses'
    /// velocity of the last deskew_velocity_window frames is refined on the map at once too.
    bool check_motion_against_map = true;

    template <class V>
    void visit(V& v) {
        v.field("num_columns", num_columns, "range image columns (azimuth bins)");
        v.field("ground_rings", ground_rings, "lowest rings searched for ground points");
        v.angle("ground_max_pitch",
                ground_max_pitch,
                "[deg] ground if adjacent-ring pitch below (eq. 2)");
        v.angle("segment_theta", segment_theta, "[deg] segmentation angle threshold");
        v.field("min_segment_points", min_segment_points, "segments with fewer points are noise");
        v.field("num_sectors", num_sectors, "sectors for even feature selection");
        v.field("edge_threshold", edge_threshold, "smoothness above which a point is an edge");
        v.field("smoothness_signed_sum",
                smoothness_signed_sum,
                "smoothness as |sum of range differences| (LOAM) instead of eq. 3's sum of "
                "|differences|, which ranks walls seen at a grazing angle as edges");
        v.field("parallel_beam_ratio",
                parallel_beam_ratio,
                "points whose range differs from both ring neighbours' by more than this share "
                "are on surfaces parallel to the beam, no features (LeGO-LOAM 0.02; 0: off)");
        v.field("surf_threshold", surf_threshold, "smoothness below which a point is planar");
        v.field("sharp_edges_per_sector", sharp_edges_per_sector, "sharpest edges kept (F_e)");
        v.field("edges_per_sector", edges_per_sector, "edge candidates kept (f_e)");
        v.field("flat_per_sector", flat_per_sector, "flattest ground points kept (F_p)");
        v.field("min_range", min_range, "[m] closer returns are dropped");
        v.angle("max_azimuth_gap",
                max_azimuth_gap,
                "[deg] turns with a wider azimuth span without any return are partial (a "
                "capture's first or last turn) and skipped (360: keep all)");
        v.field("use_imu", use_imu, "deskew with the IMU and use it as the rotation prior");
        v.field("deskew", deskew, "deskew every point by its own time");
        v.field("deskew_translation",
                deskew_translation,
                "deskew the translation too (constant velocity, see deskew_velocity_window)");
        v.field("deskew_velocity_window",
                deskew_velocity_window,
                "frames of map poses giving the translation-deskew velocity (0: frame-to-frame)");
        v.field("planar_voxel", planar_voxel, "[m] voxel of the planar set f_p");
        v.field("gyro_bias_window",
                gyro_bias_window,
                "standing frames over which LiDAR and gyro rotations give the gyro bias (0: off)");
        v.field("lm_iterations", lm_iterations, "iteration cap of each Levenberg-Marquardt step");
        v.field(
            "max_correspondence", max_correspondence, "[m] farther feature matches are ignored");
        v.field("measurement_sigma", measurement_sigma, "[m] point-to-feature residual sigma");
        v.field(
            "max_motion_change",
            max_motion_change,
            "[m] a frame-to-frame result this far from the prior is refined on the map at once");
        v.field("prior_from_map",
                prior_from_map,
                "beyond the paper: frames with too few edge matches keep the prior's t_x, t_y, "
                "yaw, so along a plain corridor the odometry repeats its old speed (a robot that "
                "stops keeps moving between refinements); after a refinement such frames take "
                "the horizontal velocity of the map poses since the previous refined frame");
        v.field("prior_sigma_translation",
                prior_sigma_translation,
                "[m] constant-velocity translation prior sigma per frame");
        v.angle(
            "prior_sigma_rotation", prior_sigma_rotation, "[deg] rotation prior sigma without IMU");
        v.angle("prior_sigma_rotation_imu",
                prior_sigma_rotation_imu,
                "[deg] IMU rotation prior sigma per frame");
        v.field("imu_translation",
                imu_translation,
                "beyond the paper: the translation prior adds the accelerometer's change of "
                "velocity to the previous motion (gravity from a standing start)");
        v.field("check_motion_against_map",
                check_motion_against_map,
                "beyond the paper: a frame-to-frame result over max_motion_change from the map "
                "poses' recent velocity is refined on the map at once too (not only one that far "
                "from the prior)");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

/// Scan-to-map refinement and keyframe selection (3D and 2D paths).
struct MappingParams {
    int keyframe_every = 10;                    ///< one keyframe in this many frames (Sec. III-B)
    int mapping_every = 3;                      ///< scan-to-map refinement every N frames
    double map_radius = 50.0;                   ///< [m] surrounding map radius (Sec. III-A)
    double map_voxel = 0.2;                     ///< [m] voxel of the surrounding map and map.ply
    int icp_max_iterations = 200;               ///< tuned CICP (MRPT_NOTES)
    double icp_threshold_dist = 2.0;            ///< [m]
    double icp_threshold_ang = 1 * M_PI / 180;  ///< [rad]
    double icp_alfa = 0.7;
    double icp_smallest_threshold_dist = 0.05;    ///< [m]
    double map_edge_voxel = 0.1;                  ///< [m] voxel of the edge map
    double map_scan_voxel = 0.2;                  ///< [m] voxel of a turn's f_p in the refinement
    int map_iterations = 10;                      ///< scan-to-map Gauss-Newton iteration cap
    double map_insert_distance = 0.1;             ///< [m] features join the map after this motion
    double map_insert_rotation = 2 * M_PI / 180;  ///< [rad] ... or this rotation
    double map_prior_sigma_translation = 0.1;     ///< [m] odometry prior of the refinement
    double map_prior_sigma_rotation = 0.5 * M_PI / 180;  ///< [rad] odometry prior of the refinement
    /// [rad] the same prior about the map's horizontal axes (roll, pitch), where the odometry
    /// is IMU-aided and the map's floor and walls constrain weakly (a looser prior let the
    /// refinement pitch a flat-floor run by 2.7 deg, doc/localmap.md). 0: as yaw. Without an
    /// IMU the tilt takes map_prior_sigma_rotation (FeatureMap::refine).
    double map_prior_sigma_tilt = 0.05 * M_PI / 180;
    /// Ours, beyond the paper: the floor is one level plane (a building's storey). The turn's own
    /// floor plane, fitted to its ground points within level_floor_range, is held to the floor
    /// of the map's first turn in the refinement, with the weight of level_floor_weight points;
    /// not where they differ by more than level_floor_max_tilt or level_floor_max_offset (a ramp,
    /// a step, a wrong fit). Bounds the tilt and height drift, doc/localmap.md round 4.
    bool level_floor = true;
    double level_floor_weight = 2000;                ///< [points]
    double level_floor_range = 12.0;                 ///< [m]
    double level_floor_max_tilt = 1.0 * M_PI / 180;  ///< [rad]
    double level_floor_max_offset = 0.1;             ///< [m]

    template <class V>
    void visit(V& v) {
        v.field("keyframe_every", keyframe_every, "one keyframe in this many frames");
        v.field("mapping_every", mapping_every, "scan-to-map refinement every N frames");
        v.field("map_radius", map_radius, "[m] surrounding map radius");
        v.field("map_voxel", map_voxel, "[m] voxel of the surrounding map and map.ply");
        v.field("icp_max_iterations", icp_max_iterations, "CICP iteration cap");
        v.field("icp_threshold_dist", icp_threshold_dist, "[m] CICP thresholdDist");
        v.angle("icp_threshold_ang", icp_threshold_ang, "[deg] CICP thresholdAng");
        v.field("icp_alfa", icp_alfa, "CICP ALFA");
        v.field("icp_smallest_threshold_dist",
                icp_smallest_threshold_dist,
                "[m] CICP smallestThresholdDist");
        v.field("map_edge_voxel", map_edge_voxel, "[m] voxel of the edge map");
        v.field("map_scan_voxel",
                map_scan_voxel,
                "[m] a turn's planar features are thinned to one per voxel for the refinement");
        v.field("map_iterations", map_iterations, "scan-to-map iteration cap");
        v.field(
            "map_insert_distance", map_insert_distance, "[m] motion before features join the map");
        v.angle("map_insert_rotation",
                map_insert_rotation,
                "[deg] rotation before features join the map");
        v.field("map_prior_sigma_translation",
                map_prior_sigma_translation,
                "[m] odometry translation prior sigma of the refinement");
        v.angle("map_prior_sigma_rotation",
                map_prior_sigma_rotation,
                "[deg] odometry rotation prior sigma of the refinement (about the vertical)");
        v.angle("map_prior_sigma_tilt",
                map_prior_sigma_tilt,
                "[deg] odometry rotation prior sigma about the horizontal axes, with an IMU "
                "(0, or no IMU: as yaw)");
        v.field(
            "level_floor",
            level_floor,
            "hold each turn's floor plane to the first turn's in the refinement (one level floor)");
        v.field("level_floor_weight",
                level_floor_weight,
                "[points] weight of the level-floor constraint");
        v.field(
            "level_floor_range", level_floor_range, "[m] ground points fitted to the turn's floor");
        v.angle("level_floor_max_tilt",
                level_floor_max_tilt,
                "[deg] the constraint is skipped where the turn's floor is tilted more than this");
        v.field("level_floor_max_offset",
                level_floor_max_offset,
                "[m] ... or lies more than this above or below the map's floor");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

/// 2D path: scan-to-map point-to-line ICP odometry for planar laser scans, wheel odometry as the
/// prior.
struct ScanOdometry2DParams {
    double keyscan_distance = 0.2;             ///< [m] a scan joins the map after this motion
    double keyscan_rotation = 5 * M_PI / 180;  ///< [rad] ... or this rotation
    double map_radius = 15.0;                  ///< [m] keyscans within this radius form the map
    int max_map_keyscans = 40;                 ///< most recent keyscans kept in the local map
    double map_path_length = 0;   ///< [m] keyscans taken longer ago (path travelled) leave; 0 = off
    double map_voxel = 0.1;       ///< [m] voxel of the local map
    double point_spacing = 0.03;  ///< [m] scan points closer than this are merged
    int icp_max_iterations = 30;
    double icp_max_distance_start = 1.0;      ///< [m] correspondence gate, first iteration
    double icp_max_distance_end = 0.2;        ///< [m] correspondence gate after 5 iterations
    double icp_huber = 0.05;                  ///< [m] Huber threshold of the residuals
    double prior_sigma_xy = 0.02;             ///< [m] wheel-odometry prior, per scan
    double prior_sigma_yaw = 2 * M_PI / 180;  ///< [rad] wheel-odometry prior, per scan
    double prior_sigma_xy_per_m = 0;          ///< translation prior sigma grows by this x |step|
    double prior_sigma_yaw_per_rad = 0;       ///< yaw prior sigma grows by this x |turn|
    double no_odometry_prior_scale = 5.0;     ///< constant-velocity prior is this much weaker
    double min_inlier_fraction = 0.3;         ///< ICP below this: keep the prior
    double max_correction = 1.0;              ///< [m] ICP moving the prior further: keep it
    /// Effective line-like points facing a translation direction below which that direction is
    /// left to the prior (corridors); 0 = off. See registration::Icp2DSettings.
    double degenerate_min_points = 5;
    /// Odometry gate along the weakest direction (doc/localmap.md, branch stall2d): when the
    /// scan constrains its weakest translation direction by fewer than weak_gate_min_points
    /// effective points, an ICP result that moves its start along that direction by more than
    /// weak_gate_sigmas times the start's prior sigma (the odometry's, or the constant-velocity
    /// one) is matched again with that direction held at the start; 0 = off. In a corridor a
    /// few door frames or a person can pull a scan 0.1-0.4 m along the axis against an odometry
    /// step of 5 cm, and the map and the pose drift apart until a later scan takes a wrong yaw
    /// minimum (intel t = 2229.94 s, jitter seed 27). The level is the one the calibration and
    /// the closures take as well constrained (calibration_min_points, loop_min_constraint).
    double weak_gate_min_points = 30;
    double weak_gate_sigmas = 5;
    /// The gate acts only on doubtful matches: under multi_start_below_inliers of the scan
    /// matched, and not in an odometry turn of multi_start_turn or more (doc/localmap.md, branch
    /// stall2d: on ACES it then holds no scan, the intel stall's slides matched 0.72-0.90).
    bool weak_gate_doubtful_only = false;
    /// Under weak_gate_doubtful_only, a scan matched whole (outside turns, not a constant-velocity
    /// win) is still held when its result moves the robot along the weak direction against its
    /// wheels: outside the span from standing still to the odometry's own motion along it,
    /// widened by the gate (weak_gate_sigmas prior sigmas) at both ends. A wheel slip makes the
    /// odometry over-read, so a correction towards standing still stands; a match that drives
    /// the robot backwards against a forward odometry step (a cart pushed away, the map's lagging
    /// copy of a moving object) or beyond it does not (doc/localmap.md, stall2d round 3).
    bool weak_gate_against_wheels = false;
    /// Stability check: every odometry reading is moved by N(0, jitter_xy) in x and y and
    /// N(0, jitter_yaw) in yaw (independent per reading, seeded by jitter_seed); 0 = off.
    /// Online odometry calibration: the wheel-odometry increments are scaled (translation and
    /// yaw separately) by least-squares factors fitted to the ICP increments of well
    /// constrained scans, forgetting over `calibration_window`. Wheel odometry of these logs is
    /// off by -5 % in distance (fr079) and -10 % in turn (intel); in corridors, where the prior
    /// alone carries the along-axis motion, that error would go straight into the map.
    bool odometry_calibration = false;
    double calibration_window = 50.0;      ///< [m] (and the same number of radians of turn)
    bool calibration_yaw = true;           ///< also scale the yaw (false: translation only)
    double calibration_min_points = 30;    ///< ICP constraint (effective points) to learn from
    double calibration_max_factor = 1.25;  ///< factors are clamped to [1/this, this]
    /// Extrapolate the latest odometry reading to the scan's time (constant velocity from the
    /// last two readings) instead of taking it as is.
    bool odometry_extrapolate = false;
    /// Interpolate the odometry to the scan's time between the readings before and after it
    /// (the scan waits for the next reading; LocalMapBuilder2D::wantsOdometryAfter). The raw
    /// CARMEN logs stamp a scan 0.05-0.18 s after the odometry reading it follows (aces);
    /// that varying lag moves the prior along a corridor's axis, where the prior carries it.
    bool odometry_interpolate = false;
    /// The interpolation trusts the stamps of the two readings around the scan only when the
    /// odometry's motion between them is possible in their interval: at most
    /// `interpolate_max_speed` and `interpolate_max_turn_rate`. Otherwise (a burst of readings
    /// stamped together) the latest reading at or before the scan is its prior, as without
    /// interpolation. The raw intel log delivers its messages in bursts: 48 % of its scans fall
    /// between readings stamped under 10 ms apart that moved 2-4 cm (36-46 m/s, up to 4000
    /// deg/s); aces and fr079 are regular (under 0.9 m/s and 70 deg/s between readings). Long
    /// intervals are trusted: aces has a 2.95 s gap over which the odometry turned 61 deg, with
    /// the scan stamped at its end, where the latest reading would be 60 deg off.
    double interpolate_max_speed = 2.0;                   ///< [m/s]
    double interpolate_max_turn_rate = 180 * M_PI / 180;  ///< [rad/s]
    /// ... and only when the last `interpolate_clean_readings` reading intervals up to the
    /// later reading all passed that check: in a stretch delivered in bursts the stamps are
    /// arrival times even where one interval looks plausible. The intel log: 16023 of its 26914
    /// reading intervals fail the check, and 2.4 % of its readings end 16 clean ones; aces: 1
    /// interval fails, fr079: none.
    int interpolate_clean_readings = 16;
    /// Also start the ICP from constant velocity (weaker prior) when it differs from the
    /// odometry prediction by more than hypothesis_min_distance / _angle; the better fit wins.
    bool constant_velocity_hypothesis = true;
    double hypothesis_min_distance = 0.05;         ///< [m]
    double hypothesis_min_angle = 2 * M_PI / 180;  ///< [rad]
    /// Scan deskew (motion distortion): the beams of one scan are taken over the sweep; each is
    /// moved by the robot's motion between its own time and the scan's stamp (constant
    /// velocity over the last deskew_velocity_window of the estimate and the prior). Beam i of
    /// N is taken at stamp + (i / (N - 1) - deskew_stamp_at) deskew_sweep_time; 0 = off.
    double deskew_sweep_time = 0;         ///< [s] first to last beam
    double deskew_stamp_at = 1.0;         ///< where in the sweep the stamp is: 0 first beam, 1 last
    double deskew_velocity_window = 0.2;  ///< [s] the velocity is averaged over this
    double jitter_xy = 0;                 ///< [m]
    double jitter_yaw = 0;                ///< [rad]
    int jitter_seed = 1;                  ///< random seed of the jitter
    /// Loop closure (beyond the paper; doc/localmap.md "Loop closure"): a pose graph over nodes
    /// taken from the keyscans every loop_node_distance / _rotation, with odometry edges and loop
    /// edges verified by ICP of the recent submap against an old one; optimised with MRPT's SPA.
    bool loop_closure = true;
    double loop_node_distance = 1.0;              ///< [m] a keyscan becomes a node after this
    double loop_node_rotation = 20 * M_PI / 180;  ///< [rad] ... or this rotation
    double loop_min_path = 20.0;             ///< [m] candidates were passed at least this path ago
    double loop_check_every = 2.0;           ///< [m] of path between two candidate searches
    double loop_search_radius = 1.0;         ///< [m] candidate search radius right after a closure
    double loop_search_radius_per_m = 0.03;  ///< ... growing by this per m travelled since
    double loop_max_search_radius = 6.0;     ///< [m] cap of the search radius
    double loop_submap_path = 6.0;  ///< [m] a submap: the nodes within this path of its node
    double loop_icp_max_distance_start = 1.5;  ///< [m] correspondence gate of the closure ICP
    double loop_min_inliers = 0.5;     ///< share of the recent submap matched in the old one
    double loop_max_rms = 0.05;        ///< [m] closure ICP residual RMS
    double loop_min_constraint = 30;   ///< effective points facing each translation direction
    double loop_consistency_xy = 0.2;  ///< [m] two closures must agree within this (+1 % path)
    double loop_consistency_yaw = 2 * M_PI / 180;  ///< [rad] ... and this
    double loop_pending_path = 15.0;       ///< [m] an unconfirmed closure is forgotten after this
    double loop_odometry_sigma_xy = 0.02;  ///< [m] odometry edge sigma per m
    double loop_odometry_sigma_yaw = 0.5 * M_PI / 180;  ///< [rad] odometry edge sigma per m
    double loop_sigma_xy = 0.05;                        ///< [m] loop edge sigma (floor)
    double loop_sigma_yaw = 0.5 * M_PI / 180;           ///< [rad] loop edge sigma (floor)
    /// A closure ICP that does not fit is retried from the estimate rotated by multiples of
    /// loop_yaw_search_step up to +-loop_yaw_search (0 = off).
    double loop_yaw_search = 0;                    ///< [rad]
    double loop_yaw_search_step = 5 * M_PI / 180;  ///< [rad]
    /// Accept closures constrained in one translation direction only (corridors); that
    /// direction is held at the estimate and left out of the edge.
    bool loop_degenerate_closures = false;
    /// Final batch pass (doc/localmap.md, branch lz2d6), after the last scan: every node is
    /// matched (recent-side submap of +-loop_submap_path / 2 around it) against the submap of
    /// every old node within loop_final_radius in the optimised graph (the nearest one of each
    /// stretch passed at least loop_min_path before); a verified match is added as an edge if it
    /// agrees with the graph (loop_consistency_xy / _yaw) or with another verified match within
    /// loop_pending_path; then the graph is optimised and the frames re-interpolated. Repeated
    /// loop_final_rounds times (0 = off).
    int loop_final_rounds = 2;
    double loop_final_radius = 3.0;                  ///< [m]
    double loop_final_icp_max_distance_start = 1.5;  ///< [m] first gate of the final pass' ICP
    /// Doubtful scan matches: an ICP result that moves its start by more than
    /// suspicious_correction_xy or _yaw is refused (the start kept) unless it matches clearly
    /// more scan points than the start does (by suspicious_min_gain of the scan); 0 = off.
    double suspicious_correction_xy = 0;                ///< [m]
    double suspicious_correction_yaw = 5 * M_PI / 180;  ///< [rad]
    double suspicious_min_gain = 0.1;                   ///< share of the scan
    /// Poor scan matches (inlier share below rescue_below_inliers; 0 = off) are retried from
    /// the start rotated by +-1 and +-2 rescue_yaw_step (weak prior); the best fit wins.
    double rescue_below_inliers = 0;
    double rescue_yaw_step = 5 * M_PI / 180;  ///< [rad]
    /// Multi-start scan matching for doubtful scans (doc/localmap.md, branch lz2d4): a scan whose
    /// ICP result matches less than multi_start_below_inliers, moves its start by more than
    /// multi_start_correction_xy / _yaw, or comes in a turn of multi_start_turn a scan (odometry
    /// or last motion), is also matched from the other prior (odometry / constant velocity) and
    /// from yaw offsets of +-1..multi_start_steps x multi_start_yaw_step around its start (weak
    /// prior). The results are compared by scoreScanMatch (registration/icp_2d.h): tight-gate
    /// share minus multi_start_see_through_weight x the share of map points seen through; another
    /// result replaces the first only when better by multi_start_margin.
    bool multi_start = true;
    double multi_start_below_inliers = 0.9;
    double multi_start_correction_xy = 0.1;              ///< [m]
    double multi_start_correction_yaw = 3 * M_PI / 180;  ///< [rad]
    double multi_start_turn = 4 * M_PI / 180;            ///< [rad] per scan
    double multi_start_yaw_step = 5 * M_PI / 180;        ///< [rad]
    int multi_start_steps = 3;                           ///< offsets +-1..this x the step
    double multi_start_tight_gate = 0.03;                ///< [m] point-to-line gate of the score
    double multi_start_free_margin = 0.3;                ///< [m] see-through margin of the score
    double multi_start_bin = 1 * M_PI / 180;             ///< [rad] bearing bin of the score
    double multi_start_see_through_weight = 1.0;
    double multi_start_margin = 0.03;
    /// Another start's result must also score above this (aces t = 613.04 s: a scan that
    /// matches nowhere, the best other start scored -0.43, moved 18.7 deg and broke the map).
    double multi_start_min_score = 0.0;

    template <class V>
    void visit(V& v) {
        v.field("keyscan_distance", keyscan_distance, "[m] motion before a scan joins the map");
        v.angle("keyscan_rotation", keyscan_rotation, "[deg] rotation before a scan joins the map");
        v.field("map_radius", map_radius, "[m] keyscans within this radius form the local map");
        v.field("max_map_keyscans", max_map_keyscans, "most recent keyscans in the local map");
        v.field("map_path_length",
                map_path_length,
                "[m] keyscans taken more than this path ago leave the local map (0: off)");
        v.field("map_voxel", map_voxel, "[m] voxel of the local map");
        v.field("point_spacing", point_spacing, "[m] scan points closer than this are merged");
        v.field("icp_max_iterations", icp_max_iterations, "point-to-line ICP iteration cap");
        v.field("icp_max_distance_start", icp_max_distance_start, "[m] first correspondence gate");
        v.field("icp_max_distance_end", icp_max_distance_end, "[m] final correspondence gate");
        v.field("icp_huber", icp_huber, "[m] Huber threshold of point-to-line residuals");
        v.field("prior_sigma_xy", prior_sigma_xy, "[m] wheel-odometry prior sigma per scan");
        v.angle("prior_sigma_yaw", prior_sigma_yaw, "[deg] wheel-odometry prior sigma per scan");
        v.field("prior_sigma_xy_per_m",
                prior_sigma_xy_per_m,
                "the translation prior sigma grows by this times the step length");
        v.field("prior_sigma_yaw_per_rad",
                prior_sigma_yaw_per_rad,
                "the yaw prior sigma grows by this times the step's turn");
        v.field("no_odometry_prior_scale",
                no_odometry_prior_scale,
                "without odometry the constant-velocity prior sigma is this many times larger");
        v.field("min_inlier_fraction",
                min_inlier_fraction,
                "matched share below which the prior is kept");
        v.field("max_correction",
                max_correction,
                "[m] larger ICP corrections of the prior are refused");
        v.field("degenerate_min_points",
                degenerate_min_points,
                "translation directions constrained by fewer effective scan points are left to "
                "the prior (corridors; 0: off)");
        v.field("weak_gate_min_points",
                weak_gate_min_points,
                "a weakest translation direction constrained by fewer effective points is gated "
                "against the prior (0: off)");
        v.field("weak_gate_sigmas",
                weak_gate_sigmas,
                "ICP corrections along it beyond this many prior sigmas are held at the start");
        v.field("weak_gate_doubtful_only",
                weak_gate_doubtful_only,
                "the gate acts only on matches under multi_start_below_inliers, outside turns");
        v.field("weak_gate_against_wheels",
                weak_gate_against_wheels,
                "with weak_gate_doubtful_only: a match of the whole scan is still held when it "
                "moves the robot along the weak direction outside [standing, odometry] widened "
                "by the gate");
        v.field("odometry_calibration",
                odometry_calibration,
                "scale the odometry by factors fitted online to the ICP increments");
        v.field("calibration_window", calibration_window, "[m] forgetting distance of the fit");
        v.field("calibration_yaw",
                calibration_yaw,
                "the odometry calibration scales the yaw too (false: translation only)");
        v.field("calibration_min_points",
                calibration_min_points,
                "scans constrained by fewer effective points do not feed the fit");
        v.field("calibration_max_factor",
                calibration_max_factor,
                "odometry factors are clamped to [1/this, this]");
        v.field("odometry_extrapolate",
                odometry_extrapolate,
                "extrapolate the latest odometry reading to the scan time");
        v.field("odometry_interpolate",
                odometry_interpolate,
                "interpolate the odometry to the scan time (the scan waits for the next reading)");
        v.field("interpolate_max_speed",
                interpolate_max_speed,
                "[m/s] odometry readings moving faster between their stamps are not interpolated");
        v.angle(
            "interpolate_max_turn_rate",
            interpolate_max_turn_rate,
            "[deg/s] ... nor turning faster (a burst of stamps: the latest reading is the prior)");
        v.field("interpolate_clean_readings",
                interpolate_clean_readings,
                "... and only after this many reading intervals in a row passed that check");
        v.field("constant_velocity_hypothesis",
                constant_velocity_hypothesis,
                "also start the ICP from constant velocity when the odometry disagrees with it");
        v.field("hypothesis_min_distance",
                hypothesis_min_distance,
                "[m] disagreement that triggers the second start");
        v.angle("hypothesis_min_angle",
                hypothesis_min_angle,
                "[deg] disagreement that triggers the second start");
        v.field("deskew_sweep_time",
                deskew_sweep_time,
                "[s] scan deskew: time from the first to the last beam (0: off)");
        v.field("deskew_stamp_at",
                deskew_stamp_at,
                "scan deskew: the stamp's place in the sweep (0: first beam, 1: last)");
        v.field("deskew_velocity_window",
                deskew_velocity_window,
                "[s] scan deskew: the velocity is averaged over this span of the estimate");
        v.field("jitter_xy", jitter_xy, "[m] stability check: odometry jitter sigma (0: off)");
        v.angle("jitter_yaw", jitter_yaw, "[deg] stability check: odometry jitter sigma");
        v.field("jitter_seed", jitter_seed, "random seed of the odometry jitter");
        v.field("loop_closure", loop_closure, "pose graph with loop closures (beyond the paper)");
        v.field("loop_node_distance", loop_node_distance, "[m] motion between two graph nodes");
        v.angle("loop_node_rotation", loop_node_rotation, "[deg] or rotation between two nodes");
        v.field("loop_min_path", loop_min_path, "[m] loop candidates were passed this path ago");
        v.field("loop_check_every", loop_check_every, "[m] path between candidate searches");
        v.field("loop_search_radius", loop_search_radius, "[m] search radius after a closure");
        v.field("loop_search_radius_per_m",
                loop_search_radius_per_m,
                "the search radius grows by this per m travelled since the last closure");
        v.field("loop_max_search_radius", loop_max_search_radius, "[m] search radius cap");
        v.field("loop_submap_path", loop_submap_path, "[m] path covered by a submap's nodes");
        v.field("loop_icp_max_distance_start",
                loop_icp_max_distance_start,
                "[m] first correspondence gate of the closure ICP");
        v.field("loop_min_inliers", loop_min_inliers, "share of the recent submap matched");
        v.field("loop_max_rms", loop_max_rms, "[m] closure ICP residual RMS cap");
        v.field("loop_min_constraint",
                loop_min_constraint,
                "effective points a closure needs facing each translation direction");
        v.field("loop_consistency_xy",
                loop_consistency_xy,
                "[m] two closures must agree within this (+1 % of the path between)");
        v.angle("loop_consistency_yaw", loop_consistency_yaw, "[deg] ... and this");
        v.field("loop_pending_path",
                loop_pending_path,
                "[m] an unconfirmed closure is forgotten after this path");
        v.field("loop_odometry_sigma_xy",
                loop_odometry_sigma_xy,
                "[m] odometry edge sigma per m of motion");
        v.angle("loop_odometry_sigma_yaw",
                loop_odometry_sigma_yaw,
                "[deg] odometry edge sigma per m of motion");
        v.field("loop_sigma_xy", loop_sigma_xy, "[m] loop edge sigma floor");
        v.angle("loop_sigma_yaw", loop_sigma_yaw, "[deg] loop edge sigma floor");
        v.angle("loop_yaw_search",
                loop_yaw_search,
                "[deg] a closure ICP that does not fit is retried from starts rotated up to "
                "this (0: off)");
        v.angle("loop_yaw_search_step", loop_yaw_search_step, "[deg] step of those starts");
        v.field("loop_degenerate_closures",
                loop_degenerate_closures,
                "accept corridor closures (constrained across the axis only)");
        v.field("loop_final_rounds",
                loop_final_rounds,
                "final batch pass after the last scan: rounds of dense node-to-old-node matching "
                "and re-optimisation (0: off)");
        v.field("loop_final_radius",
                loop_final_radius,
                "[m] final pass: old nodes within this distance of a node are tried");
        v.field("loop_final_icp_max_distance_start",
                loop_final_icp_max_distance_start,
                "[m] final pass: first correspondence gate of the ICP");
        v.field("suspicious_correction_xy",
                suspicious_correction_xy,
                "[m] ICP corrections larger than this (or _yaw) need a clearly better fit than "
                "their start (0: off)");
        v.angle("suspicious_correction_yaw",
                suspicious_correction_yaw,
                "[deg] ICP corrections larger than this need a clearly better fit");
        v.field("suspicious_min_gain",
                suspicious_min_gain,
                "share of the scan a doubtful ICP result must match more than its start");
        v.field("rescue_below_inliers",
                rescue_below_inliers,
                "scan matches with a lower inlier share are retried from rotated starts (0: off)");
        v.angle("rescue_yaw_step", rescue_yaw_step, "[deg] yaw step of the retried starts");
        v.field("multi_start",
                multi_start,
                "doubtful scan matches are retried from several starts, chosen by a tight-gate and "
                "see-through score");
        v.field("multi_start_below_inliers",
                multi_start_below_inliers,
                "multi-start when the ICP matched a smaller share of the scan");
        v.field("multi_start_correction_xy",
                multi_start_correction_xy,
                "[m] ... or moved its start further");
        v.angle("multi_start_correction_yaw",
                multi_start_correction_yaw,
                "[deg] ... or turned its start more");
        v.angle("multi_start_turn",
                multi_start_turn,
                "[deg] ... or the odometry or the last motion turned more in one scan");
        v.angle("multi_start_yaw_step", multi_start_yaw_step, "[deg] yaw step of the extra starts");
        v.field("multi_start_steps", multi_start_steps, "extra starts at +-1..this yaw steps");
        v.field("multi_start_tight_gate",
                multi_start_tight_gate,
                "[m] point-to-line gate of the multi-start score");
        v.field("multi_start_free_margin",
                multi_start_free_margin,
                "[m] map points this much closer than the scan's return count as seen through");
        v.angle("multi_start_bin", multi_start_bin, "[deg] bearing bin of the see-through check");
        v.field("multi_start_see_through_weight",
                multi_start_see_through_weight,
                "weight of the see-through share in the multi-start score");
        v.field("multi_start_margin",
                multi_start_margin,
                "another start's result must score this much better to replace the first");
        v.field("multi_start_min_score",
                multi_start_min_score,
                "another start's result must also score above this");
    }
    void validate() const;
    COOPMAP_PARAMS_IO()
};

}  // namespace coopmap::localmap
