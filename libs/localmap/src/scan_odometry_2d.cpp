// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/scan_odometry_2d.h"

#include <coopmap/registration/icp_2d.h>

#include <cmath>
#include <deque>
#include <unordered_map>

namespace coopmap::localmap {
using mrpt::poses::CPose2D;
using registration::alignPointToLine;
using registration::Icp2DSettings;
using registration::LineMap2D;

namespace {
/// Valid scan returns in the robot frame, thinned so that consecutive kept points are at least
/// `spacing` apart (scans are ordered by bearing, so this is a cheap 1D voxel filter).
std::vector<Eigen::Vector2d> robotPoints(const core::ScanFrame& scan, double spacing) {
    std::vector<Eigen::Vector2d> out;
    const auto pts = scan.points();
    out.reserve(pts.size());
    for (const auto& p : pts) {
        double x, y, z;
        scan.T_robot_sensor.composePoint(p.x(), p.y(), 0.0, x, y, z);
        const Eigen::Vector2d q(x, y);
        if (!out.empty() && (q - out.back()).norm() < spacing) continue;
        out.push_back(q);
    }
    return out;
}

double angleDiff(double a, double b) { return std::remainder(a - b, 2 * M_PI); }

/// Centroid of the points in each `voxel` x `voxel` cell.
std::vector<Eigen::Vector2d> voxelFilter(const std::vector<Eigen::Vector2d>& pts, double voxel) {
    struct Acc {
        Eigen::Vector2d sum = Eigen::Vector2d::Zero();
        int n = 0;
    };
    std::unordered_map<std::uint64_t, Acc> cells;
    std::vector<std::uint64_t> order;
    for (const auto& p : pts) {
        const auto cx = static_cast<std::int32_t>(std::floor(p.x() / voxel));
        const auto cy = static_cast<std::int32_t>(std::floor(p.y() / voxel));
        const std::uint64_t key =
            (static_cast<std::uint64_t>(static_cast<std::uint32_t>(cx)) << 32) |
            static_cast<std::uint32_t>(cy);
        auto& a = cells[key];
        if (a.n == 0) order.push_back(key);
        a.sum += p;
        ++a.n;
    }
    std::vector<Eigen::Vector2d> out;
    out.reserve(order.size());
    for (auto k : order) out.push_back(cells[k].sum / cells[k].n);
    return out;
}
}  // namespace

struct ScanOdometry2D::Impl {
    ScanOdometry2DParams params;
    struct Keyscan {
        CPose2D T_map_robot;
        std::vector<Eigen::Vector2d> points_map;
    };
    std::deque<Keyscan> keyscans;
    LineMap2D map{{}};
    bool started = false;
    CPose2D pose;            // T_map_robot of the last scan
    CPose2D last_increment;  // robot motion between the last two scans (constant-velocity prior)
    std::optional<CPose2D> last_odom;

    explicit Impl(const ScanOdometry2DParams& p) : params(p) {}

    void addKeyscan(const std::vector<Eigen::Vector2d>& pts_robot) {
        Keyscan k{pose, {}};
        k.points_map.reserve(pts_robot.size());
        for (const auto& p : pts_robot) {
            const auto q = pose.composePoint(mrpt::math::TPoint2D(p.x(), p.y()));
            k.points_map.emplace_back(q.x, q.y);
        }
        keyscans.push_back(std::move(k));
        while (static_cast<int>(keyscans.size()) > params.max_map_keyscans) keyscans.pop_front();
        std::vector<Eigen::Vector2d> all;
        for (const auto& ks : keyscans) {
            if (ks.T_map_robot.distance2DTo(pose.x(), pose.y()) > params.map_radius) continue;
            all.insert(all.end(), ks.points_map.begin(), ks.points_map.end());
        }
        map = LineMap2D(voxelFilter(all, params.map_voxel));
    }
};

ScanOdometry2D::ScanOdometry2D(const ScanOdometry2DParams& params)
    : impl_(std::make_unique<Impl>(params)) {}
ScanOdometry2D::~ScanOdometry2D() = default;

ScanOdometry2DStep ScanOdometry2D::process(const core::ScanFrame& scan,
                                           const std::optional<CPose2D>& T_odom_robot) {
    auto& s = *impl_;
    const auto pts = robotPoints(scan, s.params.point_spacing);
    ScanOdometry2DStep step;

    // Prior: the wheel-odometry increment, else constant velocity.
    CPose2D increment = s.last_increment;
    if (T_odom_robot && s.last_odom) increment = *T_odom_robot - *s.last_odom;
    if (T_odom_robot) s.last_odom = T_odom_robot;

    if (!s.started) {
        s.started = true;
        s.pose = CPose2D();
        if (!pts.empty()) s.addKeyscan(pts);
        step.T_map_robot = s.pose;
        step.keyscan = !pts.empty();
        return step;
    }

    const CPose2D prior = s.pose + increment;
    CPose2D estimate = prior;
    if (pts.size() >= 10 && s.map.size() >= 10) {
        // The prior's sigma is given in the robot frame; rotate it into the map frame.
        const double scale = T_odom_robot ? 1.0 : s.params.no_odometry_prior_scale;
        const double sxy = s.params.prior_sigma_xy * scale, syaw = s.params.prior_sigma_yaw * scale;
        Icp2DSettings settings;
        settings.max_iterations = s.params.icp_max_iterations;
        settings.max_distance_start = s.params.icp_max_distance_start;
        settings.max_distance_end = s.params.icp_max_distance_end;
        settings.huber = s.params.icp_huber;
        settings.prior_information.diagonal() << 1 / (sxy * sxy), 1 / (sxy * sxy),
            1 / (syaw * syaw);
        const auto r = alignPointToLine(s.map, pts, prior, settings);
        step.goodness = r.inlier_fraction;
        step.iterations = r.iterations;
        const bool plausible = r.pose.distanceTo(prior) <= s.params.max_correction &&
                               std::abs(angleDiff(r.pose.phi(), prior.phi())) <= 0.35;
        if (r.inlier_fraction >= s.params.min_inlier_fraction && plausible) {
            estimate = r.pose;
            step.icp_used = true;
        }
    }
    s.last_increment = estimate - s.pose;
    s.pose = estimate;
    step.T_map_robot = estimate;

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

std::vector<Eigen::Vector2d> ScanOdometry2D::mapPoints() const {
    std::vector<Eigen::Vector2d> out;
    for (const auto& k : impl_->keyscans)
        out.insert(out.end(), k.points_map.begin(), k.points_map.end());
    return out;
}

}  // namespace coopmap::localmap
