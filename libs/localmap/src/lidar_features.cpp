// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/lidar_features.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

#include "voxel_key.h"

namespace coopmap::localmap {
namespace {
constexpr int kNeighbours = 5;  // smoothness neighbours on each side (LeGO-LOAM)
// VLP-16: 16 rings over 30 deg. The vertical step of the segmentation criterion assumes this field
// of view for any ring count.
constexpr double kVerticalFov = 30.0 * M_PI / 180.0;

using detail::voxelKey;

/// atan2(y, x) within 2.1e-8 rad (Abramowitz & Stegun 4.4.49: atan t for |t| <= 1 within 2e-8,
/// folded to the other octants exactly), at a fraction of the libm call's cost.
double atan2Approx(double y, double x) {
    const double ax = std::abs(x), ay = std::abs(y);
    const double hi = std::max(ax, ay);
    if (hi == 0) return 0;
    const double t = std::min(ax, ay) / hi, s = t * t;
    double a =
        t *
        (1 +
         s * (-0.3333314528 +
              s * (0.1999355085 +
                   s * (-0.1420889944 +
                        s * (0.1065626393 +
                             s * (-0.0752896400 +
                                  s * (0.0429096138 + s * (-0.0161657367 + s * 0.0028662257))))))));
    if (ay > ax) a = M_PI_2 - a;
    if (x < 0) a = M_PI - a;
    return y < 0 ? -a : a;
}

/// The range image column of a point: its clockwise azimuth times `bin` (columns a radian),
/// rounded to the nearest (firings sit on the 0.2 deg grid, truncation would split them at bin
/// edges); a point just short of a full turn gives `cols`, which the caller wraps to 0.
/// atan2Approx is within 2.1e-8 rad of atan2, 6e-6 of a column at 1800 columns, so it decides
/// the column unless the azimuth lies within kColumnMargin of a rounding edge; there libm's
/// atan2 does. So the column is always the one atan2 gives (test
/// RangeImage.ColumnsAreTheDoubleAtan2sAtRoundingEdges), at a fraction of its cost (atan2 and
/// lround were 13 % of the 3D odometry's instructions).
constexpr double kColumnMargin = 1e-4;  // [columns]
int columnOf(float x, float y, double bin) {
    double az = -atan2Approx(y, x);
    if (az < 0) az += 2 * M_PI;
    const double u = az * bin;  // >= 0
    const double whole = static_cast<double>(static_cast<int>(u));
    if (std::abs(u - whole - 0.5) > kColumnMargin) return static_cast<int>(u + 0.5);
    az = -std::atan2(static_cast<double>(y), static_cast<double>(x));  // clockwise
    if (az < 0) az += 2 * M_PI;
    return static_cast<int>(std::lround(az * bin));
}
}  // namespace

RangeImage projectToRangeImage(const core::LidarFrame& frame, const OdometryParams& params) {
    RangeImage img;
    img.rows = std::max(1, frame.num_rings);
    img.cols = params.num_columns;
    const std::size_t n = static_cast<std::size_t>(img.rows) * static_cast<std::size_t>(img.cols);
    img.range.assign(n, 0.0f);
    img.point.assign(n, -1);
    img.label.assign(n, kEmptyCell);
    const double bin = static_cast<double>(img.cols) / (2 * M_PI);
    const auto min_r = static_cast<float>(params.min_range);
    for (std::size_t i = 0; i < frame.points.size(); ++i) {
        const auto& p = frame.points[i];
        if (p.ring >= img.rows) continue;
        const float r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
        if (!(r >= min_r) || !std::isfinite(r)) continue;
        int col = columnOf(p.x, p.y, bin);
        if (col >= img.cols) col -= img.cols;
        const std::size_t c = img.cell(p.ring, col);
        if (img.point[c] >= 0 && img.range[c] <= r) continue;
        img.range[c] = r;
        img.point[c] = static_cast<std::int32_t>(i);
        img.label[c] = kUnlabelled;
    }
    return img;
}

RangeImage labelGround(RangeImage img,
                       const core::LidarFrame& frame,
                       const OdometryParams& params) {
    const int top = std::min(params.ground_rings, img.rows - 1);
    const double tan_max = std::tan(params.ground_max_pitch);
    for (int c = 0; c < img.cols; ++c) {
        for (int r = 0; r < top; ++r) {
            const std::size_t lo = img.cell(r, c), hi = img.cell(r + 1, c);
            if (img.point[lo] < 0 || img.point[hi] < 0) continue;
            const auto& a = frame.points[static_cast<std::size_t>(img.point[lo])];
            const auto& b = frame.points[static_cast<std::size_t>(img.point[hi])];
            const double dx = b.x - a.x, dy = b.y - a.y, dz = b.z - a.z;
            // eq. 2: |atan2(dz, horizontal distance)| < ground_max_pitch
            if (std::abs(dz) < tan_max * std::sqrt(dx * dx + dy * dy)) {
                img.label[lo] = kGroundCell;
                img.label[hi] = kGroundCell;
            }
        }
    }
    return img;
}

RangeImage segmentRangeImage(RangeImage img, const OdometryParams& params, int* num_segments) {
    const double alpha_h = 2 * M_PI / img.cols;
    const double alpha_v = img.rows > 1 ? kVerticalFov / (img.rows - 1) : alpha_h;
    const double tan_theta = std::tan(params.segment_theta);
    const double sin_h = std::sin(alpha_h), cos_h = std::cos(alpha_h);
    const double sin_v = std::sin(alpha_v), cos_v = std::cos(alpha_v);
    const int rows = img.rows, cols = img.cols;
    std::int32_t* const label = img.label.data();
    const float* const range = img.range.data();
    // Breadth first from each unlabelled cell; the queue holds the segment's cells in visiting
    // order (row, column), neighbours up, down, left, right (the column wraps round the turn).
    std::vector<std::pair<int, int>> queue;
    queue.reserve(img.range.size());
    int next_id = 1, kept = 0;
    for (int r0 = 0; r0 < rows; ++r0) {
        for (int c0 = 0; c0 < cols; ++c0) {
            if (label[img.cell(r0, c0)] != kUnlabelled) continue;
            const int id = next_id++;
            queue.clear();
            queue.emplace_back(r0, c0);
            label[img.cell(r0, c0)] = id;
            for (std::size_t q = 0; q < queue.size(); ++q) {
                const auto [r, c] = queue[q];
                const double d0 = range[img.cell(r, c)];
                // LeGO-LOAM: beta = atan2(d2 sin a, d1 - d2 cos a) > theta joins the neighbour
                const auto visit = [&](int nr, int nc, double s, double co) {
                    const std::size_t nn = img.cell(nr, nc);
                    if (label[nn] != kUnlabelled) return;
                    const double dn = range[nn];
                    const double d1 = std::max(d0, dn), d2 = std::min(d0, dn);
                    const double num = d2 * s, den = d1 - d2 * co;
                    if (den <= 0 || num > tan_theta * den) {
                        label[nn] = id;
                        queue.emplace_back(nr, nc);
                    }
                };
                if (r > 0) visit(r - 1, c, sin_v, cos_v);
                if (r + 1 < rows) visit(r + 1, c, sin_v, cos_v);
                visit(r, c > 0 ? c - 1 : cols - 1, sin_h, cos_h);
                visit(r, c + 1 < cols ? c + 1 : 0, sin_h, cos_h);
            }
            if (static_cast<int>(queue.size()) < params.min_segment_points) {
                for (const auto& [r, c] : queue) label[img.cell(r, c)] = kNoiseCell;
            } else {
                ++kept;
            }
        }
    }
    if (num_segments) *num_segments = kept;
    return img;
}

std::vector<float> smoothness(const RangeImage& img, bool signed_sum) {
    std::vector<float> c(img.range.size(), -1.0f);
    std::vector<std::size_t> ring;
    for (int r = 0; r < img.rows; ++r) {
        ring.clear();
        for (int col = 0; col < img.cols; ++col) {
            const std::size_t k = img.cell(r, col);
            if (img.label[k] == kGroundCell || img.label[k] > 0) ring.push_back(k);
        }
        const int n = static_cast<int>(ring.size());
        for (int i = kNeighbours; i + kNeighbours < n; ++i) {
            const float ri = img.range[ring[static_cast<std::size_t>(i)]];
            float sum = 0;
            for (int j = i - kNeighbours; j <= i + kNeighbours; ++j) {
                const float d = ri - img.range[ring[static_cast<std::size_t>(j)]];
                sum += signed_sum ? d : std::abs(d);
            }
            // eq. 3: C = sum_k |r_j - r_k| / (|S| r_j); LOAM: |sum_k (r_j - r_k)| / (|S| r_j)
            c[ring[static_cast<std::size_t>(i)]] = std::abs(sum) / (2.0f * kNeighbours * ri);
        }
    }
    return c;
}

FeatureCloud thinToVoxels(const FeatureCloud& in, double voxel) {
    // Not the first point of each voxel: the points come in scan order (ring by ring, by
    // azimuth), so the first of a voxel sits on its low-azimuth side, a shift of up to a voxel
    // along the scan that every turn repeats. Matched against the map's voxel centroids it pulls
    // like a point-to-point term where the planes leave a direction free: parking robot 1's
    // curved ramp lost 0.4 deg of yaw to it in 10 s (end point 0.41 % of the path; 0.14 % with
    // the nearest-to-centroid point). Test LidarFeatures.ThinningIsUnbiasedAlongTheScan.
    const auto inv = static_cast<float>(1.0 / voxel);
    struct Cell {
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        int n = 0;
        std::size_t best = 0;
        float best_d2 = std::numeric_limits<float>::infinity();
    };
    detail::VoxelIndex index(in.size() / 2);
    std::vector<Cell> cells;  // in first-seen order (the output keeps the scan order)
    std::vector<std::uint32_t> cell_of(in.size());
    for (std::size_t i = 0; i < in.size(); ++i) {
        const auto [c, created] = index.insert(voxelKey(in.points[i], inv));
        if (created) cells.emplace_back();
        cell_of[i] = c;
        cells[c].sum += in.points[i];
        ++cells[c].n;
    }
    for (Cell& c : cells) c.sum /= static_cast<float>(c.n);  // now the centroid
    for (std::size_t i = 0; i < in.size(); ++i) {
        Cell& c = cells[cell_of[i]];
        const float d2 = (in.points[i] - c.sum).squaredNorm();
        if (d2 < c.best_d2) {
            c.best = i;
            c.best_d2 = d2;
        }
    }
    FeatureCloud out;
    out.points.reserve(cells.size());
    out.times.reserve(cells.size());
    out.rings.reserve(cells.size());
    for (const Cell& c : cells) {
        out.points.push_back(in.points[c.best]);
        out.times.push_back(in.times[c.best]);
        out.rings.push_back(in.rings[c.best]);
    }
    return out;
}

namespace {
/// [rad] the widest run of columns without a return on any ring, round the wrap.
double widestAzimuthGap(const RangeImage& img) {
    std::vector<char> seen(static_cast<std::size_t>(img.cols), 0);
    for (int r = 0; r < img.rows; ++r)
        for (int col = 0; col < img.cols; ++col)
            if (img.point[img.cell(r, col)] >= 0) seen[static_cast<std::size_t>(col)] = 1;
    int widest = 0, run = 0;
    for (int k = 0; k < 2 * img.cols && widest < img.cols; ++k) {  // twice round: wraps
        run = seen[static_cast<std::size_t>(k % img.cols)] ? 0 : run + 1;
        widest = std::max(widest, run);
    }
    return 2 * M_PI * std::min(widest, img.cols) / img.cols;
}
}  // namespace

FrameFeatures extractFeatures(const core::LidarFrame& frame, const OdometryParams& params) {
    FrameFeatures f;
    RangeImage img = projectToRangeImage(frame, params);
    img = labelGround(std::move(img), frame, params);
    img = segmentRangeImage(std::move(img), params, &f.segments);
    f.azimuth_gap = widestAzimuthGap(img);
    const std::vector<float> c = smoothness(img, params.smoothness_signed_sum);
    for (auto l : img.label) {
        f.ground_points += l == kGroundCell;
        f.segmented_points += l > 0;
    }

    // Points next to a depth jump on the far side, and on surfaces nearly parallel to the beam, are
    // unreliable features (LOAM Sec. V-A).
    std::vector<char> blocked(img.range.size(), 0);
    for (int r = 0; r < img.rows; ++r) {
        for (int col = 0; col + 1 < img.cols; ++col) {
            const std::size_t a = img.cell(r, col), b = img.cell(r, col + 1);
            if (img.point[a] < 0 || img.point[b] < 0) continue;
            const float ra = img.range[a], rb = img.range[b];
            if (std::abs(ra - rb) > 0.3f) {
                const int far = ra > rb ? col : col + 1;
                const int dir = ra > rb ? -1 : 1;
                for (int k = 0; k < kNeighbours; ++k) {
                    const int cc = far + dir * k;
                    if (cc >= 0 && cc < img.cols) blocked[img.cell(r, cc)] = 1;
                }
            }
        }
    }
    if (params.parallel_beam_ratio > 0) {
        const auto ratio = static_cast<float>(params.parallel_beam_ratio);
        for (int r = 0; r < img.rows; ++r) {
            for (int col = 1; col + 1 < img.cols; ++col) {
                const std::size_t a = img.cell(r, col - 1), k = img.cell(r, col),
                                  b = img.cell(r, col + 1);
                if (img.point[a] < 0 || img.point[k] < 0 || img.point[b] < 0) continue;
                const float rk = img.range[k];
                if (std::abs(img.range[a] - rk) > ratio * rk &&
                    std::abs(img.range[b] - rk) > ratio * rk)
                    blocked[k] = 1;
            }
        }
    }

    const int sector_cols = img.cols / params.num_sectors;
    const float edge_thr = static_cast<float>(params.edge_threshold);
    const float surf_thr = static_cast<float>(params.surf_threshold);
    std::vector<std::size_t> cand;
    FeatureCloud planar_all, planar_ground_all;
    for (FeatureCloud* fc : {&planar_all, &planar_ground_all}) {  // most points are planar
        fc->points.reserve(frame.points.size());
        fc->times.reserve(frame.points.size());
        fc->rings.reserve(frame.points.size());
    }
    for (int r = 0; r < img.rows; ++r) {
        for (int s = 0; s < params.num_sectors; ++s) {
            cand.clear();
            for (int col = s * sector_cols; col < (s + 1) * sector_cols; ++col) {
                const std::size_t k = img.cell(r, col);
                if (c[k] >= 0) cand.push_back(k);
            }
            std::sort(cand.begin(), cand.end(), [&](std::size_t a, std::size_t b) {
                return c[a] > c[b];
            });
            int n_edges = 0;
            std::vector<char> picked_near(static_cast<std::size_t>(img.cols), 0);
            for (auto k : cand) {
                if (n_edges >= params.edges_per_sector || c[k] <= edge_thr) break;
                if (img.label[k] == kGroundCell || blocked[k]) continue;
                const int col = static_cast<int>(k % static_cast<std::size_t>(img.cols));
                if (picked_near[static_cast<std::size_t>(col)]) continue;
                const auto& p = frame.points[static_cast<std::size_t>(img.point[k])];
                if (n_edges < params.sharp_edges_per_sector) f.sharp_edges.add(p);
                f.edges.add(p);
                ++n_edges;
                for (int d = -kNeighbours; d <= kNeighbours; ++d)  // spread the features
                    if (col + d >= 0 && col + d < img.cols)
                        picked_near[static_cast<std::size_t>(col + d)] = 1;
            }
            int n_flat = 0;
            std::fill(picked_near.begin(), picked_near.end(), 0);
            for (auto it = cand.rbegin(); it != cand.rend() && n_flat < params.flat_per_sector;
                 ++it) {
                const std::size_t k = *it;
                if (c[k] >= surf_thr) break;
                if (img.label[k] != kGroundCell || blocked[k]) continue;
                const int col = static_cast<int>(k % static_cast<std::size_t>(img.cols));
                if (picked_near[static_cast<std::size_t>(col)]) continue;
                f.flat_ground.add(frame.points[static_cast<std::size_t>(img.point[k])]);
                ++n_flat;
                for (int d = -kNeighbours; d <= kNeighbours; ++d)
                    if (col + d >= 0 && col + d < img.cols)
                        picked_near[static_cast<std::size_t>(col + d)] = 1;
            }
            for (auto k : cand) {
                if (c[k] >= surf_thr || blocked[k]) continue;
                const auto& p = frame.points[static_cast<std::size_t>(img.point[k])];
                planar_all.add(p);
                if (img.label[k] == kGroundCell) planar_ground_all.add(p);
            }
        }
    }
    // f_p is voxelised (LeGO-LOAM downsamples the less-flat set): one point per voxel.
    f.planar = thinToVoxels(planar_all, params.planar_voxel);
    f.planar_ground = std::move(planar_ground_all);  // dense: plane blocks need neighbouring rings
    return f;
}

}  // namespace coopmap::localmap
