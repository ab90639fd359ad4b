// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/features/keyframe_features.h"

#include <coopmap/features/fitting.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace coopmap::features {
namespace {

struct Work {
    Feature f;
    std::vector<LineFit> elements;  ///< line-like elements (relations, main line)
};

Feature makeLine(const LineFit& l) {
    Feature f;
    f.type = FeatureType::l_w;
    f.fit_error = l.error;
    f.sensor.vertices = {l.start, l.end};
    return f;
}

Feature makeArc(FeatureType t, const CircleFit& c) {
    Feature f;
    f.type = t;
    f.fit_error = c.error;
    f.sensor.centre = c.centre;
    f.sensor.radius = c.radius;
    f.sensor.span = c.span;
    const double a0 = c.start_angle, a1 = c.start_angle + c.span;
    f.sensor.vertices = {c.centre + c.radius * Eigen::Vector2d(std::cos(a0), std::sin(a0)),
                         c.centre + c.radius * Eigen::Vector2d(std::cos(a1), std::sin(a1))};
    return f;
}

Feature makeLegs(const ColumnLegsFit& l) {
    Feature f;
    f.type = FeatureType::r_c;
    f.fit_error = l.error;
    f.sensor.vertices = {l.leg1.start, l.foot, l.leg2.end};
    f.sensor.feet = {l.foot};
    return f;
}

Feature makePolyline(const PolylineFit& pl) {
    Feature f;
    f.type = pl.feet.size() == 1 ? FeatureType::p_f : FeatureType::p_F;
    f.fit_error = pl.error;
    f.sensor.vertices = pl.vertices;
    f.sensor.feet = pl.feet;
    return f;
}

FeatureGeometry transformed(const FeatureGeometry& g, const mrpt::poses::CPose2D& T) {
    auto tr = [&](const Eigen::Vector2d& q) {
        double x = 0, y = 0;
        T.composePoint(q.x(), q.y(), x, y);
        return Eigen::Vector2d(x, y);
    };
    FeatureGeometry o = g;
    for (auto& v : o.vertices) v = tr(v);
    for (auto& v : o.feet) v = tr(v);
    if (g.radius > 0) o.centre = tr(g.centre);
    return o;
}

/// Direction of a line in (-pi/2, pi/2].
double lineAngle(const Eigen::Vector2d& d) {
    double a = std::atan2(d.y(), d.x());
    if (a > M_PI / 2) a -= M_PI;
    if (a <= -M_PI / 2) a += M_PI;
    return a;
}

}  // namespace

const char* toString(FeatureType t) {
    static constexpr const char* kNames[] = {"l_w", "a_w", "p_f", "p_F", "a_c", "r_c"};
    return kNames[static_cast<int>(t)];
}

const char* toString(Direction d) {
    switch (d) {
        case Direction::Parallel:
            return "parallel";
        case Direction::Perpendicular:
            return "perpendicular";
        case Direction::Oblique:
            return "oblique";
    }
    return "?";
}

double Feature::length() const {
    if (type == FeatureType::a_w || type == FeatureType::a_c) return sensor.radius * sensor.span;
    double L = 0;
    for (std::size_t i = 1; i < sensor.vertices.size(); ++i)
        L += (sensor.vertices[i] - sensor.vertices[i - 1]).norm();
    return L;
}

