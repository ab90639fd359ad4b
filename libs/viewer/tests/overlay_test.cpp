// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/viewer/overlay.h"

#include <gtest/gtest.h>

#include <random>

namespace {
using namespace coopmap::viewer;
using mrpt::poses::CPose2D;
using mrpt::poses::CPose3D;

TEST(MapTransform, RecoversTheTrueRelativePoseOfTheTwoMaps) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-20, 20), yaw(-M_PI, M_PI);
    for (int trial = 0; trial < 50; ++trial) {
        const CPose2D W_mapA(u(rng), u(rng), yaw(rng)), W_mapB(u(rng), u(rng), yaw(rng));
        const CPose2D W_sA(u(rng), u(rng), yaw(rng)), W_sB(u(rng), u(rng), yaw(rng));
        // What the localmaps and match report: sensor poses in their maps, T_a_b between sensors.
        const CPose3D T_mapA_sA(W_sA - W_mapA), T_mapB_sB(W_sB - W_mapB);
        const CPose2D T_a_b = W_sB - W_sA;
        const CPose3D T = mapTransform(T_mapA_sA, T_mapB_sB, T_a_b);
        const CPose2D truth = W_mapB - W_mapA;  // inv(W_mapA) + W_mapB
        EXPECT_NEAR(T.x(), truth.x(), 1e-9) << trial;
        EXPECT_NEAR(T.y(), truth.y(), 1e-9) << trial;
        EXPECT_NEAR(std::remainder(T.yaw() - truth.phi(), 2 * M_PI), 0, 1e-9) << trial;
        // Sensor B lands on sensor B's true place in A's map frame.
        const CPose3D sB_in_A = T + T_mapB_sB;
        EXPECT_NEAR(sB_in_A.x(), (W_sB - W_mapA).x(), 1e-9);
    }
}

TEST(MapTransform, PutsBothSensorsAtTheSameHeight) {
    const CPose3D a(1, 2, 0.3, 0.1, 0, 0), b(-1, 0, -0.2, -0.4, 0, 0);
    const CPose3D T = mapTransform(a, b, CPose2D(0.5, 0, 0));
    EXPECT_NEAR((T + b).z(), a.z(), 1e-12);
}

TEST(Nudged, ZeroIsIdentityAndMovesInASensorFrame) {
    const CPose2D T(1, 2, 0.3);
    const CPose2D same = nudged(T, 0, 0, 0);
    EXPECT_NEAR(same.distanceTo(T), 0, 1e-12);
    const CPose2D n = nudged(T, 0.5, 0, 0);
    EXPECT_NEAR(n.x(), 1.5, 1e-12);
    EXPECT_NEAR(n.y(), 2, 1e-12);
    const CPose2D r = nudged(CPose2D(1, 0, 0), 0, 0, M_PI / 2);  // turned about A's sensor
    EXPECT_NEAR(r.x(), 0, 1e-12);
    EXPECT_NEAR(r.y(), 1, 1e-12);
}

TEST(TransformCloud, MovesAndRecolours) {
    std::vector<coopmap::io::ColoredPoint> pts{{Eigen::Vector3f(1, 0, 0), {1, 2, 3}}};
    const auto out =
        transformCloud(pts, CPose3D(0, 0, 1, M_PI / 2, 0, 0), coopmap::apps::Rgb{9, 8, 7});
    ASSERT_EQ(out.size(), 1u);
    EXPECT_NEAR(out[0].p.x(), 0, 1e-6);
    EXPECT_NEAR(out[0].p.y(), 1, 1e-6);
    EXPECT_NEAR(out[0].p.z(), 1, 1e-6);
    EXPECT_EQ(out[0].rgb, (coopmap::apps::Rgb{9, 8, 7}));
    EXPECT_EQ(transformCloud(pts, CPose3D())[0].rgb, pts[0].rgb);
}

TEST(WithoutGround, DropsTheFloorKeepsTheWalls) {
    std::vector<coopmap::io::ColoredPoint> pts;
    for (int i = 0; i < 100; ++i) pts.push_back({Eigen::Vector3f(float(i), 0, -0.8f), {}});
    for (int i = 0; i < 50; ++i) pts.push_back({Eigen::Vector3f(0, float(i), 0.5f), {}});
    const auto walls = withoutGround(pts);
    ASSERT_EQ(walls.size(), 50u);
    for (const auto& p : walls) EXPECT_FLOAT_EQ(p.p.z(), 0.5f);
}

}  // namespace
