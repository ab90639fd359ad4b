// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/merge/overlap_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace coopmap::merge {
using mrpt::poses::CPose2D;

namespace {

struct Anchor {
    Eigen::Vector2d p;  ///< in B's map
    Eigen::Vector2d q;  ///< where the pair's own transform puts it in A's map
    double w;
    std::size_t pair;
};

Eigen::Vector2d apply(const CPose2D& T, const Eigen::Vector2d& x) {
    const auto p = T.composePoint(mrpt::math::TPoint2D(x.x(), x.y()));
    return {p.x, p.y};
}

CPose2D procrustes(const std::vector<Anchor>& v, const std::vector<bool>& use) {
    double sw = 0;
    Eigen::Vector2d pm = Eigen::Vector2d::Zero(), qm = Eigen::Vector2d::Zero();
    for (const auto& a : v) {
        if (!use[a.pair]) continue;
        sw += a.w;
        pm += a.w * a.p;
        qm += a.w * a.q;
    }
    pm /= sw;
    qm /= sw;
    double s_cos = 0, s_sin = 0;
    for (const auto& a : v) {
        if (!use[a.pair]) continue;
        const Eigen::Vector2d p = a.p - pm, q = a.q - qm;
        s_cos += a.w * p.dot(q);
        s_sin += a.w * (p.x() * q.y() - p.y() * q.x());
    }
    const double phi = std::atan2(s_sin, s_cos);
    const Eigen::Vector2d t = qm - Eigen::Rotation2Dd(phi) * pm;
    return CPose2D(t.x(), t.y(), phi);
}

}  // namespace

OverlapFit fitOverlap(std::span<const CPose2D> T_k,
                      std::span<const CPose2D> at_b,
                      std::span<const double> weights,
                      double arm,
                      double outlier_factor,
                      double min_outlier) {
    const std::size_t n = T_k.size();
    if (n == 0 || at_b.size() != n || weights.size() != n)
        throw std::invalid_argument("fitOverlap: need as many sensor poses and weights as pairs");
    double sum = 0;
    for (const double w : weights) {
        if (!(w >= 0)) throw std::invalid_argument("fitOverlap: weights must be >= 0");
        sum += w;
    }
    if (!(sum > 0)) throw std::invalid_argument("fitOverlap: the weights sum to zero");

    std::vector<Anchor> anchors;
    const std::array<Eigen::Vector2d, 5> local{Eigen::Vector2d(0, 0),
                                               Eigen::Vector2d(arm, 0),
                                               Eigen::Vector2d(-arm, 0),
                                               Eigen::Vector2d(0, arm),
                                               Eigen::Vector2d(0, -arm)};
    for (std::size_t k = 0; k < n; ++k)
        for (const auto& l : local) {
            const Eigen::Vector2d p = apply(at_b[k], l);
            anchors.push_back({p, apply(T_k[k], p), weights[k] / sum * static_cast<double>(n), k});
        }

    OverlapFit out;
    out.inlier.assign(n, true);
    const auto residuals = [&](const CPose2D& T) {
        std::vector<double> r(n, 0.0);
        for (const auto& a : anchors) r[a.pair] += (apply(T, a.p) - a.q).squaredNorm();
        for (auto& x : r) x = std::sqrt(x / static_cast<double>(local.size()));
        return r;
    };
    out.T_mapa_mapb = procrustes(anchors, out.inlier);
    if (n >= 3) {
        auto r = residuals(out.T_mapa_mapb);
        auto sorted = r;
        std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(n / 2), sorted.end());
        const double limit = std::max(outlier_factor * sorted[n / 2], min_outlier);
        bool any = false;
        for (std::size_t k = 0; k < n; ++k)
            if (r[k] > limit) {
                out.inlier[k] = false;
                any = true;
            }
        if (any) out.T_mapa_mapb = procrustes(anchors, out.inlier);
    }

    // Gauss-Newton covariance: residual x' = R p + t - q, Jacobian [I, dR/dphi p], one
    // measurement per pair (its anchors are not independent of each other).
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    double se = 0, sw = 0;
    const double c = std::cos(out.T_mapa_mapb.phi()), s = std::sin(out.T_mapa_mapb.phi());
    for (const auto& a : anchors) {
        if (!out.inlier[a.pair]) continue;
        Eigen::Matrix<double, 2, 3> J;
        J << 1, 0, -s * a.p.x() - c * a.p.y(), 0, 1, c * a.p.x() - s * a.p.y();
        H += a.w * J.transpose() * J;
        se += a.w * (apply(out.T_mapa_mapb, a.p) - a.q).squaredNorm();
        sw += a.w;
    }
    for (std::size_t k = 0; k < n; ++k) out.inliers += out.inlier[k];
    out.rms = std::sqrt(se / sw);  // per anchor (the weights average to 1)
    const double dof = std::max(1.0, 2.0 * static_cast<double>(out.inliers * local.size()) - 3.0);
    const double sigma2 = std::max(se / dof, 1e-8);
    out.covariance = sigma2 * H.inverse() * static_cast<double>(local.size());
    return out;
}

}  // namespace coopmap::merge
