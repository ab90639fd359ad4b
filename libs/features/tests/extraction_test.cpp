// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/features/extraction.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "synthetic_scene.h"

namespace {
using namespace coopmap::features;
using coopmap::core::LidarPoint;
namespace syn = coopmap::features::test;

std::vector<LidarPoint> withoutLowRings(std::vector<LidarPoint> pts, int rings) {
    std::erase_if(pts, [&](const LidarPoint& q) { return q.ring < rings; });
    return pts;
}

TEST(EuclideanClusters, SplitsAtTolerance_ExactChains) {
    std::vector<Eigen::Vector2d> pts;
    for (int i = 0; i < 10; ++i) pts.emplace_back(0.29 * i, 0);         // one chain
    for (int i = 0; i < 10; ++i) pts.emplace_back(0.31 * i, 5);         // ten singletons
    for (int i = 0; i < 10; ++i) pts.emplace_back(0.29 * i - 30, -30);  // far, negative cells
    const auto c = euclideanClusters(pts, 0.3);
    ASSERT_EQ(c.size(), 12u);
    EXPECT_EQ(c[0].size(), 10u);
    for (int k = 1; k <= 10; ++k) EXPECT_EQ(c[static_cast<std::size_t>(k)].size(), 1u);
    EXPECT_EQ(c[11].size(), 10u);
}

TEST(EuclideanClusters, ResultDoesNotDependOnPointOrder) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(-5, 5);
    std::vector<Eigen::Vector2d> pts(400);
    for (auto& p : pts) p = {U(rng), U(rng)};
    auto sizes = [](const std::vector<std::vector<int>>& c) {
        std::vector<std::size_t> s;
        for (const auto& g : c) s.push_back(g.size());
        std::sort(s.begin(), s.end());
        return s;
    };
    const auto a = euclideanClusters(pts, 0.3);
    std::shuffle(pts.begin(), pts.end(), rng);
    EXPECT_EQ(sizes(a), sizes(euclideanClusters(pts, 0.3)));
}

TEST(EuclideanClusters, EdgeCases) {
    EXPECT_TRUE(euclideanClusters({}, 0.3).empty());
    const std::vector<Eigen::Vector2d> one{{1, 1}};
    EXPECT_EQ(euclideanClusters(one, 0.3).size(), 1u);
    EXPECT_THROW((void)euclideanClusters(one, 0.0), std::invalid_argument);
}

