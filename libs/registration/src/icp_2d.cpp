// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/registration/icp_2d.h"

#include <mrpt/maps/CSimplePointsMap.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

namespace coopmap::registration {
using mrpt::poses::CPose2D;

struct LineMap2D::Tree {
    mrpt::maps::CSimplePointsMap map;
};

LineMap2D::LineMap2D(std::vector<Eigen::Vector2d> points, int neighbours)
    : points_(std::move(points)), tree_(std::make_unique<Tree>()) {
    tree_->map.reserve(points_.size());
    for (const auto& p : points_)
        tree_->map.insertPointFast(static_cast<float>(p.x()), static_cast<float>(p.y()), 0.f);
    tree_->map.mark_as_modified();
    normals_.resize(points_.size(), Eigen::Vector2d(1, 0));
    weights_.resize(points_.size(), 0.0);
    if (points_.size() < 3) return;
    const auto k = static_cast<std::size_t>(std::min<std::size_t>(neighbours, points_.size()));
    std::vector<std::size_t> idx;
    std::vector<float> d2;
    for (std::size_t i = 0; i < points_.size(); ++i) {
        tree_->map.kdTreeNClosestPoint2DIdx(
            static_cast<float>(points_[i].x()), static_cast<float>(points_[i].y()), k, idx, d2);
        Eigen::Vector2d mean = Eigen::Vector2d::Zero();
        for (auto j : idx) mean += points_[j];
        mean /= static_cast<double>(idx.size());
        Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
        for (auto j : idx) cov += (points_[j] - mean) * (points_[j] - mean).transpose();
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
        normals_[i] = es.eigenvectors().col(0);  // smallest eigenvalue: across the line
        const double l0 = es.eigenvalues()(0), l1 = es.eigenvalues()(1);
        // Line-like neighbourhoods (l0 << l1) get weight ~1, isotropic ones ~0.
        weights_[i] = l1 > 0 ? std::clamp(1.0 - 10.0 * l0 / l1, 0.0, 1.0) : 0.0;
    }
}

LineMap2D::~LineMap2D() = default;
LineMap2D::LineMap2D(LineMap2D&&) noexcept = default;
LineMap2D& LineMap2D::operator=(LineMap2D&&) noexcept = default;

std::optional<std::pair<std::size_t, double>> LineMap2D::nearest(const Eigen::Vector2d& q) const {
    if (points_.empty()) return std::nullopt;
    float d2 = 0;
    const auto i =
        tree_->map.kdTreeClosestPoint2D(static_cast<float>(q.x()), static_cast<float>(q.y()), d2);
    return std::pair{i, static_cast<double>(d2)};
}

struct Icp2DSolver {
    /// Projection that removes the data's pull along weakly constrained translation directions
    /// (eigenvectors of C with eigenvalue below `min_points`); the heading is always kept. The
    /// Jacobian rows are (n, n . dq): the projection acts on the first two (translation)
    /// coordinates of the gradient and Hessian.
    static Eigen::Matrix3d remapping(const Eigen::Matrix2d& C, double min_points, Icp2DResult& r) {
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
        Eigen::Matrix2d P2 = Eigen::Matrix2d::Zero();
        r.degenerate = false;
        for (int k = 0; k < 2; ++k) {
            if (es.eigenvalues()(k) >= min_points) {
                P2 += es.eigenvectors().col(k) * es.eigenvectors().col(k).transpose();
            } else {
                r.degenerate = true;
            }
        }
        Eigen::Matrix3d P = Eigen::Matrix3d::Identity();
        P.topLeftCorner<2, 2>() = P2;
        return P;
    }

