// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/features/keyframe_features.h"

#include <coopmap/features/fitting.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace coopmap::features {
namespace {

/// A short straight end piece of a segmented cluster (piece_min_points .. min_segment_points - 1
/// points) at a corner of a line or polyline: too short to be a segment on its own, it may
/// carry a wall on across a shadow (bridgeCollinear).
struct Stub {
    LineFit line;          ///< in the order of the feature's vertices
    Eigen::Vector2d foot;  ///< its corner with the feature's end segment
    int cluster = -1;      ///< its cluster (a bridged feature's stub may be of a joined one)
    std::vector<int> points;
};

struct Work {
    Feature f;
    std::vector<LineFit> elements;  ///< line-like elements (relations, main line)
    /// Stubs before the first and after the last element, in the order of the vertices.
    std::optional<Stub> stub_front, stub_back;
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

bool lineLike(FeatureType t) {
    return t == FeatureType::l_w || t == FeatureType::p_f || t == FeatureType::p_F;
}

/// All points a feature was fitted to (its cluster's and the bridged ones).
std::vector<Eigen::Vector2d> featurePoints(const Feature& f, std::span<const Cluster> clusters) {
    std::vector<Eigen::Vector2d> out;
    const auto part = [&](int c, const std::vector<int>& idx) {
        const auto& pts = clusters[static_cast<std::size_t>(c)].points;
        for (const int i : idx) out.push_back(pts[static_cast<std::size_t>(i)]);
    };
    part(f.cluster, f.points);
    for (const auto& j : f.joined) part(j.cluster, j.points);
    return out;
}

double distanceToSegment(const Eigen::Vector2d& q,
                         const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
    const Eigen::Vector2d d = b - a;
    const double L2 = d.squaredNorm();
    const double t = L2 > 0 ? std::clamp((q - a).dot(d) / L2, 0.0, 1.0) : 0.0;
    return (a + t * d - q).norm();
}

/// Beyond the paper (doc/features.md, "Bridging"): a wall cut by the shadow of a column (or
/// split into two clusters where a few voxels are missing) gives two line-like features whose
/// facing end segments lie on one line. They are one feature when the union of the two end
/// segments' points fits one line within segment_error, the facing end points are within
/// bridge_max_offset of it, and the gap between them is short (bridge_free_gap, less than a
/// door) or shadowed: no stretch of it longer than bridge_free_gap is left unshadowed by points
/// nearer to the sensor. The end segments are replaced by the union's line; the feet add up.
/// One of the two must be an l_w (two polylines are never bridged), and a polyline whose other
/// segments are no longer than a column's face (column_max_side) is not bridged: its corner is
/// more likely a pier or column against the wall.
void bridgeCollinear(std::vector<Work>& found,
                     std::span<const Cluster> clusters,
                     const FittingParams& p) {
    if (p.bridge_max_gap <= 0) return;
    // Every cluster point, by bearing, as a possible occluder.
    struct Polar {
        double bearing, range;
    };
    std::vector<Polar> polar;
    for (const auto& c : clusters)
        for (const auto& q : c.points) polar.push_back({std::atan2(q.y(), q.x()), q.norm()});
    std::sort(polar.begin(), polar.end(), [](const Polar& a, const Polar& b) {
        return a.bearing < b.bearing;
    });
    const auto wrapPi = [](double a) { return std::remainder(a, 2 * M_PI); };
    // The longest stretch of line L between its points a and b [m] that nothing nearer to the
    // sensor shadows (a door or an opening left unseen, not an occlusion).
    const auto unshadowed =
        [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const LineFit& L) {
            const double ta = std::atan2(a.y(), a.x());
            const double delta = wrapPi(std::atan2(b.y(), b.x()) - ta);
            const Eigen::Vector2d nrm(-L.direction.y(), L.direction.x());
            const double c = L.centroid.dot(nrm);  // the line: q . nrm = c
            const auto onLine = [&](double rel) {
                const Eigen::Vector2d u(std::cos(ta + rel), std::sin(ta + rel));
                const double den = u.dot(nrm);
                return Eigen::Vector2d(std::abs(den) > 1e-9 ? (c / den) * u
                                                            : Eigen::Vector2d(1e9, 1e9));
            };
            const double lo = std::min(0.0, delta), hi = std::max(0.0, delta);
            std::vector<std::pair<double, double>> cover;
            for (const auto& pt : polar) {
                const double rel = wrapPi(pt.bearing - ta);
                const double half = std::atan2(0.1, pt.range);
                if (rel + half < lo || rel - half > hi) continue;
                const double wall = onLine(rel).norm();  // range of the line at this bearing
                if (pt.range > wall - 0.3) continue;
                cover.emplace_back(std::max(lo, rel - half), std::min(hi, rel + half));
            }
            std::sort(cover.begin(), cover.end());
            double longest = 0, reach = lo;
            const auto open = [&](double x0, double x1) {
                longest = std::max(longest, (onLine(x1) - onLine(x0)).norm());
            };
            for (const auto& [x0, x1] : cover) {
                if (x0 > reach) open(reach, x0);
                reach = std::max(reach, x1);
            }
            if (reach < hi) open(reach, hi);
            return longest;
        };
    struct Chain {
        std::vector<LineFit> segs;
        std::vector<Eigen::Vector2d> feet;
        std::vector<Eigen::Vector2d> vertices;
        std::optional<Stub> front, back;
    };
    const auto chainOf = [](const Work& w) {
        Chain c{w.elements, w.f.sensor.feet, w.f.sensor.vertices, w.stub_front, w.stub_back};
        return c;
    };
    const auto flip = [](LineFit& l) {
        std::swap(l.start, l.end);
        l.direction = -l.direction;
    };
    const auto reversed = [&](Chain c) {
        std::reverse(c.segs.begin(), c.segs.end());
        for (auto& l : c.segs) flip(l);
        std::reverse(c.feet.begin(), c.feet.end());
        std::reverse(c.vertices.begin(), c.vertices.end());
        std::swap(c.front, c.back);
        if (c.front) flip(c.front->line);
        if (c.back) flip(c.back->line);
        return c;
    };
    // The chain carried on by its stub at the back (front): the stub is its last (first)
    // segment, its corner a foot.
    const auto extendBack = [](Chain c) {
        const Stub st = *c.back;
        c.back.reset();
        c.segs.push_back(st.line);
        c.feet.push_back(st.foot);
        c.vertices.back() = st.foot;
        c.vertices.push_back(st.line.end);
        return c;
    };
    const auto extendFront = [](Chain c) {
        const Stub st = *c.front;
        c.front.reset();
        c.segs.insert(c.segs.begin(), st.line);
        c.feet.insert(c.feet.begin(), st.foot);
        c.vertices.front() = st.foot;
        c.vertices.insert(c.vertices.begin(), st.line.start);
        return c;
    };
    const auto stubPoints = [&](const Stub& st) {
        std::vector<Eigen::Vector2d> out;
        const auto& pts = clusters[static_cast<std::size_t>(st.cluster)].points;
        for (const int q : st.points) out.push_back(pts[static_cast<std::size_t>(q)]);
        return out;
    };
    // Points of segment k of a chain: the feature's points nearest to it.
    const auto segmentPoints =
        [](const Chain& c, std::span<const Eigen::Vector2d> pts, std::size_t k) {
            std::vector<Eigen::Vector2d> out;
            for (const auto& q : pts) {
                std::size_t best = 0;
                double bd = std::numeric_limits<double>::infinity();
                for (std::size_t s = 0; s + 1 < c.vertices.size(); ++s) {
                    const double d = distanceToSegment(q, c.vertices[s], c.vertices[s + 1]);
                    if (d < bd) {
                        bd = d;
                        best = s;
                    }
                }
                if (best == k) out.push_back(q);
            }
            return out;
        };
    struct Candidate {
        std::size_t a = 0, b = 0;
        Chain merged;
        double gap = std::numeric_limits<double>::infinity();
        std::optional<Stub> stub_a, stub_b;  ///< the stubs the bridge carries on
    };
    for (;;) {
        Candidate best;
        for (std::size_t i = 0; i < found.size(); ++i) {
            if (!lineLike(found[i].f.type)) continue;
            for (std::size_t j = i + 1; j < found.size(); ++j) {
                if (!lineLike(found[j].f.type)) continue;
                // Two polylines are not bridged: the room's walls seen past columns changed
                // from one rotation of the frame to another (FrameRotation.KeepsG_RandomPoses).
                if (!p.bridge_polylines && found[i].f.type != FeatureType::l_w &&
                    found[j].f.type != FeatureType::l_w)
                    continue;
                for (int e = 0; e < 16; ++e) {
                    const int ea = e & 1, eb = (e >> 1) & 1;
                    const bool use_sa = (e >> 2) & 1, use_sb = (e >> 3) & 1;
                    // A ends (last segment) towards B's start (first segment), either
                    // carried on by its stub there (a corner's short next leg).
                    const Chain A0 = ea ? chainOf(found[i]) : reversed(chainOf(found[i]));
                    const Chain B0 = eb ? chainOf(found[j]) : reversed(chainOf(found[j]));
                    if ((use_sa && !A0.back) || (use_sb && !B0.front)) continue;
                    const Chain A = use_sa ? extendBack(A0) : A0;
                    const Chain B = use_sb ? extendFront(B0) : B0;
                    const auto shortLegs = [&](const Chain& c) {
                        for (std::size_t q = 0; q + 1 < c.segs.size(); ++q)
                            if ((c.vertices[q + 1] - c.vertices[q]).norm() <= p.column_max_side)
                                return true;
                        return false;
                    };
                    if (shortLegs(A) || shortLegs(reversed(B))) continue;
                    const LineFit& sa = A.segs.back();
                    const LineFit& sb = B.segs.front();
                    const Eigen::Vector2d va = A.vertices.back(), vb = B.vertices.front();
                    const double gap = (vb - va).norm();
                    if (gap > p.bridge_max_gap || gap >= best.gap) continue;
                    // Cheap tests first: nearly parallel, B beyond A's end and A before B's.
                    const bool stub = std::min(sa.length(), sb.length()) < p.bridge_short_segment;
                    if (!stub &&
                        std::abs(sa.direction.dot(sb.direction)) < std::cos(10 * M_PI / 180))
                        continue;
                    if ((vb - va).dot(sa.direction) < -0.3 || (vb - va).dot(sb.direction) < -0.3)
                        continue;
                    auto u = use_sa
                                 ? stubPoints(*A0.back)
                                 : segmentPoints(
                                       A, featurePoints(found[i].f, clusters), A.segs.size() - 1);
                    const auto ub = use_sb
                                        ? stubPoints(*B0.front)
                                        : segmentPoints(B, featurePoints(found[j].f, clusters), 0);
                    u.insert(u.end(), ub.begin(), ub.end());
                    LineFit L = fitLine(u);
                    if (!(L.error < p.segment_error)) continue;
                    if (L.direction.dot(vb - va) < 0) {
                        L.direction = -L.direction;
                        std::swap(L.start, L.end);
                    }
                    const Eigen::Vector2d nrm(-L.direction.y(), L.direction.x());
                    if (std::abs((va - L.centroid).dot(nrm)) > p.bridge_max_offset ||
                        std::abs((vb - L.centroid).dot(nrm)) > p.bridge_max_offset)
                        continue;
                    if (gap > p.bridge_free_gap && unshadowed(va, vb, L) > p.bridge_free_gap)
                        continue;
                    // The merged chain: A's segments but the last, the union line, B's but
                    // the first; the feet next to the union line move onto it.
                    Chain m;
                    m.segs.assign(A.segs.begin(), A.segs.end() - 1);
                    m.segs.push_back(L);
                    m.segs.insert(m.segs.end(), B.segs.begin() + 1, B.segs.end());
                    m.feet = A.feet;
                    if (!m.feet.empty())
                        m.feet.back() = intersectLines(A.segs[A.segs.size() - 2], L);
                    std::vector<Eigen::Vector2d> bf = B.feet;
                    if (!bf.empty()) bf.front() = intersectLines(L, B.segs[1]);
                    m.feet.insert(m.feet.end(), bf.begin(), bf.end());
                    m.vertices.push_back(A.segs.size() > 1 ? A.vertices.front() : L.start);
                    m.vertices.insert(m.vertices.end(), m.feet.begin(), m.feet.end());
                    m.vertices.push_back(B.segs.size() > 1 ? B.vertices.back() : L.end);
                    m.front = A.front;
                    m.back = B.back;
                    best = {i,
                            j,
                            std::move(m),
                            gap,
                            use_sa ? A0.back : std::nullopt,
                            use_sb ? B0.front : std::nullopt};
                }
            }
        }
        if (!std::isfinite(best.gap)) return;
        Work& A = found[best.a];
        Work B = std::move(found[best.b]);
        found.erase(found.begin() + static_cast<std::ptrdiff_t>(best.b));
        const auto& m = best.merged;
        A.f.type = m.feet.empty()       ? FeatureType::l_w
                   : m.feet.size() == 1 ? FeatureType::p_f
                                        : FeatureType::p_F;
        double E = 0;
        int cnt = 0;
        for (const auto& l : m.segs) {
            E += l.error * l.error * (l.num_points - 1);
            cnt += l.num_points - 1;
        }
        A.f.fit_error = std::sqrt(E / std::max(1, cnt));
        A.f.sensor.vertices = m.vertices;
        A.f.sensor.feet = m.feet;
        A.elements = m.segs;
        A.stub_front = m.front;
        A.stub_back = m.back;
        // The stubs' points join their features (the joint point is in both already).
        const auto takeStub = [](Feature& f, const std::optional<Stub>& st) {
            if (!st) return;
            std::vector<int>* pts = st->cluster == f.cluster ? &f.points : nullptr;
            for (auto& j : f.joined)
                if (!pts && j.cluster == st->cluster) pts = &j.points;
            if (!pts) {
                f.joined.push_back({st->cluster, {}});
                pts = &f.joined.back().points;
            }
            for (const int q : st->points)
                if (std::find(pts->begin(), pts->end(), q) == pts->end()) {
                    pts->push_back(q);
                    ++f.num_points;
                }
        };
        takeStub(A.f, best.stub_a);
        takeStub(B.f, best.stub_b);
        if (B.f.cluster == A.f.cluster)
            A.f.points.insert(A.f.points.end(), B.f.points.begin(), B.f.points.end());
        else
            A.f.joined.push_back({B.f.cluster, B.f.points});
        for (auto& jp : B.f.joined) A.f.joined.push_back(std::move(jp));
        A.f.num_points += B.f.num_points;
        A.f.max_height = std::max(A.f.max_height, B.f.max_height);
    }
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

KeyframeFeatures fitFeatures(std::span<const Cluster> clusters,
                             const FittingParams& p,
                             Viewpoint viewpoint) {
    KeyframeFeatures out;
    std::vector<Work> found;
    struct Pending {
        int cluster;
        std::vector<int> order;                ///< bearing order: indices into the cluster
        std::vector<Eigen::Vector2d> ordered;  ///< the points in that order
        [[nodiscard]] std::vector<int> range(int a, int b) const {
            return {order.begin() + a, order.begin() + b + 1};
        }
        [[nodiscard]] std::vector<int> all() const {
            return range(0, static_cast<int>(order.size()) - 1);
        }
    };
    std::vector<Pending> pending;
    std::vector<bool> has_feature(clusters.size(), false);
    auto add = [&](Feature f, int ci, std::vector<LineFit> elements, std::vector<int> idx) {
        const auto& cl = clusters[static_cast<std::size_t>(ci)];
        f.cluster = ci;
        f.points = std::move(idx);
        f.num_points = static_cast<int>(f.points.size());
        f.max_height = cl.max_height;
        has_feature[static_cast<std::size_t>(ci)] = true;
        found.push_back({std::move(f), std::move(elements), std::nullopt, std::nullopt});
    };
    // A column faces the sensor: a round one is seen from outside, a rectangular one shows the
    // corner nearest to it (beyond the paper: a room corner seen from inside is no column).
    const auto circleFacesSensor = [](const CircleFit& c, std::span<const Eigen::Vector2d> pts) {
        double mean = 0;
        for (const auto& q : pts) mean += q.norm();
        mean /= static_cast<double>(pts.size());
        return c.centre.norm() > c.radius && mean < c.centre.norm();
    };
    const auto diameter = [](std::span<const Eigen::Vector2d> pts) {
        // Two sweeps of farthest points: within a few percent of the diameter.
        Eigen::Vector2d a = pts.front();
        double d = 0;
        for (int sweep = 0; sweep < 2; ++sweep) {
            Eigen::Vector2d far = a;
            d = 0;
            for (const auto& q : pts)
                if ((q - a).norm() > d) {
                    d = (q - a).norm();
                    far = q;
                }
            a = far;
        }
        return d;
    };

    // l_w: error_l below line_error (Table 2). Beyond the paper: with a few cm of range noise
    // a wall's voxel centroids scatter by more than 0.02 m (doc/features.md, "What error_l
    // means"); up to line_noise_error the points are still a line when the best split into
    // two segments does not explain the residual (a bend, a blunt corner or an arc would).
    const auto isLine = [&](const LineFit& l, std::span<const Eigen::Vector2d> pts) {
        if (l.error < p.line_error) return true;
        if (l.error >= p.line_noise_error) return false;
        // Too few points to tell noise from a bend: the paper's threshold alone.
        const double two = twoSegmentError(pts, p.min_segment_points);
        return std::isfinite(two) && two > p.line_split_gain * l.error;
    };

    // Step 1: TLS line on every cluster; error_l below line_error -> l_w.
    for (std::size_t ci = 0; ci < clusters.size(); ++ci) {
        const auto& pts = clusters[ci].points;
        if (pts.size() < 3) continue;
        Pending pc{static_cast<int>(ci), bearingOrder(pts), {}};
        pc.ordered.reserve(pts.size());
        for (const int i : pc.order) pc.ordered.push_back(pts[static_cast<std::size_t>(i)]);
        const LineFit line = fitLine(pc.ordered);
        if (isLine(line, pc.ordered)) {
            add(makeLine(line), static_cast<int>(ci), {line}, pc.all());
        } else {
            pending.push_back(std::move(pc));
        }
    }

    // Step 2: small clusters are column candidates: a_c (circle) or r_c (two legs at theta_thr).
    // Both tests run; when both pass, the lower RMS wins (a rectangle's corner also fits a
    // circle within the paper's lax error_c). Failures go on to Step 4. Beyond the paper: a
    // cluster no wider than column_max_extent is a candidate whatever its point count (with
    // 3 cm noise a 0.8 m column spreads over more than num_thr voxels).
    std::vector<Pending> rest;
    for (auto& pc : pending) {
        const bool small = static_cast<int>(pc.ordered.size()) < p.num_thr;
        if (!small && !(p.column_max_extent > 0 && diameter(pc.ordered) <= p.column_max_extent)) {
            rest.push_back(std::move(pc));
            continue;
        }
        const CircleFit c = fitCircle(pc.ordered);
        // Beyond the paper: with a few cm of noise two segments fit a small arc as well as its
        // circle; the circle still wins when it is within column_circle_ratio of them, or when
        // they meet at a blunt angle (two chords of an arc, not a column's square corner).
        const auto beatsTwoSegments = [&] {
            if (!p.arc_beats_two_segments) return true;
            const TwoSegmentsFit two = bestTwoSegments(pc.ordered, 3);
            if (c.error < p.column_circle_ratio * two.error) return true;
            return p.column_blunt_angle > 0 && std::isfinite(two.error) &&
                   interiorAngle(two.first, two.second) >= p.column_blunt_angle;
        };
        const bool circle_ok =
            c.ok && c.error < p.circle_error && c.error < p.circle_relative_error * c.radius &&
            c.radius >= p.column_radius_min && c.radius <= p.column_radius_max &&
            c.span >= p.column_min_span && circleFacesSensor(c, pc.ordered) && beatsTwoSegments();
        ColumnLegsFit legs = fitColumnLegs(pc.ordered, p);
        legs.ok = legs.ok && convexCorner(legs.leg1, legs.leg2, legs.foot);
        // Beyond the paper: a few stray voxels off the faces (edge returns near the corner)
        // spoil the legs' RMS; points more than 2 x column_leg_error off both legs, at most a
        // fifth of them, are left out and the legs refitted (twice).
        std::vector<Eigen::Vector2d> kept = pc.ordered;
        for (int round = 0; round < 2 && !legs.ok && !circle_ok; ++round) {
            const auto off = [](const LineFit& l, const Eigen::Vector2d& q) {
                return std::abs(
                    (q - l.centroid).dot(Eigen::Vector2d(-l.direction.y(), l.direction.x())));
            };
            std::vector<Eigen::Vector2d> next;
            for (const auto& q : kept)
                if (std::min(off(legs.leg1, q), off(legs.leg2, q)) <= 2 * p.column_leg_error)
                    next.push_back(q);
            if (next.size() == kept.size() || next.size() < 5 ||
                5 * (pc.ordered.size() - next.size()) > pc.ordered.size())
                break;
            kept = std::move(next);
            legs = fitColumnLegs(kept, p);
            legs.ok = legs.ok && convexCorner(legs.leg1, legs.leg2, legs.foot);
        }
        if (circle_ok && (!legs.ok || c.error <= p.column_circle_ratio * legs.error)) {
            add(makeArc(FeatureType::a_c, c), pc.cluster, {}, pc.all());
        } else if (legs.ok) {
            add(makeLegs(legs), pc.cluster, {legs.leg1, legs.leg2}, pc.all());
        } else {
            rest.push_back(std::move(pc));
        }
    }

    const auto arcOk = [&](const CircleFit& c, std::span<const Eigen::Vector2d> pts) {
        return c.ok && c.error < p.circle_error && c.error < p.circle_relative_error * c.radius &&
               c.radius >= p.arc_radius_min && c.radius <= p.arc_radius_max &&
               c.span >= p.arc_min_span && c.sagitta >= p.arc_min_sagitta &&
               (!p.arc_beats_two_segments || c.error < twoSegmentError(pts, p.min_segment_points));
    };
    // A column's two faces inside a larger cluster: a convex corner at theta_thr of two short
    // legs, each within column_leg_error.
    const auto columnCorner = [&](const LineFit& a, const LineFit& b, const Eigen::Vector2d& foot) {
        const double ang = interiorAngle(a, b);
        return ang >= p.column_angle_min && ang <= p.column_angle_max &&
               a.length() <= p.column_max_side && b.length() <= p.column_max_side &&
               a.error < p.column_leg_error && b.error < p.column_leg_error &&
               convexCorner(a, b, foot);
    };

    // Beyond the paper: a cluster that fits no single type (or a polyline with a column's
    // corner in it) is segmented into straight pieces; columns, arcs, polylines and lines are
    // then read off the pieces (doc/features.md, "Segmentation").
    const auto segmentCluster = [&](const Pending& pc) {
        auto pieces = segmentOrdered(pc.ordered, p);
        const std::size_t k = pieces.size();
        if (k == 0) return;
        // The features are kept only if they explain most of the cluster (clutter of many
        // small surfaces gives short straight bits everywhere: it stays noise).
        struct Part {
            Feature f;
            std::vector<LineFit> elements;
            int first, last;
            std::optional<Stub> stub_front, stub_back;
        };
        std::vector<Part> parts;
        const auto addPart = [&](Feature f, std::vector<LineFit> el, int first, int last) {
            parts.push_back({std::move(f), std::move(el), first, last, std::nullopt, std::nullopt});
        };
        enum class Joint { Break, Corner, Smooth };
        std::vector<Joint> joint(k > 0 ? k - 1 : 0, Joint::Break);
        std::vector<Eigen::Vector2d> foot(joint.size());
        for (std::size_t i = 0; i + 1 < k; ++i) {
            const auto& A = pieces[i];
            const auto& B = pieces[i + 1];
            if (A.last != B.first) continue;  // a gap between them
            const double ang = interiorAngle(A.line, B.line);
            foot[i] = intersectLines(A.line, B.line);
            const double off = (foot[i] - pc.ordered[static_cast<std::size_t>(A.last)]).norm();
            if (ang >= p.polyline_angle_min && ang <= p.polyline_angle_max &&
                off <= p.corner_max_gap)
                joint[i] = Joint::Corner;
            else if (ang > p.polyline_angle_max)
                joint[i] = Joint::Smooth;
        }
        std::vector<bool> used(k, false);
        // Columns.
        for (std::size_t i = 0; i + 1 < k; ++i) {
            if (joint[i] != Joint::Corner || used[i] || used[i + 1]) continue;
            const auto& A = pieces[i].line;
            const auto& B = pieces[i + 1].line;
            if (!columnCorner(A, B, foot[i])) continue;
            ColumnLegsFit legs;
            legs.ok = true;
            legs.foot = foot[i];
            legs.leg1 = A;
            legs.leg2 = B;
            legs.angle = interiorAngle(A, B);
            const double E1 = A.error * A.error * (A.num_points - 1);
            const double E2 = B.error * B.error * (B.num_points - 1);
            legs.error = std::sqrt((E1 + E2) / (A.num_points + B.num_points - 2));
            std::size_t lo = i, hi = i + 1;
            // A third face seen at a convex corner belongs to the column too.
            if (lo > 0 && !used[lo - 1] && joint[lo - 1] == Joint::Corner &&
                pieces[lo - 1].line.length() <= p.column_max_side &&
                convexCorner(pieces[lo - 1].line, A, foot[lo - 1]))
                --lo;
            if (hi + 1 < k && !used[hi + 1] && joint[hi] == Joint::Corner &&
                pieces[hi + 1].line.length() <= p.column_max_side &&
                convexCorner(B, pieces[hi + 1].line, foot[hi]))
                ++hi;
            for (std::size_t q = lo; q <= hi; ++q) used[q] = true;
            addPart(makeLegs(legs), {A, B}, pieces[lo].first, pieces[hi].last);
        }
        // Beyond the paper: a gently bent wall arc seen over a few metres fits one straight
        // piece within segment_error, and where it continues a straight wall tangentially
        // (parking's channel) the wall's piece takes the first part of it. A piece that is no
        // line is an arc when its points, extended into its smoothly joined neighbours (at
        // most by its own size, keeping min_segment_points in each), fit one; the largest
        // such extension is taken and the neighbours shrink.
        const auto singlePieceArc = [&](std::size_t a) {
            const auto count = [&](std::size_t q) { return pieces[q].last - pieces[q].first + 1; };
            const int n_a = count(a);
            if (!p.single_piece_arcs || used[a] || n_a < 2 * p.min_segment_points - 1) return false;
            const auto sub = [&](int fa, int fb) {
                return std::span<const Eigen::Vector2d>(pc.ordered)
                    .subspan(static_cast<std::size_t>(fa), static_cast<std::size_t>(fb - fa + 1));
            };
            if (isLine(pieces[a].line, sub(pieces[a].first, pieces[a].last))) return false;
            const auto room = [&](bool left) {
                if (left ? a == 0 : a + 1 >= k) return 0;
                const std::size_t q = left ? a - 1 : a + 1;
                if (used[q] || joint[left ? q : a] != Joint::Smooth) return 0;
                return std::clamp(count(q) - p.min_segment_points, 0, n_a);
            };
            const int max_l = room(true), max_r = room(false);
            int best_l = -1, best_r = -1;
            CircleFit best;
            for (int el = 0; el <= max_l; ++el)
                for (int er = 0; er <= max_r; ++er) {
                    if (best_l >= 0 && el + er <= best_l + best_r) continue;
                    const int fa = pieces[a].first - el, fb = pieces[a].last + er;
                    const auto pts = sub(fa, fb);
                    const CircleFit c = fitCircle(pts);
                    if (!arcOk(c, pts)) continue;
                    best_l = el;
                    best_r = er;
                    best = c;
                }
            if (best_l < 0) return false;
            pieces[a].first -= best_l;
            pieces[a].last += best_r;
            const auto refit = [&](std::size_t q) {
                pieces[q].line = fitLine(sub(pieces[q].first, pieces[q].last));
            };
            if (best_l > 0) {
                pieces[a - 1].last = pieces[a].first;
                refit(a - 1);
            }
            if (best_r > 0) {
                pieces[a + 1].first = pieces[a].last;
                refit(a + 1);
            }
            used[a] = true;
            addPart(makeArc(FeatureType::a_w, best), {}, pieces[a].first, pieces[a].last);
            return true;
        };
        // Arcs: runs of gently bent pieces that fit a wall arc; shrunk from the ends until one
        // fits.
        for (std::size_t i = 0; i < k;) {
            std::size_t j = i;
            while (j + 1 < k && !used[j] && !used[j + 1] && joint[j] == Joint::Smooth) ++j;
            bool done = false;
            for (std::size_t len = j - i + 1; len >= 1 && !done; --len) {
                for (std::size_t a = i; a + len - 1 <= j && !done; ++a) {
                    const std::size_t b = a + len - 1;
                    const int fa = pieces[a].first, fb = pieces[b].last;
                    const auto pts = std::span<const Eigen::Vector2d>(pc.ordered)
                                         .subspan(static_cast<std::size_t>(fa),
                                                  static_cast<std::size_t>(fb - fa + 1));
                    if (len == 1) {
                        if (singlePieceArc(a)) done = true;
                        continue;
                    }
                    const CircleFit c = fitCircle(pts);
                    if (!arcOk(c, pts)) continue;
                    for (std::size_t q = a; q <= b; ++q) used[q] = true;
                    addPart(makeArc(FeatureType::a_w, c), {}, fa, fb);
                    done = true;
                }
            }
            i = j + 1;
        }
        // Lines and polylines: runs of pieces joined at corners.
        for (std::size_t i = 0; i < k;) {
            if (used[i]) {
                ++i;
                continue;
            }
            // Pieces shorter than a polyline segment are only a column's faces.
            const auto big = [&](std::size_t q) {
                return pieces[q].last - pieces[q].first + 1 >= p.min_segment_points;
            };
            if (!big(i)) {
                ++i;
                continue;
            }
            std::size_t j = i;
            while (j + 1 < k && !used[j + 1] && big(j + 1) && joint[j] == Joint::Corner) ++j;
            const std::size_t n_parts = parts.size();
            if (i == j) {
                // Beyond the paper: up to line_end_trim stray points at the piece's ends (a
                // voxel of the next wall at a corner, fewer than a polyline segment) may spoil
                // the noise-aware line test, whose best split then puts a short segment over
                // them; the piece is a line when it passes without them (least trimmed first).
                const auto sub = [&](int fa, int fb) {
                    return std::span<const Eigen::Vector2d>(pc.ordered)
                        .subspan(static_cast<std::size_t>(fa),
                                 static_cast<std::size_t>(fb - fa + 1));
                };
                const int a = pieces[i].first, b = pieces[i].last;
                const int trim = std::clamp(p.line_end_trim, 0, p.min_segment_points - 1);
                bool done = false;
                for (int t = 0; t <= 2 * trim && !done; ++t) {
                    for (int tf = std::max(0, t - trim); tf <= std::min(t, trim) && !done; ++tf) {
                        const int fa = a + tf, fb = b - (t - tf);
                        if (t > 0 && fb - fa + 1 < 2 * p.min_segment_points - 1) continue;
                        const LineFit L = t == 0 ? pieces[i].line : fitLine(sub(fa, fb));
                        if (!isLine(L, sub(fa, fb))) continue;
                        // Only stray points: each trimmed end's outermost point lies more than
                        // 2 x segment_error off the line (not the noise band of the wall).
                        const auto off = [&](int q) {
                            const Eigen::Vector2d nrm(-L.direction.y(), L.direction.x());
                            return std::abs(
                                (pc.ordered[static_cast<std::size_t>(q)] - L.centroid).dot(nrm));
                        };
                        if ((fa > a && off(a) <= 2 * p.segment_error) ||
                            (fb < b && off(b) <= 2 * p.segment_error))
                            continue;
                        addPart(makeLine(L), {L}, fa, fb);
                        done = true;
                    }
                }
            } else {
                PolylineFit pl;
                double E = 0;
                int cnt = 0;
                for (std::size_t q = i; q <= j; ++q) {
                    const auto& L = pieces[q].line;
                    pl.segments.push_back(L);
                    E += L.error * L.error * (L.num_points - 1);
                    cnt += L.num_points - 1;
                }
                pl.error = std::sqrt(E / std::max(1, cnt));
                pl.vertices.push_back(pl.segments.front().start);
                for (std::size_t q = i; q < j; ++q) {
                    pl.feet.push_back(foot[q]);
                    pl.foot_angles.push_back(interiorAngle(pieces[q].line, pieces[q + 1].line));
                    pl.vertices.push_back(foot[q]);
                }
                pl.vertices.push_back(pl.segments.back().end);
                pl.ok = true;
                addPart(makePolyline(pl), pl.segments, pieces[i].first, pieces[j].last);
            }
            // Short pieces at a corner of the run's ends: stubs the bridging may carry on.
            if (parts.size() > n_parts) {
                const auto stubAt = [&](std::size_t q, std::size_t jt) -> std::optional<Stub> {
                    if (used[q] || big(q) || joint[jt] != Joint::Corner ||
                        pieces[q].last - pieces[q].first + 1 < p.piece_min_points)
                        return std::nullopt;
                    return Stub{pieces[q].line,
                                foot[jt],
                                pc.cluster,
                                pc.range(pieces[q].first, pieces[q].last)};
                };
                if (i > 0) parts.back().stub_front = stubAt(i - 1, i - 1);
                if (j + 1 < k) parts.back().stub_back = stubAt(j + 1, j);
            }
            i = j + 1;
        }
        int covered = 0;  // points in straight pieces (features or not)
        for (const auto& pce : pieces)
            if (pce.line.error < p.segment_error) covered += pce.last - pce.first + 1;
        if (covered < p.segment_min_coverage * static_cast<double>(pc.ordered.size())) return;
        for (auto& q : parts) {
            add(std::move(q.f), pc.cluster, std::move(q.elements), pc.range(q.first, q.last));
            found.back().stub_front = std::move(q.stub_front);
            found.back().stub_back = std::move(q.stub_back);
        }
    };

    // Beyond the paper: a wall arc that continues tangentially into straight walls (parking's
    // channel into the hall) is one cluster and fits one circle within error_c, the straight
    // ends included. At each end, the split into a line and the rest's circle with the least
    // squared residuals is taken when the line passes the line test and is at least
    // arc_peel_min_length long, and the rest still passes the a_w tests with an RMS under
    // arc_peel_gain x the whole's (an arc's own end lowers it little).
    const auto peelArc = [&](const Pending& pc, const CircleFit& whole) {
        const int n = static_cast<int>(pc.ordered.size());
        if (p.arc_peel_gain <= 0 || !p.segment_clusters || n < p.num_thr) return false;
        const auto sub = [&](int fa, int fb) {
            return std::span<const Eigen::Vector2d>(pc.ordered)
                .subspan(static_cast<std::size_t>(fa), static_cast<std::size_t>(fb - fa + 1));
        };
        const int m = 2 * p.min_segment_points - 1;  // a line the noise-aware test can judge
        int lo = 0, hi = n - 1;
        CircleFit arc = whole;
        LineFit first, last;
        // The split of one end that minimises the squared residuals of line + circle.
        const auto peel = [&](bool front) {
            const int step = std::max(1, (hi - lo) / 40);
            double best = std::numeric_limits<double>::infinity();
            int arg = -1;
            CircleFit best_c;
            LineFit best_l;
            for (int t = m - 1; t <= (hi - lo) / 2; t += step) {
                const int cut = front ? lo + t : hi - t;
                const auto lp = front ? sub(lo, cut) : sub(cut, hi);
                const auto rp = front ? sub(cut + 1, hi) : sub(lo, cut - 1);
                const LineFit l = fitLine(lp);
                if (l.length() < p.arc_peel_min_length || !isLine(l, lp)) continue;
                const CircleFit c = fitCircle(rp);
                if (!c.ok) continue;
                const double e = l.error * l.error * (l.num_points - 1) +
                                 c.error * c.error * static_cast<double>(rp.size() - 1);
                if (e < best) {
                    best = e;
                    arg = cut;
                    best_c = c;
                    best_l = l;
                }
            }
            if (arg < 0) return false;
            const auto rp = front ? sub(arg + 1, hi) : sub(lo, arg - 1);
            if (!arcOk(best_c, rp) || best_c.error >= p.arc_peel_gain * arc.error) return false;
            arc = best_c;
            (front ? first : last) = best_l;
            (front ? lo : hi) = front ? arg + 1 : arg - 1;
            return true;
        };
        const bool f = peel(true);
        const bool b = peel(false);
        if (!f && !b) return false;
        if (f) add(makeLine(first), pc.cluster, {first}, pc.range(0, lo - 1));
        add(makeArc(FeatureType::a_w, arc), pc.cluster, {}, pc.range(lo, hi));
        if (b) add(makeLine(last), pc.cluster, {last}, pc.range(hi + 1, n - 1));
        return true;
    };

    // Step 3 (main line) is computed below, once all features are known; Step 4 orders points
    // by bearing about the sensor, so it does not need the rotated frame (see doc/features.md).
    // Step 4: remaining clusters: wall arc a_w, else polyline p_f / p_F, else noise.
    for (auto& pc : rest) {
        const CircleFit c = fitCircle(pc.ordered);
        const bool arc_ok = arcOk(c, pc.ordered);
        const PolylineFit pl = fitPolyline(pc.ordered, p);
        bool column_inside = false;
        if (pl.ok && p.segment_clusters)
            for (std::size_t q = 0; q < pl.feet.size(); ++q)
                column_inside =
                    column_inside || columnCorner(pl.segments[q], pl.segments[q + 1], pl.feet[q]);
        // Beyond the paper: a column-sized cluster (Step 2's candidates) that failed the column
        // tests and gives a polyline of legs no longer than a column's face is a round column
        // seen as two chords (two 3-point segments fit a small noisy arc as well as its
        // circle), not a wall corner: a_c when the circle passes Step 2's tests without the
        // comparison with two segments, else noise.
        bool column_sized_corner = false;
        if (pl.ok && !column_inside && !p.column_sized_polylines &&
            (static_cast<int>(pc.ordered.size()) < p.num_thr ||
             (p.column_max_extent > 0 && diameter(pc.ordered) <= p.column_max_extent))) {
            column_sized_corner = true;
            for (const auto& sgm : pl.segments)
                column_sized_corner = column_sized_corner && sgm.length() <= p.column_max_side;
        }
        if (column_sized_corner) {
            if (c.ok && c.error < p.circle_error && c.error < p.circle_relative_error * c.radius &&
                c.radius >= p.column_radius_min && c.radius <= p.column_radius_max &&
                c.span >= p.column_min_span && circleFacesSensor(c, pc.ordered))
                add(makeArc(FeatureType::a_c, c), pc.cluster, {}, pc.all());
        } else if (arc_ok && (!pl.ok || c.error <= pl.error)) {
            if (!peelArc(pc, c)) add(makeArc(FeatureType::a_w, c), pc.cluster, {}, pc.all());
        } else if (pl.ok && !column_inside) {
            add(makePolyline(pl), pc.cluster, pl.segments, pc.all());
        } else if (p.segment_clusters && static_cast<int>(pc.ordered.size()) >= p.num_thr) {
            segmentCluster(pc);  // large clusters only: merged structures are large
        }
    }
    // The shadow test needs one viewpoint: in a cloud gathered from several poses, points
    // nearer to one pose's sensor shadow nothing of what the others saw.
    if (viewpoint == Viewpoint::One) bridgeCollinear(found, clusters, p);
    for (std::size_t ci = 0; ci < clusters.size(); ++ci)
        if (!has_feature[ci]) ++out.noise_clusters;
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
        for (const auto& q : featurePoints(w.f, clusters)) {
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
    KeyframeFeatures out = fitFeatures(ex.clusters, fp, Viewpoint::One);
    out.ground_status = ex.ground_status;
    out.ground = ex.ground;
    out.counts = ex.counts;
    return out;
}

KeyframeFeatures computeFeatures2D(std::span<const Eigen::Vector2d> points,
                                   const ExtractionParams& ep,
                                   const FittingParams& fp) {
    const ExtractionResult ex = extractClusters2D(points, ep);
    KeyframeFeatures out = fitFeatures(ex.clusters, fp, Viewpoint::One);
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
