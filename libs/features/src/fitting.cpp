// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/features/fitting.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace coopmap::features {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Prefix moments of ordered points: the TLS residual of any run in O(1).
class RunMoments {
public:
    explicit RunMoments(std::span<const Eigen::Vector2d> pts)
        : o_(pts.empty() ? Eigen::Vector2d::Zero() : pts.front()), pre_(pts.size() + 1) {
        for (std::size_t i = 0; i < pts.size(); ++i) {
            const Eigen::Vector2d q = pts[i] - o_;  // centred for precision
            M a = pre_[i];
            a.n += 1;
            a.x += q.x();
            a.y += q.y();
            a.xx += q.x() * q.x();
            a.xy += q.x() * q.y();
            a.yy += q.y() * q.y();
            pre_[i + 1] = a;
        }
    }
    /// Sum of squared orthogonal residuals of points a..b (inclusive) about their TLS line.
    [[nodiscard]] double sse(int a, int b) const {
        const M& u = pre_[static_cast<std::size_t>(b) + 1];
        const M& l = pre_[static_cast<std::size_t>(a)];
        const double k = u.n - l.n, mx = (u.x - l.x) / k, my = (u.y - l.y) / k;
        const double sxx = (u.xx - l.xx) - k * mx * mx, syy = (u.yy - l.yy) - k * my * my;
        const double sxy = (u.xy - l.xy) - k * mx * my;
        const double tr = sxx + syy, det = sxx * syy - sxy * sxy;
        return std::max(0.0, tr / 2 - std::sqrt(std::max(0.0, tr * tr / 4 - det)));
    }
    /// error_l of points a..b.
    [[nodiscard]] double rms(int a, int b) const {
        return b > a ? std::sqrt(sse(a, b) / static_cast<double>(b - a)) : kInf;
    }

private:
    struct M {
        double n = 0, x = 0, y = 0, xx = 0, xy = 0, yy = 0;
    };
    Eigen::Vector2d o_;
    std::vector<M> pre_;
};
}  // namespace

double interiorAngle(const LineFit& a, const LineFit& b) {
    const double c = std::clamp(a.direction.dot(b.direction), -1.0, 1.0);
    return M_PI - std::acos(c);
}

bool convexCorner(const LineFit& into,
                  const LineFit& out_of,
                  const Eigen::Vector2d& foot,
                  const Eigen::Vector2d& viewpoint) {
    const Eigen::Vector2d u = -into.direction, v = out_of.direction;  // the arms from the foot
    const Eigen::Vector2d o = viewpoint - foot;
    const Eigen::Vector2d n_u = v - v.dot(u) * u, n_v = u - u.dot(v) * v;  // towards the inside
    return o.dot(n_u) < 0 && o.dot(n_v) < 0;
}

std::vector<Piece> segmentOrdered(std::span<const Eigen::Vector2d> ordered,
                                  const FittingParams& p) {
    std::vector<Piece> out;
    const int n = static_cast<int>(ordered.size());
    const int m = std::max(2, p.piece_min_points);
    if (n < m) return out;
    const RunMoments mom(ordered);
    const auto at = [&](int i) -> const Eigen::Vector2d& {
        return ordered[static_cast<std::size_t>(i)];
    };
    std::vector<std::pair<int, int>> runs;
    int start = 0;
    for (int i = 1; i <= n; ++i)
        if (i == n || (at(i) - at(i - 1)).norm() > p.segment_gap) {
            if (i - start >= m) runs.emplace_back(start, i - 1);
            start = i;
        }
    for (const auto& [ra, rb] : runs) {
        // Recursive split at the best two-piece split point.
        std::vector<int> br{ra, rb};
        for (std::size_t k = 0; k + 1 < br.size();) {
            const int a = br[k], b = br[k + 1];
            if (mom.rms(a, b) < p.segment_error || b - a + 1 < 2 * m - 1) {
                ++k;
                continue;
            }
            int best_j = -1;
            double best = kInf;
            for (int j = a + m - 1; j <= b - m + 1; ++j) {
                const double e = mom.sse(a, j) + mom.sse(j, b);
                if (e < best) {
                    best = e;
                    best_j = j;
                }
            }
            br.insert(br.begin() + static_cast<std::ptrdiff_t>(k) + 1, best_j);
        }
        // Merge adjacent pieces whose union is straight, best first.
        while (br.size() > 2) {
            int arg = -1;
            double best = p.segment_error;
            for (std::size_t k = 1; k + 1 < br.size(); ++k) {
                const double e = mom.rms(br[k - 1], br[k + 1]);
                if (e < best) {
                    best = e;
                    arg = static_cast<int>(k);
                }
            }
            if (arg < 0) break;
            br.erase(br.begin() + arg);
        }
        // Move each joint by up to two points to where its two pieces fit best.
        for (std::size_t k = 1; k + 1 < br.size(); ++k) {
            const int lo = std::max(br[k - 1] + m - 1, br[k] - 2);
            const int hi = std::min(br[k + 1] - m + 1, br[k] + 2);
            double best = kInf;
            for (int c = lo; c <= hi; ++c) {
                const double e = mom.sse(br[k - 1], c) + mom.sse(c, br[k + 1]);
                if (e < best - 1e-12) {
                    best = e;
                    br[k] = c;
                }
            }
        }
        for (std::size_t k = 0; k + 1 < br.size(); ++k) {
            Piece pc;
            pc.first = br[k];
            pc.last = br[k + 1];
            pc.line = fitLine(ordered.subspan(static_cast<std::size_t>(pc.first),
                                              static_cast<std::size_t>(pc.last - pc.first + 1)));
            out.push_back(pc);
        }
    }
    return out;
}