    static Icp2DResult solve(const LineMap2D& map,
                             std::span<const Eigen::Vector2d> scan,
                             const CPose2D& initial,
                             const Icp2DSettings& s) {
        Icp2DResult r;
        Eigen::Vector3d x(initial.x(), initial.y(), initial.phi());
        const Eigen::Vector3d x0 = x;
        if (map.size() < 3 || scan.empty()) {
            r.pose = initial;
            return r;
        }
        const double inv_var = 1.0 / (s.point_sigma * s.point_sigma);
        double best_cost = std::numeric_limits<double>::infinity();
        Eigen::Vector3d best_x = x;
        int stall = 0;
        for (int it = 0; it < s.max_iterations; ++it) {
            // Gate shrinks geometrically from start to end over the first iterations.
            const double f = std::min(1.0, it / 5.0);
            const double gate =
                s.max_distance_start * std::pow(s.max_distance_end / s.max_distance_start, f);
            const double c = std::cos(x.z()), sn = std::sin(x.z());
            Eigen::Matrix3d H = Eigen::Matrix3d::Zero();  // data part
            Eigen::Vector3d dx = x - x0;
            dx.z() = std::remainder(dx.z(), 2 * M_PI);
            Eigen::Vector3d g = Eigen::Vector3d::Zero();
            Eigen::Matrix2d C = Eigen::Matrix2d::Zero();  // translational constraint, unitless
            int used = 0;
            double cost = dx.dot(s.prior_information * dx);
            for (const auto& p : scan) {
                const Eigen::Vector2d q(c * p.x() - sn * p.y() + x.x(),
                                        sn * p.x() + c * p.y() + x.y());
                const auto nn = map.nearest(q);
                if (!nn || nn->second > gate * gate) continue;
                const auto j = nn->first;
                const double w_line = map.weights_[j];
                if (w_line <= 0) continue;
                const Eigen::Vector2d& n = map.normals_[j];
                const double e = n.dot(q - map.points_[j]);
                const double ae = std::abs(e);
                const double w = w_line * (ae <= s.huber ? 1.0 : s.huber / ae) * inv_var;
                // d q / d phi = (-sin*px - cos*py, cos*px - sin*py)
                const Eigen::Vector2d dq(-sn * p.x() - c * p.y(), c * p.x() - sn * p.y());
                const Eigen::Vector3d J(n.x(), n.y(), n.dot(dq));
                H += w * J * J.transpose();
                g += w * J * e;
                C += w_line * n * n.transpose();
                cost += w * e * e;
                ++used;
            }
            if (used < 3) break;
            if (s.degenerate_min_points > 0) {
                const auto P = remapping(C, s.degenerate_min_points, r);
                H = P * H * P.transpose();
                g = P * g;
            }
            H += s.prior_information;
            g += s.prior_information * dx;
            const Eigen::Vector3d step = -H.ldlt().solve(g);
            if (!step.allFinite()) break;
            x += step;
            r.iterations = it + 1;
            // Converged once the gate is final and either the step is negligible or the cost has
            // stopped improving (a correspondence flipping back and forth makes a 2-cycle).
            const bool tiny_step = step.head<2>().norm() < 1e-5 && std::abs(step.z()) < 1e-6;
            if (f >= 1.0) {
                if (cost < best_cost * (1 - 1e-9)) {
                    best_cost = cost;
                    best_x = x - step;  // the cost was evaluated before this step
                    stall = 0;
                } else if (++stall >= 2) {
                    x = best_x;
                    r.converged = true;
                    break;
                }
                if (tiny_step) {
                    r.converged = true;
                    break;
                }
            }
        }
        // Final statistics at the end gate.
        const double c = std::cos(x.z()), sn = std::sin(x.z());
        int inliers = 0;
        double sum2 = 0;
        Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
        Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
        for (const auto& p : scan) {
            const Eigen::Vector2d q(c * p.x() - sn * p.y() + x.x(), sn * p.x() + c * p.y() + x.y());
            const auto nn = map.nearest(q);
            if (!nn || nn->second > s.max_distance_end * s.max_distance_end) continue;
            const auto j = nn->first;
            const Eigen::Vector2d& n = map.normals_[j];
            const double e = n.dot(q - map.points_[j]);
            sum2 += e * e;
            ++inliers;
            const Eigen::Vector2d dq(-sn * p.x() - c * p.y(), c * p.x() - sn * p.y());
            const Eigen::Vector3d J(n.x(), n.y(), n.dot(dq));
            H += map.weights_[j] * J * J.transpose();
            C += map.weights_[j] * n * n.transpose();
        }
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
        r.min_constraint = es.eigenvalues()(0);
        r.weak_direction = es.eigenvectors().col(0);
        r.inlier_fraction = static_cast<double>(inliers) / static_cast<double>(scan.size());
        r.rms = inliers ? std::sqrt(sum2 / inliers) : 0.0;
        // Gauss-Newton covariance of the pose from the final correspondences: sigma^2 H^-1, with
        // sigma the residual RMS (floored at 1 mm so that a perfect fit stays invertible).
        if (inliers >= 3) {
            const double sigma2 = std::max(r.rms * r.rms, 1e-6);
            const Eigen::FullPivLU<Eigen::Matrix3d> lu(H);
            r.covariance = lu.isInvertible() ? Eigen::Matrix3d(sigma2 * lu.inverse())
                                             : Eigen::Matrix3d(Eigen::Matrix3d::Identity() * 1e6);
        }
        r.pose = CPose2D(x.x(), x.y(), x.z());
        r.pose.normalizePhi();
        return r;
    }
};

Icp2DResult alignPointToLine(const LineMap2D& map,
                             std::span<const Eigen::Vector2d> scan,
                             const CPose2D& initial,
                             const Icp2DSettings& settings) {
    return Icp2DSolver::solve(map, scan, initial, settings);
}

AlignmentScore scoreAlignment(const LineMap2D& map,
                              std::span<const Eigen::Vector2d> scan,
                              const CPose2D& T_map_scan,
                              double max_distance) {
    AlignmentScore r;
    if (scan.empty() || map.size() == 0) return r;
    const double c = std::cos(T_map_scan.phi()), sn = std::sin(T_map_scan.phi());
    double sum = 0;
    for (const auto& p : scan) {
        const Eigen::Vector2d q(c * p.x() - sn * p.y() + T_map_scan.x(),
                                sn * p.x() + c * p.y() + T_map_scan.y());
        const auto nn = map.nearest(q);
        if (!nn || nn->second > max_distance * max_distance) continue;
        sum += nn->second;
        ++r.matched;
    }
    r.matched_fraction = static_cast<double>(r.matched) / static_cast<double>(scan.size());
    r.mean_squared = r.matched ? sum / static_cast<double>(r.matched) : 0.0;
    return r;
}

ScanMatchScore scoreScanMatch(const LineMap2D& map,
                              std::span<const Eigen::Vector2d> scan,
                              const CPose2D& T_map_robot,
                              const Eigen::Vector2d& sensor_robot,
                              double tight_gate,
                              double near,
                              double free_margin,
                              double bin) {
    ScanMatchScore r;
    if (scan.empty() || map.size() == 0 || bin <= 0) return r;
    const double c = std::cos(T_map_robot.phi()), sn = std::sin(T_map_robot.phi());
    const auto& normals = map.normals();
    const auto& mpts = map.points();
    // Tight matches, and the scan's nearest return per bearing bin around the sensor.
    const auto bins = static_cast<std::size_t>(std::ceil(2 * M_PI / bin));
    std::vector<double> ranges(bins, std::numeric_limits<double>::infinity());
    double far = 0;
    std::size_t tight = 0;
    const auto binOf = [&](const Eigen::Vector2d& d) {
        const double a = std::atan2(d.y(), d.x()) + M_PI;  // [0, 2 pi]
        return std::min(bins - 1, static_cast<std::size_t>(a / bin));
    };
    for (const auto& p : scan) {
        const Eigen::Vector2d q(c * p.x() - sn * p.y() + T_map_robot.x(),
                                sn * p.x() + c * p.y() + T_map_robot.y());
        if (const auto nn = map.nearest(q); nn && nn->second <= near * near) {
            if (std::abs(normals[nn->first].dot(q - mpts[nn->first])) <= tight_gate) ++tight;
        }
        const Eigen::Vector2d d = p - sensor_robot;
        const double rr = d.norm();
        if (rr < 1e-6) continue;
        auto& slot = ranges[binOf(d)];
        slot = std::min(slot, rr);
        far = std::max(far, rr);
    }
    r.tight_fraction = static_cast<double>(tight) / static_cast<double>(scan.size());
    // Map points in the robot frame: inside the free space of their bin?
    for (const auto& m : mpts) {
        const double dx = m.x() - T_map_robot.x(), dy = m.y() - T_map_robot.y();
        const Eigen::Vector2d d =
            Eigen::Vector2d(c * dx + sn * dy, -sn * dx + c * dy) - sensor_robot;
        const double rm = d.norm();
        if (rm > far || rm < 1e-6) continue;
        const double rb = ranges[binOf(d)];
        if (!std::isfinite(rb)) continue;
        ++r.in_view;
        if (rm < rb - free_margin) ++r.violations;
    }
    r.see_through =
        r.in_view ? static_cast<double>(r.violations) / static_cast<double>(r.in_view) : 0.0;
    return r;
}

TwoWayScore twoWayScore(const LineMap2D& map_a,
                        const LineMap2D& map_b,
                        const mrpt::poses::CPose2D& T_a_b,
                        double gate) {
    const auto ab = scoreAlignment(map_a, map_b.points(), T_a_b, gate);
    const auto ba = scoreAlignment(map_b, map_a.points(), -T_a_b, gate);
    const double n_ab = static_cast<double>(map_b.size()), n_ba = static_cast<double>(map_a.size());
    const double unmatched =
        (n_ab - static_cast<double>(ab.matched)) + (n_ba - static_cast<double>(ba.matched));
    const double score =
        (ab.mean_squared * static_cast<double>(ab.matched) +
         ba.mean_squared * static_cast<double>(ba.matched) + unmatched * gate * gate) /
        std::max(1.0, n_ab + n_ba);
    return {score, std::min(ab.matched_fraction, ba.matched_fraction)};
}

}  // namespace coopmap::registration
