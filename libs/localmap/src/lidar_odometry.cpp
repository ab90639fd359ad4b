// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/lidar_odometry.h"

#include <mrpt/math/CMatrixFixed.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <array>
#include <cmath>

#include "kdtree_impl.h"

namespace coopmap::localmap {
namespace {
using detail::PointIndex;
constexpr std::size_t kNeighbours = 5;
constexpr double kHuber = 0.1;              // [m] residuals above are down-weighted
constexpr double kPlaneMaxDeviation = 0.1;  // [m] a plane block's points must lie this close
constexpr double kPlaneSpread = 5.0;        // 2nd eigenvalue over the 1st of a plane block
constexpr double kLineRatio = 3.0;  // line if the main eigenvalue is this many times the next
constexpr int kMinMatches = 10;     // fewer: the step keeps the prior

struct Plane {
    Eigen::Vector3d n;
    double d;
};
struct Line {
    Eigen::Vector3d a, u;
};

/// The k nearest neighbours of q (all within max_d2), their centroid and scatter
/// eigen-decomposition.
struct Neighbourhood {
    std::array<std::uint32_t, kNeighbours> id{};
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
};
std::optional<Neighbourhood> neighbourhood(const PointIndex& idx,
                                           const Eigen::Vector3f& q,
                                           double max_d2) {
    Neighbourhood nb;
    std::array<float, kNeighbours> d2{};
    if (idx.knn(q, kNeighbours, nb.id.data(), d2.data()) < kNeighbours || d2.back() > max_d2)
        return std::nullopt;
    for (auto i : nb.id) nb.centroid += idx[i].cast<double>();
    nb.centroid /= kNeighbours;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (auto i : nb.id) {
        const Eigen::Vector3d e = idx[i].cast<double>() - nb.centroid;
        cov += e * e.transpose();
    }
    nb.es.computeDirect(cov);
    return nb;
}

/// A plane through the k nearest neighbours of q, if they are planar.
std::optional<Plane> planeNear(const PointIndex& idx, const Eigen::Vector3f& q, double max_d2) {
    const auto nb = neighbourhood(idx, q, max_d2);
    if (!nb) return std::nullopt;
    const auto& es = nb->es;
    // Points on one ring arc are nearly collinear: their "normal" is arbitrary. Demand a 2D spread.
    if (es.eigenvalues()(1) < kPlaneSpread * es.eigenvalues()(0)) return std::nullopt;
    const Eigen::Vector3d n = es.eigenvectors().col(0);
    const double d = -n.dot(nb->centroid);
    for (auto i : nb->id)
        if (std::abs(n.dot(idx[i].cast<double>()) + d) > kPlaneMaxDeviation) return std::nullopt;
    return Plane{n, d};
}

/// A line through the k nearest neighbours of q, if they are collinear.
std::optional<Line> lineNear(const PointIndex& idx, const Eigen::Vector3f& q, double max_d2) {
    const auto nb = neighbourhood(idx, q, max_d2);
    if (!nb) return std::nullopt;
    if (nb->es.eigenvalues()(2) < kLineRatio * nb->es.eigenvalues()(1)) return std::nullopt;
    return Line{nb->centroid, nb->es.eigenvectors().col(2)};
}

double huberWeight(double r) { return std::abs(r) < kHuber ? 1.0 : kHuber / std::abs(r); }

/// x = [tx, ty, tz, roll, pitch, yaw]; R = Rz(yaw) Ry(pitch) Rx(roll) (MRPT's CPose3D).
struct Euler {
    Eigen::Matrix3d R, dR[3];  // dR/droll, dR/dpitch, dR/dyaw
    Eigen::Vector3d t;
    explicit Euler(const Eigen::Matrix<double, 6, 1>& x) : t(x.head<3>()) {
        const double cr = std::cos(x(3)), sr = std::sin(x(3));
        const double cp = std::cos(x(4)), sp = std::sin(x(4));
        const double cy = std::cos(x(5)), sy = std::sin(x(5));
        Eigen::Matrix3d Rx, Ry, Rz, dRx, dRy, dRz;
        Rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
        Ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
        Rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
        dRx << 0, 0, 0, 0, -sr, -cr, 0, cr, -sr;
        dRy << -sp, 0, cp, 0, 0, 0, -cp, 0, -sp;
        dRz << -sy, -cy, 0, cy, -sy, 0, 0, 0, 0;
        R = Rz * Ry * Rx;
        dR[0] = Rz * Ry * dRx;
        dR[1] = Rz * dRy * Rx;
        dR[2] = dRz * Ry * Rx;
    }
    /// dq/dx (3x6) at the point p.
    [[nodiscard]] Eigen::Matrix<double, 3, 6> jacobian(const Eigen::Vector3d& p) const {
        Eigen::Matrix<double, 3, 6> J;
        J.leftCols<3>().setIdentity();
        for (int k = 0; k < 3; ++k) J.col(3 + k) = dR[k] * p;
        return J;
    }
};

Eigen::Matrix<double, 6, 1> toVector(const mrpt::poses::CPose3D& T) {
    Eigen::Matrix<double, 6, 1> x;
    x << T.x(), T.y(), T.z(), T.roll(), T.pitch(), T.yaw();
    return x;
}
mrpt::poses::CPose3D fromVector(const Eigen::Matrix<double, 6, 1>& x) {
    return mrpt::poses::CPose3D(x(0), x(1), x(2), x(5), x(4), x(3));
}

/// One LM step over three of the six parameters; returns the matches used in the last iteration.
template <class Residuals>
int lmSolve(Eigen::Matrix<double, 6, 1>& x,
            const std::array<int, 3>& active,
            int iterations,
            const Eigen::Matrix<double, 6, 1>& prior_weight,
            Residuals&& residuals) {
    const Eigen::Matrix<double, 6, 1> x0 = x;
    int matches = 0;
    double lambda = 1e-3;
    for (int it = 0; it < iterations; ++it) {
        Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
        Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
        const Euler e(x);
        matches = residuals(e, H, g);
        if (matches < kMinMatches) return matches;
        H.diagonal() += prior_weight;
        g += prior_weight.cwiseProduct(x - x0);
        Eigen::Matrix3d A;
        Eigen::Vector3d b;
        for (int i = 0; i < 3; ++i) {
            b(i) = g(active[static_cast<std::size_t>(i)]);
            for (int j = 0; j < 3; ++j)
                A(i, j) =
                    H(active[static_cast<std::size_t>(i)], active[static_cast<std::size_t>(j)]);
        }
        // Damping (LM) plus a tiny ridge: a direction the features do not constrain stays put.
        A.diagonal() += lambda * A.diagonal() + Eigen::Vector3d::Constant(1e-6 * (A.trace() + 1));
        const Eigen::Vector3d dx = A.ldlt().solve(-b);
        for (int i = 0; i < 3; ++i) x(active[static_cast<std::size_t>(i)]) += dx(i);
        if (dx.head<3>().norm() < 1e-5) break;
    }
    return matches;
}
}  // namespace

MotionEstimate estimateMotion(const FrameFeatures& prev,
                              const FrameFeatures& cur,
                              const mrpt::poses::CPose3D& prior,
                              const OdometryParams& params,
                              bool imu_prior) {
    MotionEstimate out;
    Eigen::Matrix<double, 6, 1> x = toVector(prior);
    // Prior weights relative to unit-weight residuals of sigma measurement_sigma.
    const double s = params.measurement_sigma;
    const double s_rot = imu_prior ? params.prior_sigma_rotation_imu : params.prior_sigma_rotation;
    Eigen::Matrix<double, 6, 1> w;
    w.head<3>().setConstant(std::pow(s / params.prior_sigma_translation, 2));
    w.tail<3>().setConstant(std::pow(s / s_rot, 2));
    const double max_d2 = params.max_correspondence * params.max_correspondence;
    if (!prev.planar_ground.empty() && !cur.flat_ground.empty()) {
        const PointIndex ground(prev.planar_ground.points);
        const auto x0 = x;
        out.plane_matches =
            lmSolve(x, {2, 3, 4}, params.lm_iterations, w, [&](const Euler& e, auto& H, auto& g) {
                int m = 0;
                for (const auto& pf : cur.flat_ground.points) {
                    const Eigen::Vector3d p = pf.cast<double>();
                    const Eigen::Vector3d q = e.R * p + e.t;
                    const auto pl = planeNear(ground, q.cast<float>(), max_d2);
                    if (!pl) continue;
                    const double r = pl->n.dot(q) + pl->d;
                    const Eigen::Matrix<double, 1, 6> J = pl->n.transpose() * e.jacobian(p);
                    const double w = huberWeight(r);
                    H += w * J.transpose() * J;
                    g += w * J.transpose() * r;
                    ++m;
                }
                return m;
            });
        if (out.plane_matches < kMinMatches) x = x0;
    }
    if (!prev.edges.empty() && !cur.sharp_edges.empty()) {
        const PointIndex edges(prev.edges.points);
        const auto x0 = x;
        out.edge_matches =
            lmSolve(x, {0, 1, 5}, params.lm_iterations, w, [&](const Euler& e, auto& H, auto& g) {
                int m = 0;
                for (const auto& pf : cur.sharp_edges.points) {
                    const Eigen::Vector3d p = pf.cast<double>();
                    const Eigen::Vector3d q = e.R * p + e.t;
                    const auto ln = lineNear(edges, q.cast<float>(), max_d2);
                    if (!ln) continue;
                    const Eigen::Matrix3d P =
                        Eigen::Matrix3d::Identity() - ln->u * ln->u.transpose();
                    const Eigen::Vector3d r = P * (q - ln->a);
                    const Eigen::Matrix<double, 3, 6> J = P * e.jacobian(p);
                    const double w = huberWeight(r.norm());
                    H += w * J.transpose() * J;
                    g += w * J.transpose() * r;
                    ++m;
                }
                return m;
            });
        if (out.edge_matches < kMinMatches) x = x0;
    }
    out.T_prev_cur = fromVector(x);
    return out;
}

namespace {
std::uint64_t voxelKey(const Eigen::Vector3f& p, float inv) {
    const auto q = [inv](float v) {
        return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv)) +
                                          (1 << 20)) &
               0x1FFFFF;
    };
    return (q(p.x()) << 42) | (q(p.y()) << 21) | q(p.z());
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
    Eigen::Matrix3d S;
    S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return S;
}
}  // namespace

