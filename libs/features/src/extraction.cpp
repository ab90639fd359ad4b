// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/features/extraction.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <unordered_map>

namespace coopmap::features {
namespace {

/// Maps voxel keys to slots: a dense table when the grid is small (the paper's 20 m x 20 m
/// window at 0.15 m is 134 x 134 x 16 cells), a hash map otherwise. The dense table is a
/// per-thread buffer that is reset entry by entry (no 1 MB clear per keyframe).
class VoxelIndex {
public:
    VoxelIndex(std::uint64_t cells, int which) : table_(buffer(which)) {
        dense_ = cells <= (std::uint64_t{1} << 22);
        if (dense_ && table_.size() < cells) table_.assign(static_cast<std::size_t>(cells), -1);
    }
    ~VoxelIndex() {
        for (auto k : used_) table_[static_cast<std::size_t>(k)] = -1;
    }
    VoxelIndex(const VoxelIndex&) = delete;
    VoxelIndex& operator=(const VoxelIndex&) = delete;

    /// Slot of `key`, creating slot `next` if new (then `created` is true).
    int slot(std::uint64_t key, int next, bool& created) {
        if (dense_) {
            int& s = table_[static_cast<std::size_t>(key)];
            created = s < 0;
            if (created) {
                s = next;
                used_.push_back(key);
            }
            return s;
        }
        auto [it, inserted] = hash_.try_emplace(key, next);
        created = inserted;
        return it->second;
    }

private:
    static std::vector<int>& buffer(int which) {
        thread_local std::vector<int> b[2];
        return b[which];
    }
    std::vector<int>& table_;
    bool dense_ = false;
    std::vector<std::uint64_t> used_;
    std::unordered_map<std::uint64_t, int> hash_;
};

struct Voxel3 {
    double sx = 0, sy = 0;
    int n = 0;
    float max_h = -std::numeric_limits<float>::infinity();
    float min_h = std::numeric_limits<float>::infinity();
};

struct Voxel2 {
    double sx = 0, sy = 0;
    int n = 0;
    int raw = 0;  ///< raw returns behind the voxel
    double max_h = -std::numeric_limits<double>::infinity();
    double min_h = std::numeric_limits<double>::infinity();
};

std::int64_t cellOf(double v, double origin, double size) {
    return static_cast<std::int64_t>(std::floor((v - origin) / size));
}

/// Eq. 8 on points already inside the window, then clustering and the two cluster filters.
void voxel2dAndCluster(const std::vector<Eigen::Vector2d>& pts,
                       const std::vector<double>& heights,  // empty for 2D input
                       const std::vector<double>& lows,     // lowest raw return (3D input)
                       const std::vector<int>& raw_counts,  // empty: one return per point
                       const ExtractionParams& p,
                       ExtractionResult& out,
                       double top_slope = 0) {  // tan of the highest beam above the horizon
    const double W = p.window_half_size;
    const auto n2 = static_cast<std::uint64_t>(std::ceil(2 * W / p.voxel_2d)) + 1;
    VoxelIndex index(n2 * n2, 0);
    std::vector<Voxel2> vox;
    vox.reserve(pts.size() / 4 + 16);
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const auto ix = static_cast<std::uint64_t>(std::clamp<std::int64_t>(
            cellOf(pts[i].x(), -W, p.voxel_2d), 0, static_cast<std::int64_t>(n2 - 1)));
        const auto iy = static_cast<std::uint64_t>(std::clamp<std::int64_t>(
            cellOf(pts[i].y(), -W, p.voxel_2d), 0, static_cast<std::int64_t>(n2 - 1)));
        bool created = false;
        const int s = index.slot(ix * n2 + iy, static_cast<int>(vox.size()), created);
        if (created) vox.emplace_back();
        Voxel2& v = vox[static_cast<std::size_t>(s)];
        v.sx += pts[i].x();
        v.sy += pts[i].y();
        ++v.n;
        v.raw += raw_counts.empty() ? 1 : raw_counts[i];
        if (!heights.empty()) v.max_h = std::max(v.max_h, heights[i]);
        if (!lows.empty()) v.min_h = std::min(v.min_h, lows[i]);
    }
    // Beyond the paper (3D frames): a voxel made by a few stray returns (the noise tail of a
    // wall spilling into the next cell) weighs in the fits as much as one made by a hundred;
    // dropping them keeps error_l near the wall's true scatter (doc/features.md). A planar scan
    // has only a few returns per voxel, so 2D input keeps every voxel.
    const int min_raw = raw_counts.empty() ? 1 : p.min_voxel_returns;
    const double r0 = p.min_voxel_returns_range;
    std::erase_if(vox, [&](const Voxel2& v) {
        if (v.raw >= min_raw) return false;
        if (r0 <= 0 || min_raw <= 2) return true;
        // Beyond r0 a cell of a surface gets fewer returns (the beams spread as 1 / range).
        const double r = std::hypot(v.sx / v.n, v.sy / v.n);
        if (r <= r0) return true;
        return v.raw < std::max(2.0, std::ceil(min_raw * r0 / r));
    });
    // Beyond the paper (3D frames): a voxel with no return below voxel_max_bottom is the
    // underside of something overhead (a ceiling beam, a lintel over a door, whose bottom
    // edge the noise and the levelling bring into the height band), not a structure standing
    // on the floor: it is dropped (doc/features.md, "Overhead voxels"). Only with a fitted
    // ground: with an assumed sensor height the heights are not known well enough.
    if (!lows.empty() && p.voxel_max_bottom > 0 && out.ground_status == GroundStatus::Fitted) {
        const auto before = vox.size();
        std::erase_if(vox, [&](const Voxel2& v) { return v.min_h > p.voxel_max_bottom; });
        out.counts.voxels_overhead = static_cast<int>(before - vox.size());
    }
    // Beyond the paper (3D frames): H_min per voxel as well as per cluster. Clutter standing
    // against a wall (a bin, a bench) or a parapet under columns joins the tall structure's
    // cluster and so escapes the cluster test; its voxels are lower than H_min. Also only
    // with a fitted ground (on the real VLP-16 room, whose ground is never fitted, the assumed
    // heights gave two extra short lines in one turn).
    // Near the sensor its highest beam passes under voxel_h_min (a VLP-16's +15 deg beam is at
    // 1 m only 0.6 m away): there a tall wall looks low, so the rule needs the sensor to see
    // one 3D voxel above voxel_h_min at the voxel's range.
    if (!heights.empty() && p.voxel_h_min > 0 && out.ground_status == GroundStatus::Fitted) {
        const auto before = vox.size();
        const double reach = p.voxel_h_min + p.voxel_3d - out.ground.d;
        std::erase_if(vox, [&](const Voxel2& v) {
            if (v.max_h >= p.voxel_h_min) return false;
            const double r = std::hypot(v.sx / v.n, v.sy / v.n);
            return r * top_slope >= reach;
        });
        out.counts.voxels_low = static_cast<int>(before - vox.size());
    }
    out.counts.voxels_2d = static_cast<int>(vox.size());
    std::vector<Eigen::Vector2d> c(vox.size());
    for (std::size_t i = 0; i < vox.size(); ++i)
        c[i] = {vox[i].sx / vox[i].n, vox[i].sy / vox[i].n};