LineFit fitLine(std::span<const Eigen::Vector2d> pts) {
    LineFit f;
    f.num_points = static_cast<int>(pts.size());
    if (pts.size() < 2) {
        f.error = kInf;
        if (!pts.empty()) f.centroid = f.start = f.end = pts.front();
        return f;
    }
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& q : pts) mean += q;
    mean /= static_cast<double>(pts.size());
    double sxx = 0, sxy = 0, syy = 0;
    for (const auto& q : pts) {
        const Eigen::Vector2d d = q - mean;
        sxx += d.x() * d.x();
        sxy += d.x() * d.y();
        syy += d.y() * d.y();
    }
    // Principal axis of the 2x2 scatter matrix; E is its smaller eigenvalue.
    const double theta = 0.5 * std::atan2(2 * sxy, sxx - syy);
    Eigen::Vector2d dir(std::cos(theta), std::sin(theta));
    const Eigen::Vector2d nrm(-dir.y(), dir.x());
    double E = 0, tmin = kInf, tmax = -kInf;
    for (const auto& q : pts) {
        const Eigen::Vector2d d = q - mean;
        E += std::pow(d.dot(nrm), 2);
        tmin = std::min(tmin, d.dot(dir));
        tmax = std::max(tmax, d.dot(dir));
    }
    if ((pts.back() - pts.front()).dot(dir) < 0) {
        dir = -dir;
        std::swap(tmin, tmax);
        tmin = -tmin;
        tmax = -tmax;
    }
    f.centroid = mean;
    f.direction = dir;
    f.start = mean + tmin * dir;
    f.end = mean + tmax * dir;
    f.error = std::sqrt(E / static_cast<double>(pts.size() - 1));
    return f;
}

CircleFit fitCircle(std::span<const Eigen::Vector2d> pts) {
    CircleFit f;
    f.num_points = static_cast<int>(pts.size());
    if (pts.size() < 3) return f;
    // Kasa: x^2 + y^2 + D x + E y + F = 0 in least squares, on centred coordinates.
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& q : pts) mean += q;
    mean /= static_cast<double>(pts.size());
    Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
    Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
    double scale = 0;
    for (const auto& q : pts) scale = std::max(scale, (q - mean).norm());
    if (scale < 1e-9) return f;
    for (const auto& q : pts) {
        const Eigen::Vector2d d = (q - mean) / scale;
        const Eigen::Vector3d a(d.x(), d.y(), 1.0);
        AtA += a * a.transpose();
        Atb -= a * d.squaredNorm();
    }
    const Eigen::Vector3d s = AtA.ldlt().solve(Atb);
    Eigen::Vector2d c(-s(0) / 2, -s(1) / 2);
    double r2 = c.squaredNorm() - s(2);
    if (!std::isfinite(r2) || r2 <= 0 || c.norm() > 1e4) return f;  // collinear: no circle
    double R = std::sqrt(r2);
    // Gauss-Newton on r_i = |p_i - c| - R (scaled units).
    for (int it = 0; it < 20; ++it) {
        Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
        Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
        for (const auto& q : pts) {
            const Eigen::Vector2d d = (q - mean) / scale - c;
            const double dist = std::max(d.norm(), 1e-12);
            const Eigen::Vector3d J(-d.x() / dist, -d.y() / dist, -1.0);
            const double r = dist - R;
            JtJ += J * J.transpose();
            Jtr += J * r;
        }
        const Eigen::Vector3d step = JtJ.ldlt().solve(-Jtr);
        if (!step.allFinite()) break;
        c += step.head<2>();
        R += step(2);
        if (step.norm() < 1e-10) break;
    }
    R = std::abs(R);
    if (!std::isfinite(R) || R > 1e4) return f;
    f.centre = mean + scale * c;
    f.radius = scale * R;
    double E = 0;
    std::vector<double> ang;
    ang.reserve(pts.size());
    for (const auto& q : pts) {
        E += std::pow((q - f.centre).norm() - f.radius, 2);
        ang.push_back(std::atan2(q.y() - f.centre.y(), q.x() - f.centre.x()));
    }
    f.error = std::sqrt(E / static_cast<double>(pts.size() - 1));
    std::sort(ang.begin(), ang.end());
    double gap = ang.front() + 2 * M_PI - ang.back();
    double start = ang.front();
    for (std::size_t i = 1; i < ang.size(); ++i) {
        if (ang[i] - ang[i - 1] > gap) {
            gap = ang[i] - ang[i - 1];
            start = ang[i];
        }
    }
    f.span = 2 * M_PI - gap;
    f.start_angle = start;
    f.sagitta = f.radius * (1 - std::cos(f.span / 2));
    f.ok = true;
    return f;
}

