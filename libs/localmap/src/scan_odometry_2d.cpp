// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/scan_odometry_2d.h"

#include <coopmap/registration/icp_2d.h>
#include <coopmap/registration/voxel_filter_2d.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <unordered_map>

namespace coopmap::localmap {
using mrpt::poses::CPose2D;
using registration::alignPointToLine;
using registration::Icp2DSettings;
using registration::LineMap2D;

namespace {
/// Scan returns in the robot frame (deskewed), thinned so that consecutive kept points are at
/// least `spacing` apart (scans are ordered by bearing, so this is a cheap 1D voxel filter).
std::vector<Eigen::Vector2d> robotPoints(const core::ScanFrame& scan,
                                         double spacing,
                                         const Eigen::Vector3d& v,
                                         double sweep_time,
                                         double stamp_at) {
    std::vector<Eigen::Vector2d> out;
    const auto pts = deskewedRobotPoints(scan, v, sweep_time, stamp_at);
    out.reserve(pts.size());
    for (const auto& q : pts) {
        if (!out.empty() && (q - out.back()).norm() < spacing) continue;
        out.push_back(q);
    }
    return out;
}

double angleDiff(double a, double b) { return std::remainder(a - b, 2 * M_PI); }

/// `u` or -u, whichever points ahead of the robot at `pose` (not behind its heading).
Eigen::Vector2d ahead(const Eigen::Vector2d& u, const CPose2D& pose) {
    return u.dot(Eigen::Vector2d(std::cos(pose.phi()), std::sin(pose.phi()))) < 0 ? -u : u;
}

}  // namespace

std::vector<Eigen::Vector2d> deskewedRobotPoints(const core::ScanFrame& scan,
                                                 const Eigen::Vector3d& v,
                                                 double sweep_time,
                                                 double stamp_at) {
    std::vector<Eigen::Vector2d> out;
    out.reserve(scan.ranges.size());
    const double inc = scan.angleIncrement();
    const double n1 = scan.ranges.size() > 1 ? static_cast<double>(scan.ranges.size() - 1) : 1.0;
    const bool moving = sweep_time > 0 && v.squaredNorm() > 0;
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
        if (i < scan.valid.size() && !scan.valid[i]) continue;
        const double a = scan.angle_start + inc * static_cast<double>(i);
        const double r = scan.ranges[i];
        double x, y, z;
        scan.T_robot_sensor.composePoint(r * std::cos(a), r * std::sin(a), 0.0, x, y, z);
        if (moving) {
            // The robot at the beam's time, seen from the robot at the stamp (exact for a
            // constant twist).
            const double tau = (static_cast<double>(i) / n1 - stamp_at) * sweep_time;
            const double th = v.z() * tau;
            double dx = v.x() * tau, dy = v.y() * tau;
            if (std::abs(th) > 1e-9) {
                const double s = std::sin(th) / th, c = (1 - std::cos(th)) / th;
                const double ux = s * dx - c * dy, uy = c * dx + s * dy;
                dx = ux;
                dy = uy;
            }
            const double ct = std::cos(th), st = std::sin(th);
            const double qx = dx + ct * x - st * y, qy = dy + st * x + ct * y;
            x = qx;
            y = qy;
        }
        out.emplace_back(x, y);
    }
    return out;
}

struct ScanOdometry2D::Impl {
    ScanOdometry2DParams params;
    struct Keyscan {
        CPose2D T_map_robot;
        std::vector<Eigen::Vector2d> points_map;
        double path = 0;  // [m] travelled when it was taken
    };
    double path = 0;  // [m] travelled so far (estimate)
    // Recent estimates (stamp, T_map_robot): the deskew velocity.
    std::deque<std::pair<double, CPose2D>> recent;
    std::deque<Keyscan> keyscans;
    LineMap2D map{{}};
    bool started = false;
    CPose2D pose;            // T_map_robot of the last scan
    CPose2D last_increment;  // robot motion between the last two scans (constant-velocity prior)
    std::optional<CPose2D> last_odom;
    // Online odometry calibration: least-squares sums with forgetting (odometry^2, odometry x ICP).
    double cal_t_oo = 0, cal_t_oi = 0, cal_r_oo = 0, cal_r_oi = 0;
    double cal_t_seen = 0, cal_r_seen = 0;  // [m], [rad] of odometry that fed the fit