    const auto groups = euclideanClusters(c, p.cluster_tolerance);
    out.counts.clusters_found = static_cast<int>(groups.size());
    for (const auto& g : groups) {
        if (static_cast<int>(g.size()) < p.min_cluster_points) {
            ++out.counts.clusters_small;
            continue;
        }
        Cluster cl;
        cl.max_height = heights.empty() ? std::numeric_limits<double>::quiet_NaN()
                                        : -std::numeric_limits<double>::infinity();
        cl.points.reserve(g.size());
        for (int i : g) {
            cl.points.push_back(c[static_cast<std::size_t>(i)]);
            if (!heights.empty())
                cl.max_height = std::max(cl.max_height, vox[static_cast<std::size_t>(i)].max_h);
        }
        if (!heights.empty() && cl.max_height < p.h_min) {
            ++out.counts.clusters_low;
            continue;
        }
        out.clusters.push_back(std::move(cl));
    }
    std::stable_sort(out.clusters.begin(), out.clusters.end(), [](const auto& a, const auto& b) {
        return a.points.size() > b.points.size();
    });
}

/// Least-squares plane through `pts`: unit normal with n.z > 0 and offset d (n.p + d = 0).
std::pair<Eigen::Vector3d, double> planeLsq(const std::vector<Eigen::Vector3d>& pts) {
    // One pass of raw moments (six independent sums; double precision is ample for indoor
    // coordinates), then the covariance's smallest eigenvector.
    double sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
    for (const auto& q : pts) {
        const double x = q.x(), y = q.y(), z = q.z();
        sx += x;
        sy += y;
        sz += z;
        sxx += x * x;
        sxy += x * y;
        sxz += x * z;
        syy += y * y;
        syz += y * z;
        szz += z * z;
    }
    const double n = static_cast<double>(pts.size());
    const Eigen::Vector3d mean(sx / n, sy / n, sz / n);
    Eigen::Matrix3d cov;
    cov << sxx / n, sxy / n, sxz / n, sxy / n, syy / n, syz / n, sxz / n, syz / n, szz / n;
    cov -= mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    Eigen::Vector3d n_vec = es.eigenvectors().col(0);  // smallest eigenvalue first
    if (n_vec.z() < 0) n_vec = -n_vec;
    return {n_vec, -n_vec.dot(mean)};
}

bool hasRings(std::span<const core::LidarPoint> points) {
    return std::any_of(points.begin(), points.end(), [](const auto& q) { return q.ring != 0; });
}

bool isGroundCandidate(const core::LidarPoint& q, bool has_rings, const ExtractionParams& p) {
    if (has_rings && q.ring >= p.ground_rings) return false;
    return q.z < p.ground_max_z && std::isfinite(q.x) && std::isfinite(q.y);
}

}  // namespace

