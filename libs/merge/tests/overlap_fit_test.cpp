// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/merge/overlap_fit.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace {
using coopmap::merge::fitOverlap;
using mrpt::poses::CPose2D;

double yawError(const CPose2D& x, const CPose2D& y) {
    return std::abs(std::remainder(x.phi() - y.phi(), 2 * M_PI));
}

/// B keyframes along an L-shaped path in B's map.
std::vector<CPose2D> pathB() {
    std::vector<CPose2D> v;
    for (int k = 0; k < 20; ++k) v.emplace_back(0.5 * k, 0, 0);
    for (int k = 1; k < 20; ++k) v.emplace_back(9.5, 0.5 * k, M_PI / 2);
    return v;
}

/// RMS over the pairs of how far T puts each B sensor (and its heading) from where the pair's
/// own transform does: what `coopmap eval` measures over the overlap.
std::pair<double, double> errorOverPairs(const CPose2D& T,
                                         const std::vector<CPose2D>& Tk,
                                         const std::vector<CPose2D>& at) {
    double st = 0, sr = 0;
    for (std::size_t k = 0; k < Tk.size(); ++k) {
        st += std::pow((T + at[k]).distanceTo(Tk[k] + at[k]), 2);
        sr += std::pow(yawError(T, Tk[k]), 2);
    }
    const auto n = static_cast<double>(Tk.size());
    return {std::sqrt(st / n), std::sqrt(sr / n)};
}

TEST(FitOverlap, RecoversACommonTransformExactly) {
    const auto at = pathB();
    const CPose2D T(3.0, -2.0, 0.7);
    const std::vector<CPose2D> Tk(at.size(), T);
    const std::vector<double> w(at.size(), 1.0);
    const auto f = fitOverlap(Tk, at, w, 2.0);
    EXPECT_LT(f.T_mapa_mapb.distanceTo(T), 1e-9);
    EXPECT_LT(yawError(f.T_mapa_mapb, T), 1e-9);
    EXPECT_EQ(f.inliers, at.size());
    EXPECT_LT(f.rms, 1e-9);
}

TEST(FitOverlap, SpreadPairsOfADriftingMapGiveTheLeastErrorOverTheOverlap) {
    // B's local map drifts: the transform that puts B's keyframe k right turns by 0.1 deg and
    // slides by 2 cm per keyframe along the path, as a real 2D local map's does.
    const auto at = pathB();
    const CPose2D T0(3.0, -2.0, 0.7);
    std::vector<CPose2D> Tk;
    for (std::size_t k = 0; k < at.size(); ++k) {
        const double s = static_cast<double>(k);
        Tk.push_back(T0 + CPose2D(0.02 * s, -0.01 * s, 0.1 * M_PI / 180 * s));
    }
    const std::vector<double> w(at.size(), 1.0);
    const auto f = fitOverlap(Tk, at, w, 2.0);
    const auto [e_fit, r_fit] = errorOverPairs(f.T_mapa_mapb, Tk, at);
    // Better over the whole overlap than any single pair's transform (one neighbourhood's) ...
    for (const auto& T : Tk) EXPECT_LT(e_fit, errorOverPairs(T, Tk, at).first);
    // ... and a minimum: moving it by 5 cm or 0.3 deg in any direction makes it worse.
    const auto cost = [&](const CPose2D& T) {
        const auto [e, r] = errorOverPairs(T, Tk, at);
        return e * e + 4.0 * r * r;  // anchors 2 m away: 1 rad counts as 2 m
    };
    for (const auto& d : {CPose2D(0.05, 0, 0),
                          CPose2D(-0.05, 0, 0),
                          CPose2D(0, 0.05, 0),
                          CPose2D(0, -0.05, 0),
                          CPose2D(0, 0, 0.005),
                          CPose2D(0, 0, -0.005)})
        EXPECT_GT(cost(d + f.T_mapa_mapb), cost(f.T_mapa_mapb));
    EXPECT_GT(f.rms, 0.01);
    EXPECT_EQ(f.inliers, at.size());  // drift is not an outlier
    for (int k = 0; k < 3; ++k) EXPECT_GT(f.covariance(k, k), 0.0);
}

TEST(FitOverlap, DropsAPairThatSlidToAnotherMinimum) {
    const auto at = pathB();
    const CPose2D T(3.0, -2.0, 0.7);
    std::vector<CPose2D> Tk(at.size(), T);
    Tk[5] = CPose2D(0.8, 0, 0) + T;  // one pair 0.8 m off along a corridor
    const std::vector<double> w(at.size(), 1.0);
    const auto f = fitOverlap(Tk, at, w, 2.0);
    EXPECT_FALSE(f.inlier[5]);
    EXPECT_EQ(f.inliers, at.size() - 1);
    EXPECT_LT(f.T_mapa_mapb.distanceTo(T), 1e-9);
}

TEST(FitOverlap, WeightsPullTowardsTheBetterPairs) {
    const std::vector<CPose2D> at{CPose2D(0, 0, 0), CPose2D(0.1, 0, 0)};
    const std::vector<CPose2D> Tk{CPose2D(0, 0, 0), CPose2D(0.1, 0, 0)};
    const auto f = fitOverlap(Tk, at, std::vector<double>{3.0, 1.0}, 2.0);
    EXPECT_NEAR(f.T_mapa_mapb.x(), 0.025, 1e-9);
}

TEST(FitOverlap, RejectsBadInput) {
    const std::vector<CPose2D> one{CPose2D()};
    EXPECT_THROW((void)fitOverlap({}, {}, {}, 2.0), std::invalid_argument);
    EXPECT_THROW((void)fitOverlap(one, one, std::vector<double>{}, 2.0), std::invalid_argument);
    EXPECT_THROW((void)fitOverlap(one, one, std::vector<double>{0.0}, 2.0), std::invalid_argument);
    EXPECT_THROW((void)fitOverlap(one, one, std::vector<double>{-1.0}, 2.0), std::invalid_argument);
}

}  // namespace
