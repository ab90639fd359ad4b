// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/similarity/descriptor.h"

#include <coopmap/registration/voxel_filter_2d.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace coopmap::similarity {
using features::Feature;
using features::FeatureType;

int DistributionGrid::at(int row, int col) const {
    const std::uint32_t bit = 1u << (row * kGridSize + col);
    for (int v = 0; v < kGridValues; ++v)
        if (masks[static_cast<std::size_t>(v)] & bit) return v;
    return -1;
}

DistributionGrid DistributionGrid::rotated(int quarter_turns) const {
    const int q = ((quarter_turns % 4) + 4) % 4;
    // A quarter turn CCW about the centre maps cell (row, col) = (y, x) to (x, 4 - y).
    const auto map = [q](int row, int col) {
        for (int k = 0; k < q; ++k) {
            const int r2 = col, c2 = kGridSize - 1 - row;
            row = r2;
            col = c2;
        }
        return row * kGridSize + col;
    };
    DistributionGrid out;
    for (int v = 0; v < kGridValues; ++v) {
        std::uint32_t m = masks[static_cast<std::size_t>(v)], r = 0;
        for (int b = 0; b < kGridCells; ++b)
            if (m & (1u << b)) r |= 1u << map(b / kGridSize, b % kGridSize);
        out.masks[static_cast<std::size_t>(v)] = r;
    }
    out.main_cell = main_cell < 0 ? -1 : map(main_cell / kGridSize, main_cell % kGridSize);
    return out;
}

namespace {
/// Points spread along the feature's canonical geometry, every `step` metres.
std::vector<Eigen::Vector2d> sampleGeometry(const Feature& f, double step) {
    std::vector<Eigen::Vector2d> out;
    const auto& g = f.canonical;
    if (f.type == FeatureType::a_w || f.type == FeatureType::a_c) {
        if (g.vertices.empty() || g.radius <= 0) return out;
        const Eigen::Vector2d d0 = g.vertices.front() - g.centre;
        const double a0 = std::atan2(d0.y(), d0.x());
        const int n = std::max(2, static_cast<int>(std::ceil(g.radius * g.span / step)) + 1);
        for (int i = 0; i < n; ++i) {
            const double a = a0 + g.span * i / (n - 1);
            out.push_back(g.centre + g.radius * Eigen::Vector2d(std::cos(a), std::sin(a)));
        }
        return out;
    }
    for (std::size_t i = 0; i + 1 < g.vertices.size(); ++i) {
        const Eigen::Vector2d a = g.vertices[i], b = g.vertices[i + 1];
        const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
        for (int k = 0; k < n; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / n));
    }
    if (!g.vertices.empty()) out.push_back(g.vertices.back());
    return out;
}
}  // namespace

DistributionGrid distributionGrid(std::span<const Feature> features, double canonical_size) {
    const double cell = canonical_size / kGridSize;
    // weight[cell][feature]: the feature's points estimated to fall in the cell.
    std::vector<std::map<int, double>> weight(kGridCells);
    for (std::size_t fi = 0; fi < features.size(); ++fi) {
        const auto samples = sampleGeometry(features[fi], 0.05);
        if (samples.empty()) continue;
        const double w = static_cast<double>(std::max(1, features[fi].num_points)) /
                         static_cast<double>(samples.size());
        for (const auto& p : samples) {
            const int col = static_cast<int>(std::floor(p.x() / cell));
            const int row = static_cast<int>(std::floor(p.y() / cell));
            if (col < 0 || row < 0 || col >= kGridSize || row >= kGridSize) continue;
            weight[static_cast<std::size_t>(row * kGridSize + col)][static_cast<int>(fi)] += w;
        }
    }
    DistributionGrid g;
    int largest = -1;
    for (std::size_t fi = 0; fi < features.size(); ++fi)
        if (largest < 0 ||
            features[fi].num_points > features[static_cast<std::size_t>(largest)].num_points)
            largest = static_cast<int>(fi);
    double main_w = 0;
    for (int c = 0; c < kGridCells; ++c) {
        const auto& wc = weight[static_cast<std::size_t>(c)];
        int value = 0;
        double best = 0;
        for (const auto& [fi, w] : wc) {
            if (w > best) {
                best = w;
                value = 1 + static_cast<int>(features[static_cast<std::size_t>(fi)].type);
            }
            if (fi == largest && w > main_w) {
                main_w = w;
                g.main_cell = c;
            }
        }
        g.masks[static_cast<std::size_t>(value)] |= 1u << c;
    }
    return g;
}

