// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/merge/pose_average.h>
#include <gtest/gtest.h>
#include <mrpt/poses/CPose3DQuat.h>
#include <mrpt/poses/Lie/SE.h>

#include <Eigen/Dense>
#include <random>

namespace {
using coopmap::merge::weightedMean;
using mrpt::poses::CPose3D;

double rotationAngle(const CPose3D& a, const CPose3D& b) {
    const mrpt::poses::CPose3DQuat d(a - b);
    return 2 * std::acos(std::min(1.0, std::abs(d.quat().r())));
}

TEST(WeightedMean, OfOnePoseIsThatPose) {
    const CPose3D p(1, -2, 0.5, 2.9, 0.2, -0.1);
    const std::vector<CPose3D> v{p};
    const std::vector<double> w{3.0};
    const auto m = weightedMean(v, w);
    EXPECT_LT(m.distanceTo(p), 1e-12);
    EXPECT_LT(rotationAngle(m, p), 1e-9);
}

TEST(WeightedMean, IsARotationWhereTheEntrywiseMeanIsNot) {
    // Two yaws of +-90 deg: the entry-wise mean of eq. 23 has a zero row (no rotation at all);
    // the mean on SO(3) is yaw 0.
    const std::vector<CPose3D> v{CPose3D(0, 0, 0, M_PI / 2, 0, 0),
                                 CPose3D(2, 0, 0, -M_PI / 2, 0, 0)};
    const std::vector<double> w{1, 1};
    const auto m = weightedMean(v, w);
    EXPECT_NEAR(m.yaw(), 0.0, 1e-9);
    EXPECT_NEAR(m.x(), 1.0, 1e-12);
    EXPECT_NEAR(m.pitch(), 0.0, 1e-9);
    EXPECT_NEAR(m.roll(), 0.0, 1e-9);
}

TEST(WeightedMean, WeightsPullTowardsTheirPose) {
    const std::vector<CPose3D> v{CPose3D(0, 0, 0, 0, 0, 0), CPose3D(1, 0, 0, 0.2, 0, 0)};
    const std::vector<double> w{1, 3};
    const auto m = weightedMean(v, w);
    EXPECT_NEAR(m.x(), 0.75, 1e-12);
    EXPECT_NEAR(
        m.yaw(), 0.15, 1e-3);  // chordal mean, close to the weighted angle for small spreads
}

TEST(WeightedMean, RecoversTheCentreOfNoisySamples) {
    std::mt19937 rng(3);
    std::normal_distribution<double> n(0, 1);
    const CPose3D centre(3, 4, 0.2, 2.0, 0.1, -0.05);
    std::vector<CPose3D> v;
    std::vector<double> w;
    for (int i = 0; i < 400; ++i) {
        mrpt::math::CVectorFixedDouble<6> xi;
        for (int k = 0; k < 3; ++k) xi[k] = 0.05 * n(rng);
        for (int k = 3; k < 6; ++k) xi[k] = 0.02 * n(rng);
        v.push_back(centre + mrpt::poses::Lie::SE<3>::exp(xi));
        w.push_back(1.0);
    }
    const auto m = weightedMean(v, w);
    EXPECT_LT(m.distanceTo(centre), 0.01);
    EXPECT_LT(rotationAngle(m, centre), 0.004);
}

TEST(WeightedMean, IgnoresQuaternionSigns) {
    // Yaw +179 and -179 deg are 2 deg apart: the mean is 180, not 0.
    const std::vector<CPose3D> v{CPose3D(0, 0, 0, M_PI - 0.0175, 0, 0),
                                 CPose3D(0, 0, 0, -M_PI + 0.0175, 0, 0)};
    const std::vector<double> w{1, 1};
    EXPECT_NEAR(std::abs(weightedMean(v, w).yaw()), M_PI, 1e-6);
}

TEST(WeightedMean, BadWeightsThrow) {
    const std::vector<CPose3D> v{CPose3D()};
    EXPECT_THROW((void)weightedMean(v, std::vector<double>{0.0}), std::invalid_argument);
    EXPECT_THROW((void)weightedMean(v, std::vector<double>{-1.0}), std::invalid_argument);
    EXPECT_THROW((void)weightedMean({}, {}), std::invalid_argument);
}

TEST(InverseScoreWeights, AreOneOverTheScoreWithAFloor) {
    const std::vector<double> s{0.5, 0.1, 0.0};
    const auto w = coopmap::merge::inverseScoreWeights(s, 1e-3);
    EXPECT_DOUBLE_EQ(w[0], 2.0);
    EXPECT_DOUBLE_EQ(w[1], 10.0);
    EXPECT_DOUBLE_EQ(w[2], 1000.0);
}

}  // namespace