double sharpness(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    // Eq. 12 by the law of cosines; computed with atan2 of the two edge vectors (same angle,
    // stable near 0 and pi).
    const Eigen::Vector2d u = a - b, v = c - b;
    if (u.squaredNorm() == 0 || v.squaredNorm() == 0) return M_PI;
    return std::abs(std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v)));
}

std::vector<int> bearingOrder(std::span<const Eigen::Vector2d> pts,
                              const Eigen::Vector2d& viewpoint) {
    const auto n = pts.size();
    std::vector<std::pair<double, std::size_t>> b(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector2d d = pts[i] - viewpoint;
        // Ties in bearing (points behind each other): nearer first.
        b[i] = {std::atan2(d.y(), d.x()), i};
    }
    std::sort(b.begin(), b.end(), [&](const auto& x, const auto& y) {
        if (x.first != y.first) return x.first < y.first;
        return (pts[x.second] - viewpoint).squaredNorm() <
               (pts[y.second] - viewpoint).squaredNorm();
    });
    std::size_t first = 0;
    if (n > 1) {
        double gap = b.front().first + 2 * M_PI - b.back().first;
        for (std::size_t i = 1; i < n; ++i) {
            if (b[i].first - b[i - 1].first > gap) {
                gap = b[i].first - b[i - 1].first;
                first = i;
            }
        }
    }
    std::vector<int> out;
    out.reserve(n);
    for (std::size_t k = 0; k < n; ++k) out.push_back(static_cast<int>(b[(first + k) % n].second));
    return out;
}

std::vector<Eigen::Vector2d> orderByBearing(std::span<const Eigen::Vector2d> pts,
                                            const Eigen::Vector2d& viewpoint) {
    std::vector<Eigen::Vector2d> out;
    out.reserve(pts.size());
    for (const int i : bearingOrder(pts, viewpoint))
        out.push_back(pts[static_cast<std::size_t>(i)]);
    return out;
}

double twoSegmentError(std::span<const Eigen::Vector2d> ordered, int min_points) {
    const int n = static_cast<int>(ordered.size());
    const int m = std::max(min_points, 2);
    if (n < 2 * m - 1) return kInf;
    const RunMoments mom(ordered);
    double best = kInf;
    for (int j = m - 1; j <= n - m; ++j) best = std::min(best, mom.sse(0, j) + mom.sse(j, n - 1));
    return std::sqrt(best / static_cast<double>(n - 1));
}

TwoSegmentsFit bestTwoSegments(std::span<const Eigen::Vector2d> ordered, int min_points) {
    TwoSegmentsFit out;
    const int n = static_cast<int>(ordered.size());
    const int m = std::max(min_points, 2);
    if (n < 2 * m - 1) return out;
    const RunMoments mom(ordered);
    double best = kInf;
    int best_j = -1;
    for (int j = m - 1; j <= n - m; ++j) {
        const double e = mom.sse(0, j) + mom.sse(j, n - 1);
        if (e < best) {
            best = e;
            best_j = j;
        }
    }
    const auto j = static_cast<std::size_t>(best_j);
    out.error = std::sqrt(best / static_cast<double>(n - 1));
    out.first = fitLine(ordered.subspan(0, j + 1));
    out.second = fitLine(ordered.subspan(j));
    return out;
}