TEST(LevelingRotation, TakesUpToZ) {
    const Eigen::Vector3d up = Eigen::Vector3d(0.1, -0.2, 1).normalized();
    EXPECT_TRUE((levelingRotation(up) * up).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
    EXPECT_TRUE(levelingRotation(Eigen::Vector3d::UnitZ()).isApprox(Eigen::Matrix3d::Identity()));
    EXPECT_THROW((void)levelingRotation(Eigen::Vector3d::Zero()), std::invalid_argument);
}

class GroundFitNoise : public testing::TestWithParam<double> {};

TEST_P(GroundFitNoise, RecoversTiltAndHeight_RandomPoses) {
    const double sigma = GetParam();
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> U(-1, 1);
    const auto scene = syn::officeScene();
    for (int trial = 0; trial < 8; ++trial) {
        const double roll = 0.05 * U(rng), pitch = 0.05 * U(rng), h = 0.85 + 0.2 * U(rng);
        const auto f =
            syn::scan3D(scene, {U(rng), U(rng)}, M_PI * U(rng), sigma, rng, h, roll, pitch, 900);
        const auto g = fitGroundPlane(f.points, ExtractionParams{});
        ASSERT_TRUE(g) << "trial " << trial;
        // The floor's normal in the sensor frame is R^T * z.
        const Eigen::Matrix3d R = (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                      .toRotationMatrix();
        const Eigen::Vector3d n_true = R.transpose() * Eigen::Vector3d::UnitZ();
        EXPECT_LT(std::acos(std::min(1.0, g->normal.dot(n_true))), 0.3 * M_PI / 180) << trial;
        EXPECT_NEAR(g->d, h, 0.01 + sigma) << trial;
        EXPECT_LT(g->rms, ExtractionParams{}.ground_inlier_distance) << trial;
    }
}
INSTANTIATE_TEST_SUITE_P(Sigmas, GroundFitNoise, testing::Values(0.0, 0.01, 0.03));

TEST(FitGroundPlane, NulloptWhenGroundTooSparse) {
    std::mt19937 rng(1);
    const auto f = syn::scan3D(syn::officeScene(), {0, 0}, 0, 0.01, rng, 0.85, 0, 0, 900);
    EXPECT_FALSE(fitGroundPlane(withoutLowRings(f.points, 8), ExtractionParams{}));
    EXPECT_FALSE(fitGroundPlane({}, ExtractionParams{}));
}

TEST(FitGroundPlane, NoFloorReturns_NulloptOrTheTruePlane) {
    // A dark floor: the low rings return only from the walls. Their bases stand on the floor,
    // so a plane may still be found, but it must be the true one.
    std::mt19937 rng(2);
    for (int trial = 0; trial < 4; ++trial) {
        const auto f = syn::scan3D(syn::officeScene(),
                                   {0.3 * trial, 0},
                                   trial,
                                   0.01,
                                   rng,
                                   0.85,
                                   0,
                                   0,
                                   900,
                                   50,
                                   /*floor_returns=*/false);
        // Measured: the plane then runs through the wall bases, 6-7 cm above the floor (the
        // inlier band); harmless for eq. 5 (z_min = 0.1 m) and the tilt is right.
        if (const auto g = fitGroundPlane(f.points, ExtractionParams{})) {
            EXPECT_GT(g->normal.z(), std::cos(1.0 * M_PI / 180)) << trial;
            EXPECT_NEAR(g->d, 0.85, 0.08) << trial;
        }
    }
}

TEST(FitGroundPlane, RejectsPlaneWithReturnsBelowIt) {
    // A table top (z = -0.5) with a wall's returns going down to z = -1.2: not the ground.
    std::vector<LidarPoint> pts;
    for (int i = 0; i < 300; ++i) {
        LidarPoint q;
        q.x = static_cast<float>(1 + 0.05 * (i % 20));
        q.y = static_cast<float>(0.05 * (i / 20));
        q.z = -0.5f;
        pts.push_back(q);
    }
    for (int i = 0; i < 150; ++i) {
        LidarPoint q;
        q.x = 3;
        q.y = static_cast<float>(-1 + 0.1 * (i % 15));
        q.z = static_cast<float>(-0.55 - 0.065 * (i / 15));
        pts.push_back(q);
    }
    // Tilt limited to 5 deg so that only the "nothing below the floor" rule can reject it.
    const double tilt = 5 * M_PI / 180;
    EXPECT_FALSE(fitGroundPlane(pts, ExtractionParams{.ground_max_tilt = tilt}));
    const auto g =
        fitGroundPlane(pts, ExtractionParams{.ground_max_tilt = tilt, .ground_max_below = 1.0});
    ASSERT_TRUE(g);
    EXPECT_NEAR(g->d, 0.5, 0.03);  // the wall returns at -0.55 m are inside the band
}

TEST(ExtractClusters, ReportsFallback_NoGroundAndGravity) {
    std::mt19937 rng(4);
    const double pitch = 0.1;
    auto f = syn::scan3D(syn::officeScene(), {0, 0}, 0, 0.0, rng, 0.85, 0, pitch, 900);
    const auto pts = withoutLowRings(f.points, 8);
    const auto none = extractClusters(pts, ExtractionParams{});
    EXPECT_EQ(none.ground_status, GroundStatus::NoCorrection);
    EXPECT_TRUE(none.R_calib.isIdentity());
    const Eigen::Vector3d up(-std::sin(pitch), 0, std::cos(pitch));  // R^T z for a pitch
    const auto grav = extractClusters(pts, ExtractionParams{}, up);
    EXPECT_EQ(grav.ground_status, GroundStatus::GravityFallback);
    EXPECT_TRUE((grav.R_calib * up).isApprox(Eigen::Vector3d::UnitZ(), 1e-9));
    EXPECT_DOUBLE_EQ(grav.ground.d, ExtractionParams{}.sensor_height);
    EXPECT_FALSE(grav.clusters.empty());
    EXPECT_STREQ(toString(grav.ground_status), "gravity");
}

TEST(ExtractClusters, DropsClutterUnderHmin_KeepsTallObjects) {
    syn::Scene s;
    s.columns.push_back({{3, 0}, 0.4, 0.8});   // bin: 0.8 m < H_min
    s.columns.push_back({{0, 3}, 0.4, 1.3});   // tall enough
    s.columns.push_back({{-3, 0}, 0.4, 3.0});  // column
    s.ceiling = 0;
    std::mt19937 rng(5);
    const auto f = syn::scan3D(s, {0, 0}, 0, 0.01, rng);
    for (const bool per_voxel : {true, false}) {
        const auto r =
            extractClusters(f.points, ExtractionParams{.voxel_h_min = per_voxel ? 0.9 : 0.0});
        EXPECT_EQ(r.ground_status, GroundStatus::Fitted);
        EXPECT_EQ(r.counts.clusters_low, per_voxel ? 0 : 1);  // per voxel: gone before clustering
        EXPECT_EQ(r.counts.voxels_low > 0, per_voxel);
        ASSERT_EQ(r.clusters.size(), 2u);
        for (const auto& c : r.clusters) {
            EXPECT_GT(c.max_height, 1.0);
            Eigen::Vector2d m = Eigen::Vector2d::Zero();
            for (const auto& q : c.points) m += q;
            m /= static_cast<double>(c.points.size());
            EXPECT_GT(m.norm(), 2.4);
            EXPECT_GT((m - Eigen::Vector2d(3, 0)).norm(), 1.0) << "the bin was kept";
        }
    }
}

TEST(ExtractClusters, ClutterAgainstAWallLeavesTheWallsCluster) {
    // A 0.7 m bin 0.02 m in front of a 3 m wall joins the wall's cluster; with H_min per
    // voxel its voxels are dropped and the wall's cluster is a straight line again.
    syn::Scene s;
    s.walls.push_back({{4, -2}, {4, 2}});
    s.columns.push_back({{3.85, 0.3}, 0.2, 0.7});
    s.ceiling = 0;
    std::mt19937 rng(8);
    const auto f = syn::scan3D(s, {0, 0}, 0, 0.01, rng);
    const auto offWall = [](const Cluster& c) {
        double d = 0;
        for (const auto& q : c.points) d = std::max(d, std::abs(q.x() - 4));
        return d;
    };
    const auto paper = extractClusters(f.points, ExtractionParams{.voxel_h_min = 0});
    ASSERT_EQ(paper.clusters.size(), 1u);
    EXPECT_GT(offWall(paper.clusters[0]), 0.2);  // the bin is in the wall's cluster
    const auto r = extractClusters(f.points, ExtractionParams{});
    ASSERT_EQ(r.clusters.size(), 1u);
    EXPECT_LT(offWall(r.clusters[0]), 0.1);
    EXPECT_GE(r.counts.voxels_low, 3);
}

TEST(ExtractClusters, HeightFilterAndWindow_ExactCounts) {
    // Hand-made points at known heights above a level floor (sensor at 0.85 m): only those with
    // 0.1 < h < 2.5 and |x|,|y| <= 10 survive eq. 5 and 7.
    std::vector<LidarPoint> pts;
    for (int i = 0; i < 200; ++i) {  // floor patch, ring 0 (ground candidates)
        LidarPoint q;
        q.x = static_cast<float>(2 + 0.05 * (i % 20));
        q.y = static_cast<float>(-1 + 0.05 * (i / 20));
        q.z = -0.85f;
        pts.push_back(q);
    }
    auto add = [&](float x, float y, float h) {
        LidarPoint q;
        q.x = x;
        q.y = y;
        q.z = h - 0.85f;
        q.ring = 8;
        pts.push_back(q);
    };
    for (int k = 0; k < 20; ++k) add(5.0f, static_cast<float>(0.1 * k), 1.2f);  // kept
    add(5.0f, 0.0f, 2.6f);                                                      // above z_max
    add(5.0f, 0.0f, 0.05f);                                                     // below z_min
    add(10.5f, 0.0f, 1.2f);                                                     // outside window
    const auto r = extractClusters(pts, ExtractionParams{.min_voxel_returns = 1});
    ASSERT_EQ(r.ground_status, GroundStatus::Fitted);
    EXPECT_NEAR(r.ground.d, 0.85, 1e-5);
    EXPECT_EQ(r.counts.height_kept, 21);
    EXPECT_EQ(r.counts.window_kept, 20);
    ASSERT_EQ(r.clusters.size(), 1u);
    EXPECT_NEAR(r.clusters[0].max_height, 1.2, 1e-5);
    // 20 points 0.1 m apart, y in [0, 1.9]: cells floor((y + 10) / 0.15) = 66..79.
    EXPECT_EQ(r.clusters[0].points.size(), 14u);
    for (const auto& q : r.clusters[0].points) EXPECT_NEAR(q.x(), 5.0, 1e-5);
}

/// A return at (x, y), 0.5 m high, on ring 8.
LidarPoint at(float x, float y) {
    LidarPoint q;
    q.x = x;
    q.y = y;
    q.z = 0.5f;
    q.ring = 8;
    return q;
}

/// A wall at x = 5.05 m of 200 returns per 0.15 m cell (10 cells), plus 3 stray returns in a
/// cell beside it.
std::vector<LidarPoint> wallWithStrayReturns() {
    std::vector<LidarPoint> pts;
    for (int i = 0; i < 2000; ++i) pts.push_back(at(5.05f, static_cast<float>(0.00075 * i)));
    for (int k = 0; k < 3; ++k) pts.push_back(at(5.17f, 0.7f));
    return pts;
}

TEST(ExtractClusters, DropsVoxelsOfFewReturns) {
    const std::vector<LidarPoint> pts = wallWithStrayReturns();
    const ExtractionParams paper{.min_voxel_returns = 1};
    EXPECT_EQ(extractClusters(pts, paper).counts.voxels_2d, 12);  // 1.5 m: 10-11 cells + stray
    const auto r = extractClusters(pts, ExtractionParams{});
    EXPECT_EQ(r.counts.voxels_2d, 11);
    for (const auto& c : r.clusters)
        for (const auto& q : c.points) EXPECT_NEAR(q.x(), 5.05, 1e-5);
}

TEST(ExtractClusters, FewReturnsThresholdFallsWithRange) {
    // A far wall (8.5 m) whose cells get 3 returns each, and 3 stray returns beside a near wall
    // (5 m). With min_voxel_returns_range = 5 m the far cells need ceil(5 x 5 / 8.5) = 3
    // returns and stay; the near stray cell still needs 5 and goes.
    std::vector<LidarPoint> pts = wallWithStrayReturns();
    for (int c = 0; c < 8; ++c)
        for (int k = 0; k < 3; ++k)
            pts.push_back(at(8.55f, static_cast<float>(-2.0 + 0.15 * c + 0.07)));
    ExtractionParams off;
    off.min_voxel_returns_range = 0;
    EXPECT_EQ(extractClusters(pts, off).counts.voxels_2d, 11);  // the near wall only
    ExtractionParams on;
    on.min_voxel_returns_range = 5;
    const auto r = extractClusters(pts, on);
    EXPECT_EQ(r.counts.voxels_2d, 19);  // + the far wall's 8 cells, not the stray cell
    for (const auto& c : r.clusters)
        for (const auto& q : c.points)
            EXPECT_TRUE(std::abs(q.x() - 5.05) < 1e-5 || std::abs(q.x() - 8.55) < 1e-5);
}

TEST(ExtractClusters, DropsOverheadVoxelsOnlyWithAFittedGround) {
    // A wall standing on the floor (returns 0.3-2.4 m high) and the underside of a ceiling
    // beam whose bottom edge reaches into the band (returns at 2.3-2.45 m only).
    std::vector<LidarPoint> pts;
    auto add = [&](float x, float y, float h, int ring) {
        LidarPoint q;
        q.x = x;
        q.y = y;
        q.z = h - 0.85f;
        q.ring = static_cast<std::uint16_t>(ring);
        pts.push_back(q);
    };
    std::vector<LidarPoint> floor;
    for (int i = 0; i < 200; ++i)
        add(static_cast<float>(2 + 0.05 * (i % 20)),
            static_cast<float>(-3 + 0.05 * (i / 20)),
            0,
            0);
    floor.swap(pts);
    for (int i = 0; i < 20; ++i)
        for (int k = 0; k < 8; ++k)  // wall x = 5, y 0-1.5
            add(5.05f, static_cast<float>(0.075 * i), static_cast<float>(0.3 + 0.3 * k), 8);
    for (int i = 0; i < 20; ++i)
        for (int k = 0; k < 4; ++k)  // beam y = 3, x 1-2.5
            add(static_cast<float>(1 + 0.075 * i), 3.05f, static_cast<float>(2.3 + 0.05 * k), 12);
    const ExtractionParams keep_all{.min_voxel_returns = 1, .voxel_max_bottom = 0};
    const ExtractionParams dflt{.min_voxel_returns = 1};
    auto with_floor = pts;
    with_floor.insert(with_floor.end(), floor.begin(), floor.end());
    const auto all = extractClusters(with_floor, keep_all);
    ASSERT_EQ(all.ground_status, GroundStatus::Fitted);
    EXPECT_EQ(all.clusters.size(), 2u);  // wall and beam (beam's tallest point 2.45 > H_min)
    const auto r = extractClusters(with_floor, dflt);
    ASSERT_EQ(r.ground_status, GroundStatus::Fitted);
    ASSERT_EQ(r.clusters.size(), 1u);
    for (const auto& q : r.clusters[0].points) EXPECT_NEAR(q.x(), 5.05, 1e-5);
    EXPECT_EQ(all.counts.voxels_2d - r.counts.voxels_2d, 10);  // the beam's 1.5 m of cells
    // Without a fitted ground the heights are assumed: nothing is dropped.
    const auto none = extractClusters(pts, dflt);
    ASSERT_EQ(none.ground_status, GroundStatus::NoCorrection);
    EXPECT_EQ(none.clusters.size(), 2u);
}

TEST(ExtractClusters, EmptyInput) {
    const auto r = extractClusters({}, ExtractionParams{});
    EXPECT_EQ(r.ground_status, GroundStatus::NoCorrection);
    EXPECT_TRUE(r.clusters.empty());
    EXPECT_EQ(r.counts.input, 0);
    EXPECT_TRUE(extractClusters2D({}, ExtractionParams{}).clusters.empty());
}

TEST(ExtractClusters2D, VoxelisesAndDropsSmallClusters) {
    std::vector<Eigen::Vector2d> pts;
    for (int i = 0; i <= 300; ++i) pts.emplace_back(2.0, -1.5 + 0.01 * i);  // 3 m wall
    pts.emplace_back(-4, -4);                                               // lone return
    pts.emplace_back(std::nan(""), 0);                                      // invalid
    const auto r = extractClusters2D(pts, ExtractionParams{});
    EXPECT_EQ(r.ground_status, GroundStatus::NotApplicable);
    ASSERT_EQ(r.clusters.size(), 1u);
    EXPECT_EQ(r.counts.clusters_small, 1);
    EXPECT_NEAR(static_cast<double>(r.clusters[0].points.size()), 3.0 / 0.15, 1.5);
    EXPECT_TRUE(std::isnan(r.clusters[0].max_height));
}

}  // namespace
