// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/lidar_odometry.h"

#include <mrpt/math/CMatrixFixed.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include "kdtree_impl.h"
#include "voxel_key.h"

namespace coopmap::localmap {
namespace {
using detail::PointIndex;
constexpr std::size_t kNeighbours = 5;
constexpr double kHuber = 0.1;              // [m] residuals above are down-weighted
constexpr double kPlaneMaxDeviation = 0.1;  // [m] a plane block's points must lie this close
constexpr double kPlaneSpread = 5.0;        // 2nd eigenvalue over the 1st of a plane block
constexpr double kPlaneMinSpread = 0.05;  // [m] least spread (std) across a plane block's 2nd axis
constexpr double kLineRatio = 3.0;        // line if the main eigenvalue is this many times the next
constexpr int kMinMatches = 10;           // fewer: the step keeps the prior
constexpr double kGroundThin = 0.1;       // [m] ground points kept along a ring for plane blocks
// Scan-to-map: correspondences are searched again after the pose moved this much.
constexpr double kReassociateTranslation = 0.02;             // [m]
constexpr double kReassociateRotation = 0.1 * M_PI / 180.0;  // [rad]
// Scan-to-map: the base kd-trees are rebuilt once the recent ones hold this share of them.
constexpr double kRecentShare = 0.15;

using detail::voxelKey;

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
    std::array<Eigen::Vector3f, kNeighbours> pts;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
};
std::size_t knnPoints(const FeatureMap::Layer& layer,
                      const Eigen::Vector3f& q,
                      Eigen::Vector3f* pts,
                      float* d2);
/// Ground points of one turn by ring, sorted by azimuth and thinned along each ring to about one
/// per kGroundThin of arc. Plane blocks on the ground take 3 points of the query's ring and 2 of
/// the nearer adjacent ring (LOAM's rule): the nearest points of a dense turn all lie on one ring
/// arc, where range noise along the beams makes a "plane" tilted by the beam elevation, and the
/// sensor's motion then reads as pitch (0.1 deg a frame at 1.3 m/s, measured on the simulator).
/// Neighbours are chosen by azimuth, not by distance: range noise moves a ground point along its
/// beam (out and down, or in and up), so the points nearest to a query inside a ring are those
/// whose noise pulled them in and up, and outside it those pulled out and down. Moving forward,
/// the current turn's rings land inside the previous turn's in front and outside behind: a
/// front-up / back-down plane bias, read as pitch (0.04 deg a frame at 0.13 m a frame).
struct RingGround {
    struct Ring {
        std::vector<float> azimuth;  ///< ascending, in (-pi, pi]
        std::vector<Eigen::Vector3f> points;
    };
    std::vector<Ring> rings;
    explicit RingGround(const FeatureCloud& c) {
        std::vector<std::vector<std::pair<float, Eigen::Vector3f>>> by_ring;
        for (std::size_t i = 0; i < c.size(); ++i) {
            const std::uint16_t r = c.rings[i];
            if (r >= by_ring.size()) by_ring.resize(r + 1u);
            const Eigen::Vector3f& p = c.points[i];
            by_ring[r].emplace_back(std::atan2(p.y(), p.x()), p);
        }
        rings.resize(by_ring.size());
        for (std::size_t r = 0; r < by_ring.size(); ++r) {
            auto& v = by_ring[r];
            if (v.empty()) continue;
            std::sort(
                v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
            // the ring's arc spacing from its median horizontal range (noise-free in effect)
            std::vector<float> range;
            range.reserve(v.size());
            for (const auto& e : v) range.push_back(e.second.head<2>().norm());
            std::nth_element(range.begin(), range.begin() + range.size() / 2, range.end());
            const float step = static_cast<float>(kGroundThin) /
                               std::max(range[range.size() / 2], static_cast<float>(kGroundThin));
            Ring& out = rings[r];
            float next = -std::numeric_limits<float>::infinity();
            for (const auto& [az, p] : v) {
                if (az < next) continue;
                out.azimuth.push_back(az);
                out.points.push_back(p);
                next = az + step;
            }
        }
    }
    [[nodiscard]] const Ring* ring(int r) const {
        return r >= 0 && r < static_cast<int>(rings.size()) &&
                       !rings[static_cast<std::size_t>(r)].points.empty()
                   ? &rings[static_cast<std::size_t>(r)]
                   : nullptr;
    }
    /// The k points of ring nearest to azimuth az (k <= ring size), into out.
    static std::size_t nearestByAzimuth(const Ring& ring,
                                        float az,
                                        std::size_t k,
                                        Eigen::Vector3f* out) {
        const std::size_t n = ring.points.size();
        if (n < k) return 0;
        const auto gap = [&](std::size_t i) {
            const float d = std::abs(ring.azimuth[i] - az);
            return std::min(d, static_cast<float>(2 * M_PI) - d);
        };
        // lo walks down, hi walks up from the insertion point, both wrapping around
        std::size_t hi = static_cast<std::size_t>(
                             std::lower_bound(ring.azimuth.begin(), ring.azimuth.end(), az) -
                             ring.azimuth.begin()) %
                         n;
        std::size_t lo = (hi + n - 1) % n;
        for (std::size_t j = 0; j < k; ++j) {
            if (gap(lo) <= gap(hi)) {
                out[j] = ring.points[lo];
                lo = (lo + n - 1) % n;
            } else {
                out[j] = ring.points[hi];
                hi = (hi + 1) % n;
            }
        }
        return k;
    }
};
struct RingQuery {
    const RingGround& ground;
    int ring;
};
std::size_t knnPoints(const RingQuery& rq,
                      const Eigen::Vector3f& q,
                      Eigen::Vector3f* pts,
                      float* d2) {
    const RingGround::Ring* same = rq.ground.ring(rq.ring);
    if (!same) return 0;
    const float az = std::atan2(q.y(), q.x());
    if (RingGround::nearestByAzimuth(*same, az, 3, pts) < 3) return 0;
    // the adjacent ring whose points there lie nearer to q's horizontal range
    const float range_q = q.head<2>().norm();
    std::array<Eigen::Vector3f, 2> best{Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero()};
    float best_gap = std::numeric_limits<float>::infinity();
    for (const int r : {rq.ring - 1, rq.ring + 1}) {
        const RingGround::Ring* adj = rq.ground.ring(r);
        std::array<Eigen::Vector3f, 2> a{Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero()};
        if (!adj || RingGround::nearestByAzimuth(*adj, az, 2, a.data()) < 2) continue;
        const float gap =
            std::abs(0.5f * (a[0].head<2>().norm() + a[1].head<2>().norm()) - range_q);
        if (gap < best_gap) {
            best_gap = gap;
            best = a;
        }
    }
    if (!std::isfinite(best_gap)) return 0;
    pts[3] = best[0];
    pts[4] = best[1];
    float worst = 0;
    for (std::size_t i = 0; i < kNeighbours; ++i)
        worst = std::max(worst, (pts[i] - q).squaredNorm());
    for (std::size_t i = 0; i < kNeighbours; ++i) d2[i] = worst;
    return kNeighbours;
}
std::size_t knnPoints(const PointIndex& idx,
                      const Eigen::Vector3f& q,
                      Eigen::Vector3f* pts,
                      float* d2) {
    std::array<std::uint32_t, kNeighbours> id{};
    const std::size_t n = idx.knn(q, kNeighbours, id.data(), d2);
    for (std::size_t i = 0; i < n; ++i) pts[i] = idx[id[i]];
    return n;
}
template <class Index>
std::optional<Neighbourhood> neighbourhood(const Index& idx,
                                           const Eigen::Vector3f& q,
                                           double max_d2) {
    Neighbourhood nb;
    std::array<float, kNeighbours> d2{};
    if (knnPoints(idx, q, nb.pts.data(), d2.data()) < kNeighbours || d2.back() > max_d2)
        return std::nullopt;
    for (const auto& p : nb.pts) nb.centroid += p.cast<double>();
    nb.centroid /= kNeighbours;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : nb.pts) {
        const Eigen::Vector3d e = p.cast<double>() - nb.centroid;
        cov += e * e.transpose();
    }
    nb.es.computeDirect(cov);
    return nb;
}

/// A plane through the k nearest neighbours of q, if they are planar.
template <class Index>
std::optional<Plane> planeNear(const Index& idx, const Eigen::Vector3f& q, double max_d2) {
    const std::optional<Neighbourhood> nb = neighbourhood(idx, q, max_d2);
    if (!nb) return std::nullopt;
    const auto& es = nb->es;
    // Points on one ring arc are nearly collinear: their "normal" is arbitrary. Demand a 2D spread,
    // relative to the thickness and absolute: range noise spreads a ring arc along the beams, and
    // the "plane" of arc and beams is tilted by the beam elevation (a wall's turns horizontal).
    if (es.eigenvalues()(1) < kPlaneSpread * es.eigenvalues()(0) ||
        es.eigenvalues()(1) < kNeighbours * kPlaneMinSpread * kPlaneMinSpread)
        return std::nullopt;
    const Eigen::Vector3d n = es.eigenvectors().col(0);
    const double d = -n.dot(nb->centroid);
    for (const auto& p : nb->pts)
        if (std::abs(n.dot(p.cast<double>()) + d) > kPlaneMaxDeviation) return std::nullopt;
    return Plane{n, d};
}

/// A line through the k nearest neighbours of q, if they are collinear.
template <class Index>
std::optional<Line> lineNear(const Index& idx, const Eigen::Vector3f& q, double max_d2) {
    const std::optional<Neighbourhood> nb = neighbourhood(idx, q, max_d2);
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
        const RingGround ground(prev.planar_ground);
        const auto x0 = x;
        out.plane_matches =
            lmSolve(x, {2, 3, 4}, params.lm_iterations, w, [&](const Euler& e, auto& H, auto& g) {
                int m = 0;
                for (std::size_t i = 0; i < cur.flat_ground.size(); ++i) {
                    const Eigen::Vector3d p = cur.flat_ground.points[i].cast<double>();
                    const Eigen::Vector3d q = e.R * p + e.t;
                    const auto pl = planeNear(
                        RingQuery{ground, cur.flat_ground.rings[i]}, q.cast<float>(), max_d2);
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
        if (out.edge_matches < kMinMatches)
            x = x0;
        else
            out.horizontal_from_prior = false;
    }
    out.T_prev_cur = fromVector(x);
    return out;
}

std::optional<FloorPlane> fitFloor(const FeatureCloud& ground, double range) {
    constexpr int kMinInliers = 100;
    constexpr double kMaxRms = 0.05, kMinBand = 0.02;
    constexpr double kSeedRange = 6.0, kSeedBin = 0.05, kSeedBand = 0.15;  // [m]
    std::vector<Eigen::Vector3d> pts;
    pts.reserve(ground.size());
    const double r2 = range * range;
    for (const auto& p : ground.points)
        if (p.head<2>().cast<double>().squaredNorm() <= r2) pts.push_back(p.cast<double>());
    // Seed: the most populated height (5 cm bins) within 6 m, as a horizontal plane. Ground cells
    // are every flat low surface (a bench, a platform); the floor is the largest of them.
    std::unordered_map<long, int> bins;
    for (const auto& p : pts)
        if (p.head<2>().squaredNorm() <= kSeedRange * kSeedRange)
            ++bins[std::lround(std::floor(p.z() / kSeedBin))];
    if (bins.empty()) return std::nullopt;
    const auto mode = std::max_element(
        bins.begin(), bins.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    FloorPlane f;
    f.n = Eigen::Vector3d::UnitZ();
    f.d = -(static_cast<double>(mode->first) + 0.5) * kSeedBin;
    double band = kSeedBand;
    for (int round = 0; round < 4; ++round) {
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        int n = 0;
        const auto inside = [&](const Eigen::Vector3d& p) {
            return std::abs(f.n.dot(p) + f.d) <= band;
        };
        for (const auto& p : pts)
            if (inside(p)) {
                c += p;
                ++n;
            }
        if (n < kMinInliers) return std::nullopt;
        c /= n;
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (const auto& p : pts)
            if (inside(p)) cov += (p - c) * (p - c).transpose();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
        es.computeDirect(cov);
        f.n = es.eigenvectors().col(0);
        f.d = -f.n.dot(c);
        if (f.d < 0) {  // the sensor (origin) on the positive side
            f.n = -f.n;
            f.d = -f.d;
        }
        f.inliers = n;
        f.rms = std::sqrt(std::max(es.eigenvalues()(0), 0.0) / n);
        band = std::max(3 * f.rms, kMinBand);
    }
    if (f.rms > kMaxRms) return std::nullopt;
    return f;
}

FloorPlane toMap(const FloorPlane& floor, const mrpt::poses::CPose3D& T_map_sensor) {
    const Eigen::Matrix3d R = T_map_sensor.getRotationMatrix().asEigen();
    const Eigen::Vector3d t(T_map_sensor.x(), T_map_sensor.y(), T_map_sensor.z());
    FloorPlane m = floor;
    m.n = R * floor.n;
    m.d = floor.d - m.n.dot(t);
    return m;
}

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
    Eigen::Matrix3d S;
    S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return S;
}
}  // namespace

/// Voxel centroids (at most kVoxelSamples samples each) indexed by two kd-trees: `base` over the
/// voxels within map_radius at the last full build, `recent` over the voxels created since. Both
/// read the centroids in place, so samples added to a voxel after the build are seen.
struct FeatureMap::Layer {
    static constexpr int kVoxelSamples = 20;  // enough samples: later ones would only add drift
    std::unordered_map<std::uint64_t, std::uint32_t> ids;
    std::vector<Eigen::Vector3f> sum, centroid;
    std::vector<int> n;
    std::unique_ptr<detail::IdIndex> base, recent;
    std::vector<std::uint32_t> recent_ids;
    bool recent_dirty = false;

    void add(const Eigen::Vector3f& q, std::uint64_t key) {
        const auto [it, created] = ids.try_emplace(key, static_cast<std::uint32_t>(sum.size()));
        if (created) {
            sum.push_back(q);
            centroid.push_back(q);
            n.push_back(1);
            recent_ids.push_back(it->second);
            recent_dirty = true;
            return;
        }
        const std::uint32_t i = it->second;
        if (n[i] >= kVoxelSamples) return;
        sum[i] += q;
        ++n[i];
        centroid[i] = sum[i] / static_cast<float>(n[i]);
    }
    void buildBase(const Eigen::Vector3f& center, float r2) {
        std::vector<std::uint32_t> in;
        in.reserve(centroid.size());
        for (std::uint32_t i = 0; i < centroid.size(); ++i)
            if ((centroid[i] - center).squaredNorm() <= r2) in.push_back(i);
        base = std::make_unique<detail::IdIndex>(centroid, std::move(in));
        recent.reset();
        recent_ids.clear();
        recent_dirty = false;
    }
    void updateRecent() {
        if (!recent_dirty) return;
        recent =
            recent_ids.empty() ? nullptr : std::make_unique<detail::IdIndex>(centroid, recent_ids);
        recent_dirty = false;
    }
    [[nodiscard]] std::size_t indexed() const {
        return (base ? base->size() : 0) + (recent ? recent->size() : 0);
    }
};

namespace {
/// The kNeighbours nearest of both trees, nearest first.
std::size_t knnPoints(const FeatureMap::Layer& layer,
                      const Eigen::Vector3f& q,
                      Eigen::Vector3f* pts,
                      float* d2) {
    std::array<std::uint32_t, kNeighbours> ia{}, ib{};
    std::array<float, kNeighbours> da{}, db{};
    const std::size_t na = layer.base ? layer.base->knn(q, kNeighbours, ia.data(), da.data()) : 0;
    const std::size_t nb =
        layer.recent ? layer.recent->knn(q, kNeighbours, ib.data(), db.data()) : 0;
    std::size_t a = 0, b = 0, k = 0;
    for (; k < kNeighbours && (a < na || b < nb); ++k) {
        const bool take_a = b >= nb || (a < na && da[a] <= db[b]);
        const std::uint32_t id = take_a ? ia[a] : ib[b];
        d2[k] = take_a ? da[a++] : db[b++];
        pts[k] = layer.centroid[id];
    }
    return k;
}
}  // namespace

FeatureMap::FeatureMap(const MappingParams& params)
    : params_(params), planar_(std::make_unique<Layer>()), edges_(std::make_unique<Layer>()) {}
FeatureMap::~FeatureMap() = default;
FeatureMap::FeatureMap(FeatureMap&&) noexcept = default;
FeatureMap& FeatureMap::operator=(FeatureMap&&) noexcept = default;

std::size_t FeatureMap::planarSize() const { return planar_->sum.size(); }
std::size_t FeatureMap::edgeSize() const { return edges_->sum.size(); }

void FeatureMap::insert(const FrameFeatures& f, const mrpt::poses::CPose3D& T) {
    const Eigen::Matrix3f R = T.getRotationMatrix().asEigen().cast<float>();
    const Eigen::Vector3f t(
        static_cast<float>(T.x()), static_cast<float>(T.y()), static_cast<float>(T.z()));
    const auto add = [&](const FeatureCloud& c, Layer& layer, double voxel) {
        const auto inv = static_cast<float>(1.0 / voxel);
        for (const auto& p : c.points) {
            const Eigen::Vector3f q = R * p + t;
            layer.add(q, voxelKey(q, inv));
        }
    };
    add(f.planar, *planar_, params_.map_voxel);
    add(f.edges, *edges_, params_.map_edge_voxel);
}

MapMatch FeatureMap::refine(const FrameFeatures& f,
                            const mrpt::poses::CPose3D& prior,
                            const OdometryParams& odometry,
                            const FloorPlane* floor_sensor,
                            const FloorPlane* floor_map,
                            bool imu_aided) {
    MapMatch out;
    out.T_map_sensor = prior;
    const Eigen::Vector3f c(static_cast<float>(prior.x()),
                            static_cast<float>(prior.y()),
                            static_cast<float>(prior.z()));
    // Full rebuild of the base trees after moving a fifth of the map radius or once the recent
    // trees hold a large share of the map; otherwise only the (small) recent trees are rebuilt.
    const auto r2 = static_cast<float>(params_.map_radius * params_.map_radius);
    const bool full = !planar_->base || (c - built_at_).norm() > 0.2 * params_.map_radius ||
                      static_cast<double>(planar_->recent_ids.size()) >
                          kRecentShare * static_cast<double>(planar_->base->size()) + 1000;
    if (full) {
        planar_->buildBase(c, r2);
        edges_->buildBase(c, r2);
        built_at_ = c;
    } else {
        planar_->updateRecent();
        edges_->updateRecent();
    }
    if (planar_->indexed() < kNeighbours) return out;
    Eigen::Matrix3d R = prior.getRotationMatrix().asEigen();
    Eigen::Vector3d t(prior.x(), prior.y(), prior.z());
    const Eigen::Matrix3d R0 = R;
    const Eigen::Vector3d t0 = t;
    const double w_t =
        std::pow(odometry.measurement_sigma / params_.map_prior_sigma_translation, 2);
    const double w_yaw = std::pow(odometry.measurement_sigma / params_.map_prior_sigma_rotation, 2);
    // The tight tilt prior trusts the IMU-aided odometry's roll and pitch. Without an IMU they
    // are the frame-to-frame LM's, which drift where the turns see little floor: the real
    // einride capture (a standing sensor, no IMU) pitched 1.7 deg in 14 turns under 0.05 deg.
    const double w_tilt =
        imu_aided && params_.map_prior_sigma_tilt > 0
            ? std::pow(odometry.measurement_sigma / params_.map_prior_sigma_tilt, 2)
            : w_yaw;
    const Eigen::Vector3d w_r(w_tilt, w_tilt, w_yaw);
    const double max_d2 = odometry.max_correspondence * odometry.max_correspondence;
    // Data association (the k nearest map points and their plane or line) is the costly part.
    // It is redone only when the pose has moved more than kReassociate* since the last one:
    // Gauss-Newton with fixed correspondences in between.
    struct PlaneMatch {
        std::uint32_t i;
        Plane pl;
    };
    struct LineMatch {
        std::uint32_t i;
        Line ln;
    };
    std::vector<PlaneMatch> plane_matches;
    std::vector<LineMatch> line_matches;
    // The scan's f_p thinned to one point per map_scan_voxel (LeGO-LOAM's mapping downsampling).
    const FeatureCloud scan = thinToVoxels(f.planar, params_.map_scan_voxel);
    // The level floor: four points on the turn's floor plane, 5 m out, held to the map's floor
    // (each with a quarter of level_floor_weight). Skipped where the two disagree by more than
    // the gates under the prior (a ramp, a step, a wrong fit).
    std::array<Eigen::Vector3d, 4> floor_points{};
    double w_floor = 0;
    if (params_.level_floor && params_.level_floor_weight > 0 && floor_sensor && floor_map) {
        const Eigen::Vector3d n_prior = R * floor_sensor->n;
        const Eigen::Vector3d foot = -floor_sensor->d * floor_sensor->n;
        const double offset = floor_map->n.dot(R * foot + t) + floor_map->d;
        const double tilt = std::acos(std::clamp(n_prior.dot(floor_map->n), -1.0, 1.0));
        if (tilt <= params_.level_floor_max_tilt &&
            std::abs(offset) <= params_.level_floor_max_offset) {
            const Eigen::Vector3d u1 = floor_sensor->n.unitOrthogonal();
            const Eigen::Vector3d u2 = floor_sensor->n.cross(u1);
            constexpr double kArm = 5.0;  // [m]
            floor_points = {foot + kArm * u1, foot - kArm * u1, foot + kArm * u2, foot - kArm * u2};
            w_floor = params_.level_floor_weight / 4;
            out.floor_used = true;
        }
    }
    plane_matches.reserve(scan.size());
    line_matches.reserve(f.edges.size());
    Eigen::Matrix3d R_assoc = R;
    Eigen::Vector3d t_assoc = t;
    bool associate = true;
    for (int it = 0; it < params_.map_iterations; ++it) {
        if (associate) {
            plane_matches.clear();
            line_matches.clear();
            for (std::uint32_t i = 0; i < scan.size(); ++i) {
                const Eigen::Vector3d q = R * scan.points[i].cast<double>() + t;
                if (const auto pl = planeNear(*planar_, q.cast<float>(), max_d2))
                    plane_matches.push_back({i, *pl});
            }
            if (edges_->indexed() >= kNeighbours) {
                for (std::uint32_t i = 0; i < f.edges.size(); ++i) {
                    const Eigen::Vector3d q = R * f.edges.points[i].cast<double>() + t;
                    if (const auto ln = lineNear(*edges_, q.cast<float>(), max_d2))
                        line_matches.push_back({i, *ln});
                }
            }
            R_assoc = R;
            t_assoc = t;
            associate = false;
        }
        Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
        Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
        // Perturbation about the sensor, R <- Exp(phi) R, t <- t + rho: dq/d(rho, phi) =
        // [I, -[q - t]x]. (About the map origin, T <- Exp(delta) T, a rotation also moves t by
        // phi x t, tens of metres of lever arm that the translation prior below would not see.)
        for (const auto& m : plane_matches) {
            const Eigen::Vector3d q = R * scan.points[m.i].cast<double>() + t;
            Eigen::Matrix<double, 1, 6> J;
            J.leftCols<3>() = m.pl.n.transpose();
            J.rightCols<3>() = -m.pl.n.transpose() * skew(q - t);
            const double r = m.pl.n.dot(q) + m.pl.d;
            const double w = huberWeight(r);
            H.selfadjointView<Eigen::Upper>().rankUpdate(J.transpose(), w);
            g += (w * r) * J.transpose();
        }
        for (const auto& m : line_matches) {
            const Eigen::Vector3d q = R * f.edges.points[m.i].cast<double>() + t;
            const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - m.ln.u * m.ln.u.transpose();
            Eigen::Matrix<double, 3, 6> J;
            J.leftCols<3>() = P;
            J.rightCols<3>() = -P * skew(q - t);
            const Eigen::Vector3d r = P * (q - m.ln.a);
            const double w = huberWeight(r.norm());
            H.selfadjointView<Eigen::Upper>().rankUpdate(J.transpose(), w);
            g += w * J.transpose() * r;
        }
        if (w_floor > 0)
            for (const auto& p : floor_points) {
                const Eigen::Vector3d q = R * p + t;
                Eigen::Matrix<double, 1, 6> J;
                J.leftCols<3>() = floor_map->n.transpose();
                J.rightCols<3>() = -floor_map->n.transpose() * skew(q - t);
                const double r = floor_map->n.dot(q) + floor_map->d;
                H.selfadjointView<Eigen::Upper>().rankUpdate(J.transpose(), w_floor);
                g += (w_floor * r) * J.transpose();
            }
        H.triangularView<Eigen::StrictlyLower>() = H.transpose();
        const int planes = static_cast<int>(plane_matches.size());
        const int edges = static_cast<int>(line_matches.size());
        out.plane_matches = planes;
        out.edge_matches = edges;
        out.iterations = it + 1;
        if (planes + edges < 3 * kMinMatches) return out;  // keeps the prior
        // soft prior: e = [t - t0, log(R R0^T)], de/d(delta) ~ I
        const Eigen::AngleAxisd e_rot(R * R0.transpose());
        H.diagonal().head<3>().array() += w_t;
        H.diagonal().tail<3>() += w_r;
        g.head<3>() += w_t * (t - t0);
        g.tail<3>() += w_r.cwiseProduct(e_rot.angle() * e_rot.axis());
        H.diagonal() += Eigen::Matrix<double, 6, 1>::Constant(1e-6 * (H.trace() + 1));
        const Eigen::Matrix<double, 6, 1> d = H.ldlt().solve(-g);
        const Eigen::Vector3d phi = d.tail<3>();
        const Eigen::Matrix3d dR =
            phi.norm() > 1e-12 ? Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix()
                               : Eigen::Matrix3d::Identity();
        R = dR * R;
        t += d.head<3>();
        if (d.head<3>().norm() < 1e-4 && phi.norm() < 1e-5) break;
        if ((t - t_assoc).norm() > kReassociateTranslation ||
            Eigen::AngleAxisd(R * R_assoc.transpose()).angle() > kReassociateRotation)
            associate = true;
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