KeyframeFeatures fitFeatures(std::span<const Cluster> clusters, const FittingParams& p) {
    KeyframeFeatures out;
    std::vector<Work> found;
    struct Pending {
        int cluster;
        std::vector<Eigen::Vector2d> ordered;
    };
    std::vector<Pending> pending;
    auto add = [&](Feature f, int ci, std::vector<LineFit> elements) {
        const auto& cl = clusters[static_cast<std::size_t>(ci)];
        f.cluster = ci;
        f.num_points = static_cast<int>(cl.points.size());
        f.max_height = cl.max_height;
        found.push_back({std::move(f), std::move(elements)});
    };

    // Step 1: TLS line on every cluster; error_l below line_error -> l_w.
    for (std::size_t ci = 0; ci < clusters.size(); ++ci) {
        const auto& pts = clusters[ci].points;
        if (pts.size() < 3) {
            ++out.noise_clusters;
            continue;
        }
        auto ordered = orderByBearing(pts);
        const LineFit line = fitLine(ordered);
        if (line.error < p.line_error) {
            add(makeLine(line), static_cast<int>(ci), {line});
        } else {
            pending.push_back({static_cast<int>(ci), std::move(ordered)});
        }
    }

    // Step 2: small clusters are column candidates: a_c (circle) or r_c (two legs at theta_thr).
    // Both tests run; when both pass, the lower RMS wins (a rectangle's corner also fits a
    // circle within the paper's lax error_c). Failures go on to Step 4.
    std::vector<Pending> rest;
    for (auto& pc : pending) {
        if (static_cast<int>(pc.ordered.size()) >= p.num_thr) {
            rest.push_back(std::move(pc));
            continue;
        }
        const CircleFit c = fitCircle(pc.ordered);
        const bool circle_ok =
            c.ok && c.error < p.circle_error && c.error < p.circle_relative_error * c.radius &&
            c.radius >= p.column_radius_min && c.radius <= p.column_radius_max &&
            c.span >= p.column_min_span &&
            (!p.arc_beats_two_segments || c.error < twoSegmentError(pc.ordered, 3));
        const ColumnLegsFit legs = fitColumnLegs(pc.ordered, p);
        if (circle_ok && (!legs.ok || c.error <= legs.error)) {
            add(makeArc(FeatureType::a_c, c), pc.cluster, {});
        } else if (legs.ok) {
            add(makeLegs(legs), pc.cluster, {legs.leg1, legs.leg2});
        } else {
            rest.push_back(std::move(pc));
        }
    }

    // Step 3 (main line) is computed below, once all features are known; Step 4 orders points
    // by bearing about the sensor, so it does not need the rotated frame (see doc/features.md).
    // Step 4: remaining clusters: wall arc a_w, else polyline p_f / p_F, else noise.
    for (auto& pc : rest) {
        const CircleFit c = fitCircle(pc.ordered);
        const bool arc_ok = c.ok && c.error < p.circle_error &&
                            c.error < p.circle_relative_error * c.radius &&
                            c.radius >= p.arc_radius_min && c.radius <= p.arc_radius_max &&
                            c.span >= p.arc_min_span && c.sagitta >= p.arc_min_sagitta &&
                            (!p.arc_beats_two_segments ||
                             c.error < twoSegmentError(pc.ordered, p.min_segment_points));
        const PolylineFit pl = fitPolyline(pc.ordered, p);
        if (arc_ok && (!pl.ok || c.error <= pl.error)) {
            add(makeArc(FeatureType::a_w, c), pc.cluster, {});
        } else if (pl.ok) {
            add(makePolyline(pl), pc.cluster, pl.segments);
        } else {
            ++out.noise_clusters;
        }
    }
    std::stable_sort(found.begin(), found.end(), [](const Work& a, const Work& b) {
        return a.f.cluster < b.f.cluster;
    });

    // Step 3: main line = the l_w with most points, else the r_c leg with most points.
    int best_pts = -1;
    double best_len = -1;
    for (int pass = 0; pass < 2 && out.main_feature < 0; ++pass) {
        const FeatureType want = pass == 0 ? FeatureType::l_w : FeatureType::r_c;
        for (std::size_t i = 0; i < found.size(); ++i) {
            if (found[i].f.type != want) continue;
            for (std::size_t k = 0; k < found[i].elements.size(); ++k) {
                const auto& e = found[i].elements[k];
                if (e.num_points > best_pts ||
                    (e.num_points == best_pts && e.length() > best_len)) {
                    best_pts = e.num_points;
                    best_len = e.length();
                    out.main_feature = static_cast<int>(i);
                    out.main_segment = static_cast<int>(k);
                }
            }
        }
    }
    double phi = 0;
    if (out.main_feature >= 0) {
        const auto& e = found[static_cast<std::size_t>(out.main_feature)]
                            .elements[static_cast<std::size_t>(out.main_segment)];
        phi = -lineAngle(e.direction);
    }
    // Translate so that the bounding box of the features' points is centred in the square.
    const double cp = std::cos(phi), sp = std::sin(phi);
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector2d hi = -lo;
    for (const auto& w : found) {
        for (const auto& q : clusters[static_cast<std::size_t>(w.f.cluster)].points) {
            const Eigen::Vector2d r(cp * q.x() - sp * q.y(), sp * q.x() + cp * q.y());
            lo = lo.cwiseMin(r);
            hi = hi.cwiseMax(r);
        }
    }
    Eigen::Vector2d t = Eigen::Vector2d::Constant(p.canonical_size / 2);
    if (!found.empty()) t -= 0.5 * (lo + hi);
    out.T_canon_sensor = mrpt::poses::CPose2D(t.x(), t.y(), phi);

    for (auto& w : found) {
        w.f.canonical = transformed(w.f.sensor, out.T_canon_sensor);
        ++out.G[static_cast<std::size_t>(w.f.type)];
    }

    // Direction relations between line elements of different features.
    for (std::size_t i = 0; i < found.size(); ++i) {
        for (std::size_t j = i + 1; j < found.size(); ++j) {
            for (std::size_t a = 0; a < found[i].elements.size(); ++a) {
                for (std::size_t b = 0; b < found[j].elements.size(); ++b) {
                    const double c = std::abs(
                        found[i].elements[a].direction.dot(found[j].elements[b].direction));
                    DirectionRelation r;
                    r.a = static_cast<int>(i);
                    r.b = static_cast<int>(j);
                    r.seg_a = static_cast<int>(a);
                    r.seg_b = static_cast<int>(b);
                    r.angle = std::acos(std::min(1.0, c));
                    r.kind = r.angle <= p.direction_tolerance ? Direction::Parallel
                             : r.angle >= M_PI / 2 - p.direction_tolerance
                                 ? Direction::Perpendicular
                                 : Direction::Oblique;
                    out.relation_kinds |= 1u << static_cast<unsigned>(r.kind);
                    out.relations.push_back(r);
                }
            }
        }
    }
    out.features.reserve(found.size());
    for (auto& w : found) out.features.push_back(std::move(w.f));
    return out;
}