    double factor(double oo, double oi, double seen, double min_seen) const {
        if (seen < min_seen || oo <= 0) return 1.0;
        const double m = params.calibration_max_factor;
        return std::clamp(oi / oo, 1.0 / m, m);
    }
    [[nodiscard]] double translationFactor() const {
        return factor(cal_t_oo, cal_t_oi, cal_t_seen, 2.0);
    }
    [[nodiscard]] double yawFactor() const { return factor(cal_r_oo, cal_r_oi, cal_r_seen, M_PI); }

    // Odometry and ICP motion accumulated since the last calibration checkpoint. Learning from
    // single scans would dilute the fit (regression towards 0: the per-scan odometry increments
    // are noisy from the reading-to-scan timing), so pairs of ~0.5 m / 20 deg chunks are used.
    CPose2D chunk_odo, chunk_icp;
    double chunk_len = 0, chunk_turn = 0;

    void learn(const CPose2D& odo, const CPose2D& icp, bool usable) {
        if (!usable) {  // a poorly constrained scan spoils the chunk
            chunk_odo = chunk_icp = CPose2D();
            chunk_len = chunk_turn = 0;
            return;
        }
        chunk_odo = chunk_odo + odo;
        chunk_icp = chunk_icp + icp;
        chunk_len += std::hypot(odo.x(), odo.y());
        chunk_turn += std::abs(odo.phi());
        if (chunk_len < 0.5 && chunk_turn < 20 * M_PI / 180) return;
        const double w = params.calibration_window;
        const double len = std::hypot(chunk_odo.x(), chunk_odo.y());
        if (len > 0.2) {
            const double f = std::exp(-len / w);
            cal_t_oo = f * cal_t_oo + len * len;
            cal_t_oi = f * cal_t_oi + chunk_odo.x() * chunk_icp.x() + chunk_odo.y() * chunk_icp.y();
            cal_t_seen += len;
        }
        const double turn = std::abs(chunk_odo.phi());
        if (turn > 10 * M_PI / 180) {
            const double f = std::exp(-turn / w);
            cal_r_oo = f * cal_r_oo + chunk_odo.phi() * chunk_odo.phi();
            cal_r_oi = f * cal_r_oi + chunk_odo.phi() * chunk_icp.phi();
            cal_r_seen += turn;
        }
        chunk_odo = chunk_icp = CPose2D();
        chunk_len = chunk_turn = 0;
    }

    explicit Impl(const ScanOdometry2DParams& p) : params(p) {}

    void addKeyscan(const std::vector<Eigen::Vector2d>& pts_robot) {
        Keyscan k{pose, {}, path};
        k.points_map.reserve(pts_robot.size());
        for (const auto& p : pts_robot) {
            const auto q = pose.composePoint(mrpt::math::TPoint2D(p.x(), p.y()));
            k.points_map.emplace_back(q.x, q.y);
        }
        keyscans.push_back(std::move(k));
        // Keyscans leave the map by count and by the path travelled since (so that turning
        // on the spot, which adds a keyscan every keyscan_rotation, does not push out the map).
        while (
            static_cast<int>(keyscans.size()) > params.max_map_keyscans ||
            (params.map_path_length > 0 && path - keyscans.front().path > params.map_path_length))
            keyscans.pop_front();
        rebuildMap();
    }

    /// The local map from the keyscans within map_radius of the current pose.
    void rebuildMap() {
        std::vector<Eigen::Vector2d> all;
        for (const auto& ks : keyscans) {
            if (ks.T_map_robot.distance2DTo(pose.x(), pose.y()) > params.map_radius) continue;
            all.insert(all.end(), ks.points_map.begin(), ks.points_map.end());
        }
        map = LineMap2D(registration::voxelCentroids(all, params.map_voxel));
    }
};