Eigen::Vector2d intersectLines(const LineFit& a, const LineFit& b) {
    // a.centroid + s a.dir = b.centroid + t b.dir
    const double den = a.direction.x() * b.direction.y() - a.direction.y() * b.direction.x();
    if (std::abs(den) < 1e-9) return 0.5 * (a.end + b.start);
    const Eigen::Vector2d d = b.centroid - a.centroid;
    const double s = (d.x() * b.direction.y() - d.y() * b.direction.x()) / den;
    return a.centroid + s * a.direction;
}

PolylineFit fitPolyline(std::span<const Eigen::Vector2d> ordered, const FittingParams& p) {
    PolylineFit out;
    const int n = static_cast<int>(ordered.size());
    const int m = p.min_segment_points;
    if (n < 2 * m - 1) return out;
    std::vector<double> s(static_cast<std::size_t>(n), 0.0);  // arc length along the points
    for (int i = 1; i < n; ++i)
        s[static_cast<std::size_t>(i)] =
            s[static_cast<std::size_t>(i - 1)] +
            (ordered[static_cast<std::size_t>(i)] - ordered[static_cast<std::size_t>(i - 1)])
                .norm();
    auto at = [&](int i) -> const Eigen::Vector2d& { return ordered[static_cast<std::size_t>(i)]; };
    auto S = [&](int i) { return s[static_cast<std::size_t>(i)]; };

    // Foot candidates: sharpness (eq. 12) in s_thr, the sharpest point of each run.
    std::vector<int> breaks{0};
    int lo = 0, hi = 0;
    int run_best = -1;
    double run_val = kInf;
    for (int i = m - 1; i <= n - m; ++i) {
        while (lo + 1 < i && S(i) - S(lo + 1) >= p.sharpness_span) ++lo;
        hi = std::max(hi, i);
        while (hi < n - 1 && S(hi) - S(i) < p.sharpness_span) ++hi;
        const bool have = S(i) - S(lo) >= p.sharpness_span && S(hi) - S(i) >= p.sharpness_span;
        const double si = have ? sharpness(at(lo), at(i), at(hi)) : M_PI;
        const bool cand = have && si >= p.sharpness_min && si <= p.sharpness_max;
        if (cand && si < run_val) {
            run_val = si;
            run_best = i;
        }
        if (!cand && run_best >= 0) {
            breaks.push_back(run_best);
            run_best = -1;
            run_val = kInf;
        }
    }
    if (run_best >= 0) breaks.push_back(run_best);
    breaks.push_back(n - 1);

    auto segment = [&](int a, int b) {
        return fitLine(
            ordered.subspan(static_cast<std::size_t>(a), static_cast<std::size_t>(b - a + 1)));
    };
    // Merge at breaks that make a too short segment or whose segments do not meet at theta_c;
    // the worst joint goes first, then refit.
    auto mergeBadJoints = [&] {
        while (breaks.size() > 2) {
            std::vector<LineFit> segs;
            for (std::size_t k = 0; k + 1 < breaks.size(); ++k)
                segs.push_back(segment(breaks[k], breaks[k + 1]));
            int worst = -1;
            double worst_score = 0;
            for (std::size_t k = 1; k + 1 < breaks.size(); ++k) {
                const auto& a = segs[k - 1];
                const auto& b = segs[k];
                double score = 0;
                if (a.num_points < m || b.num_points < m) {
                    score = 10.0 + 1.0 / std::min(a.num_points, b.num_points);
                } else {
                    const double ang = interiorAngle(a, b);
                    if (ang < p.polyline_angle_min) score = 1.0 + (p.polyline_angle_min - ang);
                    if (ang > p.polyline_angle_max) score = 1.0 + (ang - p.polyline_angle_max);
                }
                if (score > worst_score) {
                    worst_score = score;
                    worst = static_cast<int>(k);
                }
            }
            if (worst < 0) break;
            breaks.erase(breaks.begin() + worst);
        }
    };
    // Beyond the paper: eq. 12 needs sharpness_span of points on both sides, so a corner close
    // to an end of the cluster (a wall cut by an occlusion shadow) gets no candidate. A segment
    // over segment_error is split at its farthest point (Douglas-Peucker) if both parts can be
    // segments, else up to min_segment_points - 1 stray points at the cluster's end are trimmed.
    // Each interior break moves by up to two points to where the two segments fit best (a
    // sharpness minimum or a farthest point can sit one point off the corner).
    auto sse = [&](int a, int b) {
        const LineFit f = segment(a, b);
        return f.error * f.error * (f.num_points - 1);
    };
    auto refineBreaks = [&] {
        for (std::size_t k = 1; k + 1 < breaks.size(); ++k) {
            const int lo_b = std::max(breaks[k - 1] + m - 1, breaks[k] - 2);
            const int hi_b = std::min(breaks[k + 1] - m + 1, breaks[k] + 2);
            double best = kInf;
            int arg = breaks[k];
            for (int c = lo_b; c <= hi_b; ++c) {
                const double e = sse(breaks[k - 1], c) + sse(c, breaks[k + 1]);
                if (e < best - 1e-12) {
                    best = e;
                    arg = c;
                }
            }
            breaks[k] = arg;
        }
    };
    std::vector<int> tried;
    for (int iter = 0; iter < 4 * n; ++iter) {
        mergeBadJoints();
        refineBreaks();
        bool changed = false;
        for (std::size_t k = 0; k + 1 < breaks.size() && !changed; ++k) {
            const int a = breaks[k], b = breaks[k + 1];
            const LineFit sg = segment(a, b);
            if (sg.error < p.segment_error) continue;
            const Eigen::Vector2d nrm(-sg.direction.y(), sg.direction.x());
            int j = -1;
            double dmax = -1;
            for (int i = a + 1; i < b; ++i) {
                const double d = std::abs((at(i) - sg.centroid).dot(nrm));
                if (d > dmax) {
                    dmax = d;
                    j = i;
                }
            }
            if (j < 0) continue;
            if (j - a >= m - 1 && b - j >= m - 1 &&
                std::find(tried.begin(), tried.end(), j) == tried.end()) {
                tried.push_back(j);
                breaks.insert(breaks.begin() + static_cast<std::ptrdiff_t>(k) + 1, j);
                changed = true;
            } else if (k == 0 && j < m - 1 && j > breaks.front()) {
                breaks.front() = j;
                changed = true;
            } else if (k + 2 == breaks.size() && j > n - m && j < breaks.back()) {
                breaks.back() = j;
                changed = true;
            }
        }
        if (!changed) break;
    }
    mergeBadJoints();
    refineBreaks();
    for (std::size_t k = 0; k + 1 < breaks.size(); ++k)
        out.segments.push_back(segment(breaks[k], breaks[k + 1]));
    double E = 0;
    int cnt = 0;
    bool segs_ok = true;
    for (const auto& sg : out.segments) {
        E += sg.error * sg.error * (sg.num_points - 1);
        cnt += sg.num_points - 1;
        segs_ok = segs_ok && sg.error < p.segment_error && sg.num_points >= m;
    }
    out.error = cnt > 0 ? std::sqrt(E / cnt) : kInf;
    out.vertices.push_back(out.segments.front().start);
    for (std::size_t k = 1; k < out.segments.size(); ++k) {
        const auto& a = out.segments[k - 1];
        const auto& b = out.segments[k];
        out.feet.push_back(intersectLines(a, b));
        out.foot_angles.push_back(interiorAngle(a, b));
        out.vertices.push_back(out.feet.back());
    }
    out.vertices.push_back(out.segments.back().end);
    out.ok = !out.feet.empty() && segs_ok;
    return out;
}