const char* toString(GroundStatus s) {
    switch (s) {
        case GroundStatus::Fitted:
            return "fitted";
        case GroundStatus::GravityFallback:
            return "gravity";
        case GroundStatus::NoCorrection:
            return "none";
        case GroundStatus::NotApplicable:
            return "2d";
    }
    return "?";
}

Eigen::Matrix3d levelingRotation(const Eigen::Vector3d& up) {
    if (up.norm() < 1e-12) throw std::invalid_argument("levelingRotation: zero up vector");
    return Eigen::Quaterniond::FromTwoVectors(up.normalized(), Eigen::Vector3d::UnitZ())
        .toRotationMatrix();
}

std::optional<GroundPlane> fitGroundPlane(std::span<const core::LidarPoint> points,
                                          const ExtractionParams& p) {
    const bool has_rings = hasRings(points);
    std::vector<Eigen::Vector3d> cand;
    for (const auto& q : points)
        if (isGroundCandidate(q, has_rings, p)) cand.emplace_back(q.x, q.y, q.z);
    if (static_cast<int>(cand.size()) < p.ground_min_inliers) return std::nullopt;

    // Score hypotheses on at most ~300 candidates (speed); collect inliers on all of them.
    const std::size_t stride = std::max<std::size_t>(1, cand.size() / 300);
    const double cos_tilt = std::cos(p.ground_max_tilt);
    std::mt19937 rng(20240601u);  // fixed: the same frame always gives the same plane
    std::uniform_int_distribution<std::size_t> pick(0, cand.size() - 1);
    Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
    double best_d = 0;
    int best_score = -1;
    for (int it = 0; it < p.ground_ransac_iterations; ++it) {
        const auto& a = cand[pick(rng)];
        const auto& b = cand[pick(rng)];
        const auto& c = cand[pick(rng)];
        Eigen::Vector3d n = (b - a).cross(c - a);
        const double len = n.norm();
        if (len < 1e-6) continue;
        n /= len;
        if (n.z() < 0) n = -n;
        if (n.z() < cos_tilt) continue;
        const double d = -n.dot(a);
        int score = 0, below = 0, total = 0;
        for (std::size_t i = 0; i < cand.size(); i += stride) {
            const double e = n.dot(cand[i]) + d;
            score += std::abs(e) < p.ground_inlier_distance;
            below += e < -p.ground_inlier_distance;
            ++total;
        }
        // The floor is the lowest surface: a plane with many returns under it is a horizontal
        // band across walls (or a table top), not the ground.
        if (below > p.ground_max_below * total) continue;
        if (score > best_score) {
            best_score = score;
            best_n = n;
            best_d = d;
        }
    }
    if (best_score < 0) return std::nullopt;

    GroundPlane g;
    std::vector<Eigen::Vector3d> in;
    for (int refit = 0; refit < 2; ++refit) {
        in.clear();
        for (const auto& q : cand)
            if (std::abs(best_n.dot(q) + best_d) < p.ground_inlier_distance) in.push_back(q);
        if (static_cast<int>(in.size()) < p.ground_min_inliers) return std::nullopt;
        std::tie(best_n, best_d) = planeLsq(in);
        const auto below = std::count_if(cand.begin(), cand.end(), [&](const auto& q) {
            return best_n.dot(q) + best_d < -p.ground_inlier_distance;
        });
        if (static_cast<double>(below) > p.ground_max_below * static_cast<double>(cand.size()))
            return std::nullopt;
        if (best_n.z() < cos_tilt) return std::nullopt;
    }
    double e = 0;
    for (const auto& q : in) e += std::pow(best_n.dot(q) + best_d, 2);
    g.normal = best_n;
    g.d = best_d;
    g.inliers = static_cast<int>(in.size());
    g.rms = std::sqrt(e / static_cast<double>(in.size()));
    return g;
}