ScanOdometry2D::ScanOdometry2D(const ScanOdometry2DParams& params)
    : impl_(std::make_unique<Impl>(params)) {}
ScanOdometry2D::~ScanOdometry2D() = default;

ScanOdometry2DStep ScanOdometry2D::process(const core::ScanFrame& scan,
                                           const std::optional<CPose2D>& T_odom_robot) {
    auto& s = *impl_;
    ScanOdometry2DStep step;

    // Prior: the wheel-odometry increment, else constant velocity.
    CPose2D increment = s.last_increment;
    std::optional<CPose2D> odo_increment;
    if (T_odom_robot && s.last_odom) {
        odo_increment = *T_odom_robot - *s.last_odom;
        increment = *odo_increment;
        if (s.params.odometry_calibration) {
            const double kt = s.translationFactor();
            const double kr = s.params.calibration_yaw ? s.yawFactor() : 1.0;
            increment = CPose2D(kt * increment.x(), kt * increment.y(), kr * increment.phi());
        }
    }
    if (T_odom_robot) s.last_odom = T_odom_robot;

    // Deskew velocity: from the estimate deskew_velocity_window ago to the prior of this scan
    // (single scan intervals are too noisy: some logs stamp bursts of scans within 10 ms).
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
    if (s.params.deskew_sweep_time > 0 && s.started && !s.recent.empty()) {
        const CPose2D now = s.pose + increment;
        const auto& [t0, p0] = s.recent.front();
        const double dt = scan.timestamp - t0;
        if (dt >= 0.25 * s.params.deskew_velocity_window) {
            const CPose2D d = now - p0;  // in p0's frame
            const double c = std::cos(d.phi()), sn = std::sin(d.phi());
            // Mean translation velocity in the current robot frame.
            velocity << (c * d.x() + sn * d.y()) / dt, (-sn * d.x() + c * d.y()) / dt, d.phi() / dt;
        }
    }
    const auto pts = robotPoints(scan,
                                 s.params.point_spacing,
                                 velocity,
                                 s.params.deskew_sweep_time,
                                 s.params.deskew_stamp_at);

    if (!s.started) {
        s.started = true;
        s.pose = CPose2D();
        if (s.params.deskew_sweep_time > 0) s.recent.emplace_back(scan.timestamp, s.pose);
        if (!pts.empty()) s.addKeyscan(pts);
        step.T_map_robot = s.pose;
        step.keyscan = !pts.empty();
        step.points = pts;
        step.covariance = Eigen::Matrix3d::Identity() * 1e-8;  // the origin, by definition
        return step;
    }

    const CPose2D prior = s.pose + increment;
    CPose2D estimate = prior;
    step.prior = prior;
    step.odometry_scale = s.translationFactor();
    step.odometry_yaw_scale = s.params.calibration_yaw ? s.yawFactor() : 1.0;
    if (pts.size() >= 10 && s.map.size() >= 10) {
        // The prior's sigma is given in the robot frame; rotate it into the map frame.
        const double scale = T_odom_robot ? 1.0 : s.params.no_odometry_prior_scale;
        const double step_len = std::hypot(increment.x(), increment.y());
        const double sxy =
            (s.params.prior_sigma_xy + s.params.prior_sigma_xy_per_m * step_len) * scale;
        const double syaw = (s.params.prior_sigma_yaw +
                             s.params.prior_sigma_yaw_per_rad * std::abs(increment.phi())) *
                            scale;
        Icp2DSettings settings;
        settings.max_iterations = s.params.icp_max_iterations;
        settings.max_distance_start = s.params.icp_max_distance_start;
        settings.max_distance_end = s.params.icp_max_distance_end;
        settings.huber = s.params.icp_huber;
        settings.degenerate_min_points = s.params.degenerate_min_points;
        settings.prior_information.diagonal() << 1 / (sxy * sxy), 1 / (sxy * sxy),
            1 / (syaw * syaw);
        Icp2DSettings weak_settings = settings;  // the weaker prior of the other starts
        weak_settings.prior_information /=
            s.params.no_odometry_prior_scale * s.params.no_odometry_prior_scale;
        auto r = alignPointToLine(s.map, pts, prior, settings);
        // Second hypothesis: constant velocity (the last ICP motion), when the wheels disagree
        // with it. Wheel odometry can be wrong outright (fr079: reversing reads as forward
        // motion, 3 m over 7 s); the better-fitting result wins.
        const CPose2D cv_prior = s.pose + s.last_increment;
        if (s.params.constant_velocity_hypothesis && T_odom_robot &&
            (cv_prior.distanceTo(prior) > s.params.hypothesis_min_distance ||
             std::abs(angleDiff(cv_prior.phi(), prior.phi())) > s.params.hypothesis_min_angle)) {
            Icp2DSettings cv = settings;
            const double k = s.params.no_odometry_prior_scale;
            cv.prior_information /= k * k;
            const auto r2 = alignPointToLine(s.map, pts, cv_prior, cv);
            const bool better = r2.inlier_fraction > r.inlier_fraction + 0.01 ||
                                (r2.inlier_fraction >= r.inlier_fraction - 0.01 && r2.rms < r.rms);
            if (better) {
                r = r2;
                step.hypothesis = 1;
            }
        }
        const CPose2D& start = step.hypothesis == 1 ? cv_prior : prior;
        // A poor match (in-place turns, clutter): also start from yaw offsets around the
        // start, with the weak prior; the best-fitting result wins.
        if (s.params.rescue_below_inliers > 0 &&
            r.inlier_fraction < s.params.rescue_below_inliers) {
            Icp2DSettings weak = settings;
            const double k = s.params.no_odometry_prior_scale;
            weak.prior_information /= k * k;
            for (const int m : {-2, -1, 1, 2}) {
                const CPose2D st(start.x(), start.y(), start.phi() + m * s.params.rescue_yaw_step);
                const auto r3 = alignPointToLine(s.map, pts, st, weak);
                if (r3.inlier_fraction > r.inlier_fraction + 0.02 ||
                    (r3.inlier_fraction >= r.inlier_fraction - 0.01 && r3.rms < 0.8 * r.rms)) {
                    r = r3;
                    step.hypothesis = 2;
                }
            }
        }
        // Doubtful match: also start from the other prior and from yaw offsets, and let a score
        // that discriminates (tight gate, see-through) choose.
        const auto& P = s.params;
        if (P.multi_start) {
            const bool turn = std::abs(increment.phi()) >= P.multi_start_turn ||
                              std::abs(s.last_increment.phi()) >= P.multi_start_turn;
            const bool doubt =
                turn || r.inlier_fraction < P.multi_start_below_inliers ||
                r.pose.distanceTo(start) > P.multi_start_correction_xy ||
                std::abs(angleDiff(r.pose.phi(), start.phi())) > P.multi_start_correction_yaw;
            if (doubt) {
                step.multi_start = true;
                const Eigen::Vector2d sensor(scan.T_robot_sensor.x(), scan.T_robot_sensor.y());
                const auto score = [&](const CPose2D& pose) {
                    const auto sc = registration::scoreScanMatch(s.map,
                                                                 pts,
                                                                 pose,
                                                                 sensor,
                                                                 P.multi_start_tight_gate,
                                                                 P.icp_max_distance_end,
                                                                 P.multi_start_free_margin,
                                                                 P.multi_start_bin);
                    return sc.tight_fraction - P.multi_start_see_through_weight * sc.see_through;
                };
                Icp2DSettings weak = settings;
                const double k = P.no_odometry_prior_scale;
                weak.prior_information /= k * k;
                std::vector<CPose2D> starts;
                const CPose2D& other = step.hypothesis == 1 ? prior : cv_prior;
                if (T_odom_robot) starts.push_back(other);
                for (int m = 1; m <= P.multi_start_steps; ++m)
                    for (const int sg : {-1, 1})
                        starts.emplace_back(
                            start.x(), start.y(), start.phi() + sg * m * P.multi_start_yaw_step);
                const double s0 = score(r.pose);
                step.score = s0;
                double best = s0 + P.multi_start_margin;
                for (const auto& st : starts) {
                    const auto rk = alignPointToLine(s.map, pts, st, weak);
                    if (rk.inlier_fraction < P.min_inlier_fraction) continue;
                    const double sk = score(rk.pose);
                    // A result that sees more of the map through the scan's free space than
                    // it matches tightly is no match, however it compares with the first.
                    if (sk > best && sk > P.multi_start_min_score) {
                        best = sk;
                        r = rk;
                        step.hypothesis = 3;
                        step.score = sk;
                    }
                }
            }
        }
        // Odometry gate: along a weakly constrained direction a correction far beyond what the
        // start's prior allows is the map's own lagging copy of the walls (or a few clutter
        // points) pulling, not the robot; that direction is held at the start.
        // The reference is the odometry prior, the one measurement of the motion along that
        // direction that does not come from the scans, unless the constant-velocity start won
        // outright (then it and its weaker sigma). A multi-start result is also measured against
        // the odometry when its first result came from constant velocity: that prediction
        // carries the previous scan's correction, and holding at it repeats a slide.
        const bool cv_start = step.hypothesis == 1;
        const CPose2D& ref = cv_start ? cv_prior : prior;
        const Eigen::Vector2d u = r.weak_direction;
        const double along = u.dot(Eigen::Vector2d(r.pose.x() - ref.x(), r.pose.y() - ref.y()));
        step.weak_along = ahead(u, prior).dot(u) * along;
        step.unheld = r.pose;
        // Only doubtful matches (weak_gate_doubtful_only): a scan matched whole, or one after an
        // odometry turn (whose translation the odometry knows less well, and where the
        // multi-start is the arbiter), keeps its correction; with weak_gate_against_wheels a
        // whole match keeps it only while it does not drive the robot against its wheels.
        const bool turning = std::abs(increment.phi()) >= P.multi_start_turn;
        const bool doubtful_match = r.inlier_fraction < P.multi_start_below_inliers && !turning;
        // Against the wheels (weak_gate_against_wheels): the odometry's motion along u and the
        // result's, both from the last pose; the result may lie anywhere from standing still to
        // the odometry's motion (a slip over-reads), widened by the gate at both ends.
        const double gate_odo = P.weak_gate_sigmas * sxy;
        const Eigen::Vector2d last(s.pose.x(), s.pose.y());
        const double odo_move = u.dot(Eigen::Vector2d(prior.x(), prior.y()) - last);
        const double icp_move = u.dot(Eigen::Vector2d(r.pose.x(), r.pose.y()) - last);
        const bool against_wheels = icp_move < std::min(0.0, odo_move) - gate_odo ||
                                    icp_move > std::max(0.0, odo_move) + gate_odo;
        const bool whole_against_wheels =
            P.weak_gate_against_wheels && !turning && !cv_start && T_odom_robot && against_wheels;
        if (P.weak_gate_min_points > 0 && r.min_constraint < P.weak_gate_min_points &&
            (!P.weak_gate_doubtful_only || doubtful_match || whole_against_wheels)) {
            const double sigma = cv_start ? sxy * P.no_odometry_prior_scale : sxy;
            if (std::abs(along) > P.weak_gate_sigmas * sigma) {
                // Hold: 1 mm along u, the start's own prior elsewhere (the weak one after a
                // multi-start or rescue switch, whose starts were turned).
                Icp2DSettings held = step.hypothesis == 0 ? settings : weak_settings;
                constexpr double kHold = 1e-3;  // [m]
                held.prior_information.topLeftCorner<2, 2>() += u * u.transpose() / (kHold * kHold);
                const CPose2D from(
                    r.pose.x() - along * u.x(), r.pose.y() - along * u.y(), r.pose.phi());
                r = alignPointToLine(s.map, pts, from, held);
                step.weak_held = true;
            }
        }
        step.goodness = r.inlier_fraction;
        step.degenerate = r.degenerate;
        step.min_constraint = r.min_constraint;
        step.weak_direction = ahead(r.weak_direction, prior);
        step.iterations = r.iterations;
        const bool plausible = r.pose.distanceTo(start) <= s.params.max_correction &&
                               std::abs(angleDiff(r.pose.phi(), start.phi())) <= 0.35;
        bool doubtful = false;
        if (s.params.suspicious_correction_xy > 0 &&
            (r.pose.distanceTo(start) > s.params.suspicious_correction_xy ||
             std::abs(angleDiff(r.pose.phi(), start.phi())) > s.params.suspicious_correction_yaw)) {
            // A large correction: believe it only if it fits clearly better than its start.
            const double gate = s.params.icp_max_distance_end;
            const auto at_icp = registration::scoreAlignment(s.map, pts, r.pose, gate);
            const auto at_start = registration::scoreAlignment(s.map, pts, start, gate);
            doubtful =
                at_icp.matched_fraction < at_start.matched_fraction + s.params.suspicious_min_gain;
            step.doubtful = doubtful;
        }
        if (r.inlier_fraction >= s.params.min_inlier_fraction && plausible && !doubtful) {
            estimate = r.pose;
            step.icp_used = true;
            step.covariance = r.covariance;
        } else if (doubtful) {
            estimate = start;
        }
        if (s.params.odometry_calibration && odo_increment)
            s.learn(*odo_increment,
                    estimate - s.pose,
                    step.icp_used && r.min_constraint >= s.params.calibration_min_points);
    }
    s.path += estimate.distanceTo(s.pose);
    s.last_increment = estimate - s.pose;
    s.pose = estimate;
    if (s.params.deskew_sweep_time > 0) {
        s.recent.emplace_back(scan.timestamp, estimate);
        while (s.recent.size() > 1 &&
               scan.timestamp - s.recent[1].first >= s.params.deskew_velocity_window)
            s.recent.pop_front();
    }
    step.T_map_robot = estimate;
    step.path = s.path;
    step.points = pts;

    const auto& last_key = s.keyscans.empty() ? CPose2D() : s.keyscans.back().T_map_robot;
    if (s.keyscans.empty() || estimate.distanceTo(last_key) >= s.params.keyscan_distance ||
        std::abs(angleDiff(estimate.phi(), last_key.phi())) >= s.params.keyscan_rotation) {
        if (!pts.empty()) {
            s.addKeyscan(pts);
            step.keyscan = true;
        }
    }
    return step;
}

void ScanOdometry2D::remap(const std::function<CPose2D(const CPose2D&, double)>& f) {
    auto& s = *impl_;
    for (auto& k : s.keyscans) {
        const CPose2D moved = f(k.T_map_robot, k.path);
        const CPose2D T_new_old = moved + (-k.T_map_robot);
        for (auto& p : k.points_map) {
            const auto q = T_new_old.composePoint(mrpt::math::TPoint2D(p.x(), p.y()));
            p = Eigen::Vector2d(q.x, q.y);
        }
        k.T_map_robot = moved;
    }
    const CPose2D moved = f(s.pose, s.path);
    const CPose2D T_new_old = moved + (-s.pose);
    for (auto& r : s.recent) r.second = T_new_old + r.second;  // recent: moved with the pose
    s.pose = moved;
    s.rebuildMap();
}

std::vector<Eigen::Vector2d> ScanOdometry2D::mapPoints() const {
    std::vector<Eigen::Vector2d> out;
    for (const auto& k : impl_->keyscans)
        out.insert(out.end(), k.points_map.begin(), k.points_map.end());
    return out;
}

}  // namespace coopmap::localmap
