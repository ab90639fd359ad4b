// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/features/fitting.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

namespace {
using namespace coopmap::features;
using V2 = Eigen::Vector2d;

std::vector<V2> segmentPoints(const V2& a, const V2& b, double step) {
    std::vector<V2> v;
    const int n = static_cast<int>(std::round((b - a).norm() / step));
    for (int i = 0; i <= n; ++i) v.push_back(a + (b - a) * (static_cast<double>(i) / n));
    return v;
}

std::vector<V2> polylinePoints(const std::vector<V2>& corners, double step) {
    std::vector<V2> v;
    for (std::size_t k = 1; k < corners.size(); ++k) {
        auto s = segmentPoints(corners[k - 1], corners[k], step);
        v.insert(v.end(), s.begin() + (k == 1 ? 0 : 1), s.end());
    }
    return v;
}

std::vector<V2> arcPoints(const V2& c, double r, double a0, double a1, int n) {
    std::vector<V2> v;
    for (int i = 0; i < n; ++i) {
        const double a = a0 + (a1 - a0) * i / (n - 1);
        v.push_back(c + r * V2(std::cos(a), std::sin(a)));
    }
    return v;
}

void addNoise(std::vector<V2>& v, double sigma, std::mt19937& rng) {
    std::normal_distribution<double> n(0, sigma);
    if (sigma > 0)
        for (auto& q : v) q += V2(n(rng), n(rng));
}

TEST(FitLine, ExactOnNoiselessPoints_AnyDirection) {
    for (double deg : {0.0, 30.0, 90.0, 135.0}) {  // 90: a wall parallel to y
        const double a = deg * M_PI / 180;
        const V2 p0(1, 2), p1 = p0 + 3 * V2(std::cos(a), std::sin(a));
        const auto f = fitLine(segmentPoints(p0, p1, 0.15));
        EXPECT_NEAR(f.error, 0, 1e-12) << deg;
        EXPECT_TRUE(f.start.isApprox(p0, 1e-9)) << deg;
        EXPECT_TRUE(f.end.isApprox(p1, 1e-9)) << deg;
        EXPECT_NEAR(f.direction.dot(V2(std::cos(a), std::sin(a))), 1, 1e-12) << deg;
        EXPECT_NEAR(f.length(), 3, 1e-9);
    }
}

TEST(FitLine, ErrorIsSqrtEOverNMinus1) {
    const std::vector<V2> pts{{0, 0.1}, {1, -0.1}, {2, 0.1}, {3, -0.1}};
    // The TLS line is not exactly y = 0 here; check against the definition directly.
    const auto f = fitLine(pts);
    double E = 0;
    const V2 n(-f.direction.y(), f.direction.x());
    for (const auto& q : pts) E += std::pow((q - f.centroid).dot(n), 2);
    EXPECT_NEAR(f.error, std::sqrt(E / 3), 1e-12);
    EXPECT_LT(f.error, 0.1 * std::sqrt(4.0 / 3) + 1e-12);
}

TEST(FitLine, EdgeCases) {
    EXPECT_TRUE(std::isinf(fitLine({}).error));
    const std::vector<V2> one{{1, 2}};
    EXPECT_TRUE(std::isinf(fitLine(one).error));
    const std::vector<V2> two{{0, 0}, {1, 1}};
    EXPECT_NEAR(fitLine(two).error, 0, 1e-12);
}

class FitLineNoise : public testing::TestWithParam<double> {};
TEST_P(FitLineNoise, ResidualTracksSigma) {
    const double sigma = GetParam();
    std::mt19937 rng(42);
    for (int trial = 0; trial < 50; ++trial) {
        std::uniform_real_distribution<double> U(-M_PI, M_PI);
        const double a = U(rng);
        auto pts = segmentPoints(V2(0, 0), 4 * V2(std::cos(a), std::sin(a)), 0.02);
        std::normal_distribution<double> n(0, sigma);
        const V2 nrm(-std::sin(a), std::cos(a));
        for (auto& q : pts) q += n(rng) * nrm;
        EXPECT_NEAR(fitLine(pts).error, sigma, 0.2 * sigma) << trial;
    }
}
INSTANTIATE_TEST_SUITE_P(Sigmas, FitLineNoise, testing::Values(0.005, 0.01, 0.03));

TEST(FitCircle, ExactOnNoiselessArc) {
    const auto pts = arcPoints(V2(1, -2), 0.4, 0.2, 2.0, 9);
    const auto c = fitCircle(pts);
    ASSERT_TRUE(c.ok);
    EXPECT_TRUE(c.centre.isApprox(V2(1, -2), 1e-9));
    EXPECT_NEAR(c.radius, 0.4, 1e-9);
    EXPECT_NEAR(c.error, 0, 1e-9);
    EXPECT_NEAR(c.span, 1.8, 1e-9);
    EXPECT_NEAR(c.start_angle, 0.2, 1e-9);
    EXPECT_NEAR(c.sagitta, 0.4 * (1 - std::cos(0.9)), 1e-9);
}

TEST(FitCircle, FailsOnCollinearAndTooFew) {
    EXPECT_FALSE(fitCircle(segmentPoints(V2(0, 0), V2(3, 1), 0.15)).ok);
    const std::vector<V2> two{{0, 0}, {1, 0}};
    EXPECT_FALSE(fitCircle(two).ok);
    EXPECT_FALSE(fitCircle({}).ok);
}

class FitCircleNoise : public testing::TestWithParam<double> {};
TEST_P(FitCircleNoise, RecoversRadiusAndCentre) {
    const double sigma = GetParam();
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> U(0, 1);
    for (int trial = 0; trial < 50; ++trial) {
        const double r = 0.3 + 4 * U(rng), a0 = 2 * M_PI * U(rng);
        const V2 c0(U(rng) * 5, U(rng) * 5);
        auto pts = arcPoints(c0, r, a0, a0 + 1.5 + U(rng), 60);
        addNoise(pts, sigma, rng);
        const auto c = fitCircle(pts);
        ASSERT_TRUE(c.ok);
        EXPECT_NEAR(c.radius, r, 0.02 + 10 * sigma * std::sqrt(r)) << trial;
        EXPECT_NEAR(c.error, sigma, 0.3 * sigma + 1e-9) << trial;
    }
}
INSTANTIATE_TEST_SUITE_P(Sigmas, FitCircleNoise, testing::Values(0.0, 0.005, 0.02));

TEST(Sharpness, Eq12Angles) {
    EXPECT_NEAR(sharpness(V2(1, 0), V2(0, 0), V2(0, 1)), M_PI / 2, 1e-12);
    EXPECT_NEAR(sharpness(V2(-1, 0), V2(0, 0), V2(1, 0)), M_PI, 1e-12);
    EXPECT_NEAR(sharpness(V2(1, 0), V2(0, 0), V2(1, std::sqrt(3.0))), M_PI / 3, 1e-12);
    // Law-of-cosines form of eq. 12.
    const V2 a(0.3, 1.2), b(1, 1), c(2.2, 0.1);
    const double Lm = (a - b).norm(), Lp = (c - b).norm(), Ls = (a - c).norm();
    EXPECT_NEAR(
        sharpness(a, b, c), std::acos((Lm * Lm + Lp * Lp - Ls * Ls) / (2 * Lm * Lp)), 1e-12);
}

TEST(OrderByBearing, KeepsClusterAcrossPiInOnePiece) {
    // A wall behind the sensor (x = -3) crossing the +-180 deg bearing.
    auto pts = segmentPoints(V2(-3, -1), V2(-3, 1), 0.1);
    std::mt19937 rng(1);
    auto shuffled = pts;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    const auto o = orderByBearing(shuffled);
    ASSERT_EQ(o.size(), pts.size());
    // Bearing increases counter-clockwise: from y = +1 down to y = -1.
    for (std::size_t i = 1; i < o.size(); ++i) EXPECT_LT(o[i].y(), o[i - 1].y());
}

FittingParams defaults() { return FittingParams{}; }

TEST(FitPolyline, OneFootAtRightAngle_Exact) {
    const auto pts = polylinePoints({V2(0, 2), V2(2, 2), V2(2, 0)}, 0.15);
    const auto pl = fitPolyline(pts, defaults());
    ASSERT_TRUE(pl.ok);
    ASSERT_EQ(pl.feet.size(), 1u);
    EXPECT_TRUE(pl.feet[0].isApprox(V2(2, 2), 1e-9));
    EXPECT_NEAR(pl.foot_angles[0], M_PI / 2, 1e-9);
    EXPECT_NEAR(pl.error, 0, 1e-9);
    ASSERT_EQ(pl.vertices.size(), 3u);
}

TEST(FitPolyline, SeveralFeet_Exact) {
    const std::vector<V2> c{V2(-3, 0), V2(-1, 0), V2(-1, 1), V2(1, 1), V2(1, 0), V2(3, 0)};
    const auto pl = fitPolyline(polylinePoints(c, 0.15), defaults());
    ASSERT_TRUE(pl.ok);
    ASSERT_EQ(pl.feet.size(), 4u);
    for (int k = 0; k < 4; ++k)
        EXPECT_LT(
            (pl.feet[static_cast<std::size_t>(k)] - c[static_cast<std::size_t>(k + 1)]).norm(),
            1e-9);
}

TEST(FitPolyline, CornerNearClusterEndAndStrayEndPoint) {
    // A 0.45 m stub (4 points: eq. 12 cannot look 0.45 m past its corner) and one stray point
    // at the far end: the stub's corner is still a foot (segment split), the stray point is
    // trimmed.
    auto pts = polylinePoints({V2(0, 0.45), V2(0, 0), V2(3, 0), V2(3, 3)}, 0.15);
    pts.emplace_back(3.3, 3.0);
    const auto pl = fitPolyline(pts, defaults());
    ASSERT_TRUE(pl.ok);
    ASSERT_EQ(pl.feet.size(), 2u);
    EXPECT_LT(pl.feet[0].norm(), 1e-9);
    EXPECT_LT((pl.feet[1] - V2(3, 0)).norm(), 1e-9);
    EXPECT_LT(pl.error, 1e-9);
}

TEST(FitPolyline, NoFootOnStraightOrObtuse) {
    EXPECT_FALSE(fitPolyline(segmentPoints(V2(0, 0), V2(4, 0), 0.15), defaults()).ok);
    // 150 deg turn: sharpness is outside 60..120, no foot.
    const auto obtuse = polylinePoints(
        {V2(0, 0), V2(2, 0), V2(2 + 2 * std::cos(M_PI / 6), 2 * std::sin(M_PI / 6))}, 0.15);
    EXPECT_FALSE(fitPolyline(obtuse, defaults()).ok);
    EXPECT_FALSE(fitPolyline({}, defaults()).ok);
}

class FitPolylineNoise : public testing::TestWithParam<double> {};
TEST_P(FitPolylineNoise, CornerFootWithinFewCm) {
    const double sigma = GetParam();
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> U(0, 1);
    for (int trial = 0; trial < 50; ++trial) {
        const double a = (75 + 30 * U(rng)) * M_PI / 180, yaw = 2 * M_PI * U(rng);
        const Eigen::Rotation2Dd R(yaw);
        const V2 foot(U(rng), U(rng));
        const V2 p0 = foot + R * V2(1.5 + U(rng), 0);
        const V2 p2 = foot + R * (V2(std::cos(a), std::sin(a)) * (1.5 + U(rng)));
        auto pts = polylinePoints({p0, foot, p2}, 0.15);
        addNoise(pts, sigma, rng);
        const auto pl = fitPolyline(pts, defaults());
        ASSERT_TRUE(pl.ok) << trial;
        ASSERT_EQ(pl.feet.size(), 1u) << trial;
        EXPECT_LT((pl.feet[0] - foot).norm(), 0.02 + 2 * sigma) << trial;
        EXPECT_NEAR(pl.foot_angles[0], a, 0.02 + 2 * sigma) << trial;
    }
}
INSTANTIATE_TEST_SUITE_P(Sigmas, FitPolylineNoise, testing::Values(0.0, 0.005, 0.01));

TEST(TwoSegmentError, ZeroOnACornerPositiveOnAnArc) {
    const auto corner = polylinePoints({V2(0, 2), V2(0, 0), V2(3, 0)}, 0.15);
    EXPECT_NEAR(twoSegmentError(corner, 4), 0, 1e-9);
    const auto arc = arcPoints(V2(0, 0), 3, 0, M_PI / 3, 25);
    const double e = twoSegmentError(arc, 4);
    // Each 30 deg chord's sagitta is 3 (1 - cos 15 deg) = 0.10 m; the RMS is a fraction of it.
    EXPECT_GT(e, 0.02);
    EXPECT_LT(e, 0.1);
    EXPECT_NEAR(fitCircle(arc).error, 0, 1e-9);
    EXPECT_TRUE(std::isinf(twoSegmentError(segmentPoints(V2(0, 0), V2(0.3, 0), 0.15), 4)));
}

TEST(FitColumnLegs, RightAngleLegs_Exact) {
    const auto pts = polylinePoints({V2(0, 0.5), V2(0, 0), V2(0.5, 0)}, 0.1);
    const auto l = fitColumnLegs(pts, defaults());
    ASSERT_TRUE(l.ok);
    EXPECT_TRUE(l.foot.isApprox(V2(0, 0), 1e-9) || l.foot.norm() < 1e-9);
    EXPECT_NEAR(l.angle, M_PI / 2, 1e-9);
    EXPECT_NEAR(l.error, 0, 1e-9);
}

TEST(FitColumnLegs, RejectsFlatAndAcute) {
    EXPECT_FALSE(fitColumnLegs(segmentPoints(V2(0, 0), V2(1, 0), 0.1), defaults()).ok);
    const auto acute = polylinePoints({V2(0.5, 0.3), V2(0, 0), V2(0.5, 0)}, 0.1);
    EXPECT_FALSE(fitColumnLegs(acute, defaults()).ok);
    const std::vector<V2> four{{0, 0}, {0, 1}, {1, 1}, {1, 0}};
    EXPECT_FALSE(fitColumnLegs(four, defaults()).ok);
}

}  // namespace