ExtractionResult extractClusters(std::span<const core::LidarPoint> points,
                                 const ExtractionParams& p,
                                 const std::optional<Eigen::Vector3d>& gravity_up) {
    ExtractionResult out;
    out.counts.input = static_cast<int>(points.size());
    if (auto g = fitGroundPlane(points, p)) {
        out.ground_status = GroundStatus::Fitted;
        out.ground = *g;
        out.R_calib = levelingRotation(g->normal);
    } else {
        out.ground.d = p.sensor_height;
        if (gravity_up) {
            out.ground_status = GroundStatus::GravityFallback;
            out.ground.normal = gravity_up->normalized();
            out.R_calib = levelingRotation(*gravity_up);
        } else {
            out.ground_status = GroundStatus::NoCorrection;
        }
    }
    const bool has_rings = hasRings(points);
    for (const auto& q : points) out.counts.ground_candidates += isGroundCandidate(q, has_rings, p);

    // Eq. 4-7 in one pass: level, height filter, window, 3D voxel grid (dense over the window).
    const double W = p.window_half_size;
    const auto nxy = static_cast<std::uint64_t>(std::ceil(2 * W / p.voxel_3d)) + 1;
    const auto nz = static_cast<std::uint64_t>(std::ceil((p.z_max - p.z_min) / p.voxel_3d)) + 1;
    VoxelIndex index(nxy * nxy * nz, 1);
    std::vector<Voxel3> vox;
    vox.reserve(4096);
    const Eigen::Matrix3f R = out.R_calib.cast<float>();
    const auto h0 = static_cast<float>(out.ground.d);
    const auto zmin = static_cast<float>(p.z_min), zmax = static_cast<float>(p.z_max);
    const auto Wf = static_cast<float>(W), inv3 = static_cast<float>(1.0 / p.voxel_3d);
    float top_slope = 0;  // highest beam: max z / range over the returns beyond 0.5 m
    for (const auto& q : points) {
        const Eigen::Vector3f v = R * Eigen::Vector3f(q.x, q.y, q.z);
        const float r2 = v.x() * v.x() + v.y() * v.y();
        if (v.z() > 0 && r2 > 0.25f && v.z() * v.z() > top_slope * top_slope * r2)
            top_slope = v.z() / std::sqrt(r2);
        const float h = v.z() + h0;
        if (!(h > zmin && h < zmax)) continue;  // eq. 5 (also drops NaN)
        ++out.counts.height_kept;
        if (!(std::abs(v.x()) <= Wf && std::abs(v.y()) <= Wf)) continue;  // eq. 7
        ++out.counts.window_kept;
        const auto ix = std::min(static_cast<std::uint64_t>((v.x() + Wf) * inv3), nxy - 1);
        const auto iy = std::min(static_cast<std::uint64_t>((v.y() + Wf) * inv3), nxy - 1);
        const auto iz = std::min(static_cast<std::uint64_t>((h - zmin) * inv3), nz - 1);
        bool created = false;
        const int s = index.slot((ix * nxy + iy) * nz + iz, static_cast<int>(vox.size()), created);
        if (created) vox.emplace_back();
        Voxel3& o = vox[static_cast<std::size_t>(s)];
        o.sx += v.x();
        o.sy += v.y();
        ++o.n;
        o.max_h = std::max(o.max_h, h);
        o.min_h = std::min(o.min_h, h);
    }
    out.counts.voxels_3d = static_cast<int>(vox.size());

    // Eq. 6 centroids projected to the XY plane (eq. 7), each carrying its tallest raw point.
    std::vector<Eigen::Vector2d> pts(vox.size());
    std::vector<double> heights(vox.size()), lows(vox.size());
    std::vector<int> raw(vox.size());
    for (std::size_t i = 0; i < vox.size(); ++i) {
        pts[i] = {vox[i].sx / vox[i].n, vox[i].sy / vox[i].n};
        heights[i] = vox[i].max_h;
        lows[i] = vox[i].min_h;
        raw[i] = vox[i].n;
    }
    voxel2dAndCluster(pts, heights, lows, raw, p, out, top_slope);
    return out;
}

