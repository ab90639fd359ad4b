// SPDX-License-Identifier: BSD-3-Clause
// Fitting primitives of paper Sec. III-B.2: lines, circles, the column's two legs, polylines.
#pragma once

#include <coopmap/features/params.h>

#include <Eigen/Core>
#include <limits>
#include <span>
#include <vector>

namespace coopmap::features {

/// Total-least-squares line (orthogonal distances), fitted to a cluster.
struct LineFit {
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    Eigen::Vector2d direction = Eigen::Vector2d::UnitX();  ///< unit; from `start` towards `end`
    Eigen::Vector2d start = Eigen::Vector2d::Zero();       ///< first point projected on the line
    Eigen::Vector2d end = Eigen::Vector2d::Zero();         ///< last point projected on the line
    double error = 0;  ///< [m] error_l = sqrt(E / (n - 1)), E = sum of squared orthogonal distances
    int num_points = 0;

    [[nodiscard]] double length() const { return (end - start).norm(); }
};

/// TLS line through `pts`; `start`/`end` are the projections of the extreme points along the
/// line, `direction` points from the projection of pts.front() side to pts.back() side.
/// Fewer than 2 points: error = +inf.
[[nodiscard]] LineFit fitLine(std::span<const Eigen::Vector2d> pts);

/// Geometric circle fit (Kasa algebraic start, Gauss-Newton on point-to-circle distance).
struct CircleFit {
    bool ok = false;  ///< false: fewer than 3 points or (near-)collinear
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    double radius = 0;       ///< [m]
    double error = 0;        ///< [m] error_c = sqrt(sum (|p - c| - R)^2 / (n - 1))
    double span = 0;         ///< [rad] angular extent of the points seen from the centre
    double sagitta = 0;      ///< [m] bulge of the arc off its chord: R (1 - cos(span / 2))
    double start_angle = 0;  ///< [rad] the arc runs counter-clockwise from here over `span`
    int num_points = 0;
};

/// Circle through `pts` minimising the geometric distance (METHOD_NOTES B, Step 2: preferred to
/// eq. 10's absolute algebraic cost). ok = false for fewer than 3 or (near-)collinear points.
[[nodiscard]] CircleFit fitCircle(std::span<const Eigen::Vector2d> pts);

/// Eq. 12: the angle at `b` of the triangle (a, b, c), in [0, pi] (pi = straight).
[[nodiscard]] double sharpness(const Eigen::Vector2d& a,
                               const Eigen::Vector2d& b,
                               const Eigen::Vector2d& c);

/// The points ordered by bearing about `viewpoint` (the sensor sees a surface in that order),
/// starting after the widest angular gap so that a cluster across +-180 deg stays in one piece.
[[nodiscard]] std::vector<Eigen::Vector2d> orderByBearing(
    std::span<const Eigen::Vector2d> pts,
    const Eigen::Vector2d& viewpoint = Eigen::Vector2d::Zero());

/// The same order as orderByBearing, as indices into `pts`.
[[nodiscard]] std::vector<int> bearingOrder(
    std::span<const Eigen::Vector2d> pts,
    const Eigen::Vector2d& viewpoint = Eigen::Vector2d::Zero());

/// Polyline of ordered points: segments joined at confirmed foot points (eq. 12 and theta_c).
struct PolylineFit {
    bool ok = false;                        ///< >= 1 foot and every segment within segment_error
    std::vector<LineFit> segments;          ///< in order along the points
    std::vector<Eigen::Vector2d> feet;      ///< intersections of adjacent segments
    std::vector<Eigen::Vector2d> vertices;  ///< start, feet..., end
    std::vector<double> foot_angles;        ///< [rad] interior angle at each foot
    double error = 0;                       ///< [m] RMS over all segments
};

/// Sharpness candidates (neighbours `sharpness_span` away along the points, s_i in s_thr), one
/// per run of candidates; TLS segments between them; a candidate is kept as a foot while the
/// adjacent segments meet at theta_c, else the two segments are merged and refitted.
[[nodiscard]] PolylineFit fitPolyline(std::span<const Eigen::Vector2d> ordered,
                                      const FittingParams& p);

/// The two-leg "vertical line" test of a column candidate (Table 1, eq. 11).
struct ColumnLegsFit {
    bool ok = false;  ///< legs meet at theta_thr and each leg is within column_leg_error
    Eigen::Vector2d foot = Eigen::Vector2d::Zero();  ///< intersection of the two legs
    LineFit leg1, leg2;                              ///< leg1 ends at the foot, leg2 starts there
    double angle = 0;                                ///< [rad] interior angle between the legs
    double error = 0;                                ///< [m] RMS over both legs
};

/// Foot = the point farthest from the chord of the ordered points (for a column seen by the
/// sensor, its corner nearest to the sensor, as in Fig. 5); legs = TLS lines on either side.
[[nodiscard]] ColumnLegsFit fitColumnLegs(std::span<const Eigen::Vector2d> ordered,
                                          const FittingParams& p);

/// [m] RMS of the best fit of the ordered points by two TLS segments that share a split point
/// (each >= min_points points), over all split points; +inf if there are too few points. A
/// meaningful arc must fit better than this (a bent wall or a blunt corner does not).
[[nodiscard]] double twoSegmentError(std::span<const Eigen::Vector2d> ordered, int min_points);

/// The best two-segment fit of twoSegmentError: its RMS and the two TLS segments (which share
/// the split point). `error` is +inf (and the segments empty) if there are too few points.
struct TwoSegmentsFit {
    double error = std::numeric_limits<double>::infinity();
    LineFit first, second;
};
[[nodiscard]] TwoSegmentsFit bestTwoSegments(std::span<const Eigen::Vector2d> ordered,
                                             int min_points);

/// One straight piece of a segmentation: ordered points first..last (inclusive).
struct Piece {
    int first = 0, last = 0;
    LineFit line;
};

/// Beyond the paper: split-and-merge segmentation of ordered points into straight pieces.
/// The points are cut where consecutive points are more than segment_gap apart; each run is
/// split recursively at the point that minimises the two parts' squared TLS residuals while a
/// part's RMS is at least segment_error (parts keep >= min_segment_points points); adjacent
/// pieces whose union fits within segment_error are merged again; each joint then moves by up
/// to two points to where its two pieces fit best. Runs of fewer than min_segment_points points
/// give no piece. Adjacent pieces of one run share their joint point.
[[nodiscard]] std::vector<Piece> segmentOrdered(std::span<const Eigen::Vector2d> ordered,
                                                const FittingParams& p);

/// True when the corner of line `into` (ending at `foot`) and line `out_of` (starting there)
/// points towards `viewpoint`: the viewpoint is on the outer side of both faces, as for a
/// column seen from outside (a room corner seen from inside is not convex).
[[nodiscard]] bool convexCorner(const LineFit& into,
                                const LineFit& out_of,
                                const Eigen::Vector2d& foot,
                                const Eigen::Vector2d& viewpoint = Eigen::Vector2d::Zero());

/// Interior angle at the joint of two consecutive lines (pi = straight on), in [0, pi].
[[nodiscard]] double interiorAngle(const LineFit& a, const LineFit& b);

/// Intersection of two lines (point + direction); the midpoint of the points if parallel.
[[nodiscard]] Eigen::Vector2d intersectLines(const LineFit& a, const LineFit& b);

}  // namespace coopmap::features
