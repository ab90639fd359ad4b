// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/refine.h"

#include <gtest/gtest.h>

#include <random>

#include "coopmap/viewer/frame_analysis.h"
#include "review_fixture.h"

namespace {
using namespace coopmap::viewer;
using mrpt::poses::CPose2D;

/// Walls of a room corner with a pillar, sampled every 2 cm, with noise.
std::vector<Eigen::Vector2d> room(std::mt19937& rng) {
    std::normal_distribution<double> n(0, 0.005);
    std::vector<Eigen::Vector2d> p;
    for (double t = 0; t < 6; t += 0.02) {
        p.emplace_back(t, -2 + n(rng));
        p.emplace_back(-1 + n(rng), -2 + t);
        if (t < 1) {
            p.emplace_back(2 + t, 1 + n(rng));
            p.emplace_back(2 + n(rng), 1 + t);
        }
    }
    return p;
}

TEST(RefineTransform, RecoversAKnownTransformFromANudgedStart) {
    std::mt19937 rng(3);
    const auto a = room(rng);
    const CPose2D truth(0.4, -0.2, 0.1);  // T_a_b
    std::vector<Eigen::Vector2d> b;
    for (const auto& p : room(rng)) {  // the same room seen from B's frame
        const auto q = (-truth).composePoint(mrpt::math::TPoint2D(p.x(), p.y()));
        b.emplace_back(q.x, q.y);
    }
    coopmap::similarity::IcpEvalParams params;
    const auto r = refineTransform(a, b, CPose2D(0.55, -0.05, 0.05), params);
    EXPECT_LT(r.T_a_b.distanceTo(truth), 0.02);
    EXPECT_NEAR(r.T_a_b.phi(), truth.phi(), 0.005);
    EXPECT_LT(r.score, 1e-3);
    EXPECT_GT(r.matched_fraction, 0.9);
    EXPECT_THROW((void)refineTransform({}, b, CPose2D(), params), std::invalid_argument);
}

TEST(SubmapPoints2D, IsTheCentreFramesPointsPlusItsNeighbours) {
    const auto robot = loadRobot(test::reviewFixture() / "a.localmap", 10);
    coopmap::apps::AllParams params;
    ASSERT_GE(robot.keyframes.size(), 5u);
    const auto centre = analyzeKeyframe(robot.keyframes[2], params);
    const auto only = submapPoints2D(robot, 2, 0, params);
    ASSERT_EQ(only.size(), centre.descriptor.points.size());
    for (std::size_t i = 0; i < only.size(); ++i)
        EXPECT_LT((only[i] - centre.descriptor.points[i]).norm(), 1e-9);
    EXPECT_GT(submapPoints2D(robot, 2, 2, params).size(), only.size());
    EXPECT_TRUE(submapPoints2D(robot, -1, 2, params).empty());
}

}  // namespace