ExtractionResult extractClusters2D(std::span<const Eigen::Vector2d> points,
                                   const ExtractionParams& p) {
    ExtractionResult out;
    out.ground_status = GroundStatus::NotApplicable;
    out.counts.input = static_cast<int>(points.size());
    std::vector<Eigen::Vector2d> pts;
    pts.reserve(points.size());
    const double W = p.window_half_size;
    for (const auto& q : points)
        if (std::abs(q.x()) <= W && std::abs(q.y()) <= W) pts.push_back(q);  // eq. 7 (drops NaN)
    out.counts.height_kept = out.counts.window_kept = static_cast<int>(pts.size());
    voxel2dAndCluster(pts, {}, {}, {}, p, out);
    return out;
}

std::vector<std::vector<int>> euclideanClusters(std::span<const Eigen::Vector2d> points,
                                                double tolerance) {
    if (!(tolerance > 0)) throw std::invalid_argument("euclideanClusters: tolerance must be > 0");
    const auto n = points.size();
    // Cells of side `tolerance`: neighbours within tolerance lie in the 3 x 3 block around.
    auto key = [&](std::int64_t cx, std::int64_t cy) {
        return (static_cast<std::uint64_t>(cx + (1 << 30)) << 32) ^
               static_cast<std::uint64_t>(cy + (1 << 30));
    };
    std::vector<std::pair<std::uint64_t, int>> cells(n);
    std::vector<std::int64_t> cx(n), cy(n);
    for (std::size_t i = 0; i < n; ++i) {
        cx[i] = cellOf(points[i].x(), 0, tolerance);
        cy[i] = cellOf(points[i].y(), 0, tolerance);
        cells[i] = {key(cx[i], cy[i]), static_cast<int>(i)};
    }
    std::sort(cells.begin(), cells.end());
    const double tol2 = tolerance * tolerance;
    std::vector<int> label(n, -1);
    std::vector<std::vector<int>> out;
    std::vector<int> stack;
    for (std::size_t seed = 0; seed < n; ++seed) {
        if (label[seed] >= 0) continue;
        const int id = static_cast<int>(out.size());
        out.emplace_back();
        label[seed] = id;
        stack.assign(1, static_cast<int>(seed));
        while (!stack.empty()) {
            const auto i = static_cast<std::size_t>(stack.back());
            stack.pop_back();
            out.back().push_back(static_cast<int>(i));
            for (std::int64_t dx = -1; dx <= 1; ++dx) {
                for (std::int64_t dy = -1; dy <= 1; ++dy) {
                    const auto k = key(cx[i] + dx, cy[i] + dy);
                    auto it = std::lower_bound(cells.begin(), cells.end(), std::pair{k, -1});
                    for (; it != cells.end() && it->first == k; ++it) {
                        const auto j = static_cast<std::size_t>(it->second);
                        if (label[j] >= 0) continue;
                        if ((points[j] - points[i]).squaredNorm() > tol2) continue;
                        label[j] = id;
                        stack.push_back(static_cast<int>(j));
                    }
                }
            }
        }
        std::sort(out.back().begin(), out.back().end());
    }
    return out;
}

}  // namespace coopmap::features