FeatureMap::FeatureMap(const MappingParams& params) : params_(params) {}
FeatureMap::~FeatureMap() = default;
FeatureMap::FeatureMap(FeatureMap&&) noexcept = default;
FeatureMap& FeatureMap::operator=(FeatureMap&&) noexcept = default;

void FeatureMap::insert(const FrameFeatures& f, const mrpt::poses::CPose3D& T) {
    const Eigen::Matrix3f R = T.getRotationMatrix().asEigen().cast<float>();
    const Eigen::Vector3f t(
        static_cast<float>(T.x()), static_cast<float>(T.y()), static_cast<float>(T.z()));
    const auto add = [&](const FeatureCloud& c, auto& voxels, double voxel) {
        const auto inv = static_cast<float>(1.0 / voxel);
        for (const auto& p : c.points) {
            const Eigen::Vector3f q = R * p + t;
            auto& v = voxels[voxelKey(q, inv)];
            if (v.n >= 20) continue;  // enough samples: later ones would only add drift
            v.sum += q;
            ++v.n;
        }
    };
    add(f.planar, planar_, params_.map_voxel);
    add(f.edges, edges_, params_.map_edge_voxel);
    dirty_ = true;
}

void FeatureMap::rebuild(const Eigen::Vector3f& center) {
    const auto r2 = static_cast<float>(params_.map_radius * params_.map_radius);
    const auto collect = [&](const auto& voxels) {
        std::vector<Eigen::Vector3f> pts;
        pts.reserve(voxels.size());
        for (const auto& [k, v] : voxels) {
            const Eigen::Vector3f p = v.sum / static_cast<float>(v.n);
            if ((p - center).squaredNorm() <= r2) pts.push_back(p);
        }
        return pts;
    };
    planar_index_ = std::make_unique<PointIndex>(collect(planar_));
    edge_index_ = std::make_unique<PointIndex>(collect(edges_));
    built_at_ = center;
    dirty_ = false;
}