KeyframeDescriptor describeKeyframe(int keyframe,
                                    const features::KeyframeFeatures& kf,
                                    std::span<const features::Cluster> clusters,
                                    double canonical_size) {
    KeyframeDescriptor d;
    d.keyframe = keyframe;
    setFeatures(d, kf, canonical_size);
    for (const auto& c : clusters)
        d.points.insert(d.points.end(), c.points.begin(), c.points.end());
    return d;
}

void setFeatures(KeyframeDescriptor& d,
                 const features::KeyframeFeatures& kf,
                 double canonical_size) {
    d.G = kf.G;
    d.relation_kinds = kf.relation_kinds;
    d.grid = distributionGrid(kf.features, canonical_size);
    d.T_canon_sensor = kf.T_canon_sensor;
    d.canonical_size = canonical_size;
}

std::vector<Eigen::Vector2d> neighbourhoodPoints(std::span<const KeyframeDescriptor> seq,
                                                 std::size_t centre,
                                                 int radius,
                                                 double max_distance) {
    const auto& c = seq[centre];
    std::vector<Eigen::Vector2d> out(c.points.begin(), c.points.end());
    if (!c.T_map_sensor) return out;
    const auto r = static_cast<std::size_t>(std::max(0, radius));
    const auto lo = centre >= r ? centre - r : 0;
    const auto hi = std::min(seq.size() - 1, centre + r);
    for (std::size_t k = lo; k <= hi; ++k) {
        if (k == centre || !seq[k].T_map_sensor) continue;
        const mrpt::poses::CPose2D T_c_k = *seq[k].T_map_sensor - *c.T_map_sensor;
        if (std::hypot(T_c_k.x(), T_c_k.y()) > max_distance) continue;
        for (const auto& p : seq[k].points) {
            const auto q = T_c_k.composePoint(mrpt::math::TPoint2D(p.x(), p.y()));
            out.emplace_back(q.x, q.y);
        }
    }
    return out;
}

std::vector<KeyframeDescriptor> describeNeighbourhoods(std::span<const KeyframeDescriptor> seq,
                                                       const DescriptorParams& p,
                                                       const features::ExtractionParams& ep,
                                                       const features::FittingParams& fp) {
    std::vector<KeyframeDescriptor> out(seq.begin(), seq.end());
    if (p.neighbours <= 0) return out;
    for (std::size_t k = 0; k < seq.size(); ++k) {
        const auto pts = neighbourhoodPoints(seq, k, p.neighbours, p.neighbour_distance);
        const auto ext = features::extractClusters2D(pts, ep);
        setFeatures(out[k],
                    features::fitFeatures(ext.clusters, fp, features::Viewpoint::Several),
                    fp.canonical_size);
        auto& np = out[k].neighbourhood_points;
        np.clear();
        for (const auto& c : ext.clusters) np.insert(np.end(), c.points.begin(), c.points.end());
    }
    return out;
}

std::vector<Eigen::Vector2d> submapPoints(std::span<const KeyframeDescriptor> seq,
                                          std::size_t centre,
                                          int radius) {
    std::vector<Eigen::Vector2d> out;
    const auto& c = seq[centre];
    if (!c.T_map_sensor) return out;
    const auto lo =
        centre >= static_cast<std::size_t>(radius) ? centre - static_cast<std::size_t>(radius) : 0;
    const auto hi = std::min(seq.size() - 1, centre + static_cast<std::size_t>(radius));
    for (std::size_t k = lo; k <= hi; ++k) {
        if (!seq[k].T_map_sensor) continue;
        const mrpt::poses::CPose2D T_c_k = *seq[k].T_map_sensor - *c.T_map_sensor;
        for (const auto& p : seq[k].points) {
            const auto q = T_c_k.composePoint(mrpt::math::TPoint2D(p.x(), p.y()));
            out.emplace_back(q.x, q.y);
        }
    }
    return out;
}

std::vector<Eigen::Vector2d> thinnedSubmapPoints(std::span<const KeyframeDescriptor> seq,
                                                 std::size_t centre,
                                                 int radius,
                                                 double voxel) {
    return registration::voxelCentroids(submapPoints(seq, centre, radius), voxel);
}

}  // namespace coopmap::similarity