KeyframeFeatures computeFeatures(std::span<const core::LidarPoint> points,
                                 const ExtractionParams& ep,
                                 const FittingParams& fp,
                                 const std::optional<Eigen::Vector3d>& gravity_up) {
    const ExtractionResult ex = extractClusters(points, ep, gravity_up);
    KeyframeFeatures out = fitFeatures(ex.clusters, fp);
    out.ground_status = ex.ground_status;
    out.ground = ex.ground;
    out.counts = ex.counts;
    return out;
}

KeyframeFeatures computeFeatures2D(std::span<const Eigen::Vector2d> points,
                                   const ExtractionParams& ep,
                                   const FittingParams& fp) {
    const ExtractionResult ex = extractClusters2D(points, ep);
    KeyframeFeatures out = fitFeatures(ex.clusters, fp);
    out.ground_status = ex.ground_status;
    out.counts = ex.counts;
    return out;
}

KeyframeFeatures computeFeatures(const core::ScanFrame& scan,
                                 const ExtractionParams& ep,
                                 const FittingParams& fp) {
    const auto pts = scan.points();
    return computeFeatures2D(pts, ep, fp);
}

KeyframeFeatures computeFeatures(const core::Keyframe& kf,
                                 const ExtractionParams& ep,
                                 const FittingParams& fp,
                                 const std::optional<Eigen::Vector3d>& gravity_up) {
    if (const auto* f = std::get_if<core::LidarFrame>(&kf.data))
        return computeFeatures(f->points, ep, fp, gravity_up);
    return computeFeatures(std::get<core::ScanFrame>(kf.data), ep, fp);
}

}  // namespace coopmap::features