MapMatch FeatureMap::refine(const FrameFeatures& f,
                            const mrpt::poses::CPose3D& prior,
                            const OdometryParams& odometry) {
    MapMatch out;
    out.T_map_sensor = prior;
    const Eigen::Vector3f c(static_cast<float>(prior.x()),
                            static_cast<float>(prior.y()),
                            static_cast<float>(prior.z()));
    if (dirty_ || (c - built_at_).norm() > 0.2 * params_.map_radius) rebuild(c);
    if (!planar_index_ || planar_index_->size() < kNeighbours) return out;

    Eigen::Matrix3d R = prior.getRotationMatrix().asEigen();
    Eigen::Vector3d t(prior.x(), prior.y(), prior.z());
    const Eigen::Matrix3d R0 = R;
    const Eigen::Vector3d t0 = t;
    const double w_t =
        std::pow(odometry.measurement_sigma / params_.map_prior_sigma_translation, 2);
    const double w_r = std::pow(odometry.measurement_sigma / params_.map_prior_sigma_rotation, 2);
    const double max_d2 = odometry.max_correspondence * odometry.max_correspondence;
    for (int it = 0; it < params_.map_iterations; ++it) {
        Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
        Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
        int planes = 0, edges = 0;
        // Left perturbation T <- Exp(delta) T: dq/d(rho, phi) = [I, -[q]x].
        const auto accumulate = [&](const Eigen::Matrix<double, Eigen::Dynamic, 6>& J,
                                    const Eigen::VectorXd& r) {
            const double w = huberWeight(r.norm());
            H += w * J.transpose() * J;
            g += w * J.transpose() * r;
        };
        for (const auto& pf : f.planar.points) {
            const Eigen::Vector3d q = R * pf.cast<double>() + t;
            const auto pl = planeNear(*planar_index_, q.cast<float>(), max_d2);
            if (!pl) continue;
            Eigen::Matrix<double, 1, 6> J;
            J.leftCols<3>() = pl->n.transpose();
            J.rightCols<3>() = -pl->n.transpose() * skew(q);
            Eigen::VectorXd r(1);
            r(0) = pl->n.dot(q) + pl->d;
            accumulate(J, r);
            ++planes;
        }
        if (edge_index_ && edge_index_->size() >= kNeighbours) {
            for (const auto& pf : f.edges.points) {
                const Eigen::Vector3d q = R * pf.cast<double>() + t;
                const auto ln = lineNear(*edge_index_, q.cast<float>(), max_d2);
                if (!ln) continue;
                const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - ln->u * ln->u.transpose();
                Eigen::Matrix<double, 3, 6> J;
                J.leftCols<3>() = P;
                J.rightCols<3>() = -P * skew(q);
                accumulate(J, P * (q - ln->a));
                ++edges;
            }
        }
        out.plane_matches = planes;
        out.edge_matches = edges;
        out.iterations = it + 1;
        if (planes + edges < 3 * kMinMatches) return out;  // keeps the prior
        // soft prior: e = [t - t0, log(R R0^T)], de/d(delta) ~ I
        const Eigen::AngleAxisd e_rot(R * R0.transpose());
        H.diagonal().head<3>().array() += w_t;
        H.diagonal().tail<3>().array() += w_r;
        g.head<3>() += w_t * (t - t0);
        g.tail<3>() += w_r * e_rot.angle() * e_rot.axis();
        H.diagonal() += Eigen::Matrix<double, 6, 1>::Constant(1e-6 * (H.trace() + 1));
        const Eigen::Matrix<double, 6, 1> d = H.ldlt().solve(-g);
        const Eigen::Vector3d phi = d.tail<3>();
        const Eigen::Matrix3d dR =
            phi.norm() > 1e-12 ? Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix()
                               : Eigen::Matrix3d::Identity();
        R = dR * R;
        t = dR * t + d.head<3>();
        if (d.head<3>().norm() < 1e-4 && phi.norm() < 1e-5) break;
    }
    // re-orthonormalise before handing the rotation to MRPT
    const Eigen::Quaterniond qn(R);
    mrpt::math::CMatrixDouble44 M;
    M.asEigen().setIdentity();
    M.asEigen().topLeftCorner<3, 3>() = qn.normalized().toRotationMatrix();
    M.asEigen().topRightCorner<3, 1>() = t;
    out.T_map_sensor = mrpt::poses::CPose3D(M);
    out.ok = true;
    return out;
}

}  // namespace coopmap::localmap