ColumnLegsFit fitColumnLegs(std::span<const Eigen::Vector2d> ordered, const FittingParams& p) {
    ColumnLegsFit out;
    const auto n = ordered.size();
    if (n < 5) return out;  // each leg needs >= 3 points with the foot
    const Eigen::Vector2d a = ordered.front(), b = ordered.back();
    const Eigen::Vector2d chord = b - a;
    const double len = chord.norm();
    if (len < 1e-9) return out;
    const Eigen::Vector2d nrm(-chord.y() / len, chord.x() / len);
    std::size_t f = 2;
    double best = -1;
    for (std::size_t i = 2; i + 2 < n; ++i) {
        const double d = std::abs((ordered[i] - a).dot(nrm));
        if (d > best) {
            best = d;
            f = i;
        }
    }
    out.leg1 = fitLine(ordered.subspan(0, f + 1));
    out.leg2 = fitLine(ordered.subspan(f));
    out.foot = intersectLines(out.leg1, out.leg2);
    out.angle = interiorAngle(out.leg1, out.leg2);
    const double E1 = out.leg1.error * out.leg1.error * (out.leg1.num_points - 1);
    const double E2 = out.leg2.error * out.leg2.error * (out.leg2.num_points - 1);
    out.error = std::sqrt((E1 + E2) / (out.leg1.num_points + out.leg2.num_points - 2));
    out.ok = out.angle >= p.column_angle_min && out.angle <= p.column_angle_max &&
             out.leg1.error < p.column_leg_error && out.leg2.error < p.column_leg_error;
    return out;
}

}  // namespace coopmap::features
