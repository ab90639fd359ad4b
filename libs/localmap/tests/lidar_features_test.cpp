// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/localmap/lidar_features.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "lidar_room_impl.h"

namespace coopmap::localmap {
namespace {

core::LidarFrame roomTurn(double sigma = 0.0) {
    return test::castTurn(
        [](double) { return test::planarPose(0, 0.3, 0.2, 0.1, 0, 0); }, 0.0, sigma);
}

TEST(ProjectToRangeImage, OneCellPerReturn_RowIsRing) {
    const auto f = roomTurn();
    const auto img = projectToRangeImage(f, OdometryParams{});
    ASSERT_EQ(img.rows, 16);
    ASSERT_EQ(img.cols, 1800);
    std::size_t filled = 0;
    for (int r = 0; r < img.rows; ++r)
        for (int c = 0; c < img.cols; ++c) {
            const auto i = img.point[img.cell(r, c)];
            if (i < 0) continue;
            ++filled;
            EXPECT_EQ(f.points[static_cast<std::size_t>(i)].ring, r);
        }
    EXPECT_GT(static_cast<double>(filled), 0.98 * static_cast<double>(f.points.size()));
}

// The projection takes a point's column from the float atan2 except near a rounding edge (a
// speed-up, lidar_features.cpp columnOf): the columns must be the double atan2's, also for
// points within a few 1e-7 rad of an edge, where the float atan2 alone rounds some the other way.
TEST(RangeImage, ColumnsAreTheDoubleAtan2sAtRoundingEdges) {
    const OdometryParams params;
    const double bin = params.num_columns / (2 * M_PI);
    const auto columnFrom = [&](double az) {
        if (az < 0) az += 2 * M_PI;
        return static_cast<int>(std::lround(az * bin)) % params.num_columns;
    };
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> off(-3e-4, 3e-4), range(1.0, 60.0);
    core::LidarFrame f;
    for (int r = 0; r < 16; ++r)
        for (int k = 0; k < params.num_columns; k += 2) {  // every other edge: one point a cell
            const double az = (k + 0.5 + off(rng)) / bin;  // clockwise, near the k / k+1 edge
            const double d = range(rng);
            core::LidarPoint p;
            p.x = static_cast<float>(d * std::cos(az));
            p.y = static_cast<float>(-d * std::sin(az));
            p.ring = static_cast<std::uint16_t>(r);
            f.points.push_back(p);
        }
    const auto img = projectToRangeImage(f, params);
    std::vector<int> col_of(f.points.size(), -1);
    for (int r = 0; r < img.rows; ++r)
        for (int c = 0; c < img.cols; ++c)
            if (const auto i = img.point[img.cell(r, c)]; i >= 0)
                col_of[static_cast<std::size_t>(i)] = c;
    std::size_t float_differs = 0;
    for (std::size_t i = 0; i < f.points.size(); ++i) {
        const auto& p = f.points[i];
        const int want =
            columnFrom(-std::atan2(static_cast<double>(p.y), static_cast<double>(p.x)));
        ASSERT_EQ(col_of[i], want) << "point " << i;
        float_differs += columnFrom(-static_cast<double>(std::atan2(p.y, p.x))) != want;
    }
    // the case is hard enough: the float atan2 alone would put some points in the other column
    EXPECT_GT(float_differs, 0u);
}

TEST(ProjectToRangeImage, DropsCloseAndEmpty) {
    core::LidarFrame f;
    core::LidarPoint p;
    p.x = 0.1f;  // under min_range
    f.points.push_back(p);
    const auto img = projectToRangeImage(f, OdometryParams{});
    for (auto l : img.label) EXPECT_EQ(l, kEmptyCell);
    EXPECT_TRUE(extractFeatures(core::LidarFrame{}, OdometryParams{}).planar.empty());
}

TEST(LabelGround, FloorIsGroundAndWallsAreNot) {
    const auto f = roomTurn();
    const OdometryParams params;
    const auto img = labelGround(projectToRangeImage(f, params), f, params);
    std::size_t ground = 0, floor = 0, ground_on_floor = 0;
    for (std::size_t k = 0; k < img.label.size(); ++k) {
        if (img.point[k] < 0) continue;
        const float z = f.points[static_cast<std::size_t>(img.point[k])].z;
        const bool on_floor = z < -0.84f;
        const int ring = static_cast<int>(k / 1800);
        if (img.label[k] == kGroundCell) {
            ++ground;
            // eq. 2 also accepts a floor point paired with a wall foot far behind it
            ground_on_floor += z < -0.8f;
        }
        if (on_floor && ring < params.ground_rings - 1) {
            ++floor;
        }
    }
    EXPECT_GT(ground, 0.9 * static_cast<double>(floor));
    EXPECT_GT(ground_on_floor, 0.9 * static_cast<double>(ground));
}

TEST(SegmentRangeImage, WallsFormLargeSegments_SmallOnesAreNoise) {
    const auto f = roomTurn(0.02);
    const OdometryParams params;
    int n = 0;
    const auto img =
        segmentRangeImage(labelGround(projectToRangeImage(f, params), f, params), params, &n);
    EXPECT_GE(n, 1);
    EXPECT_LT(n, 60);
    std::size_t seg = 0;
    for (auto l : img.label) seg += l > 0;
    EXPECT_GT(seg, f.points.size() / 2);  // most non-ground returns are in kept segments
    OdometryParams strict;
    strict.min_segment_points = 1000000;
    int none = -1;
    const auto all_noise =
        segmentRangeImage(labelGround(projectToRangeImage(f, strict), f, strict), strict, &none);
    EXPECT_EQ(none, 0);
    for (auto l : all_noise.label) EXPECT_LE(l, 0);
}

TEST(Smoothness, MatchesEquation3) {
    RangeImage img;
    img.rows = 1;
    img.cols = 30;
    img.range.assign(30, 5.0f);
    img.point.assign(30, 0);
    img.label.assign(30, 1);
    img.range[10] = 6.0f;
    const auto c = smoothness(img);
    EXPECT_NEAR(c[10], 10 * 1.0 / (10 * 6.0), 1e-6);  // sum |r_j - r_k| / (|S| r_j)
    EXPECT_NEAR(c[9], 1.0 / (10 * 5.0), 1e-6);
    EXPECT_NEAR(c[20], 0.0, 1e-6);
    EXPECT_EQ(c[25], -1.0f);  // no 5 neighbours on the right
    EXPECT_EQ(c[4], -1.0f);   // no 5 neighbours on the left
    EXPECT_GE(c[5], 0.0f);
}

// A straight range ramp (a plain wall seen obliquely) scores by its slope in eq. 3 as printed,
// as much as a real corner does, and nothing with the signed sum (LOAM), where only the kink
// remains.
TEST(Smoothness, TheSignedSumIgnoresALinearSlope) {
    RangeImage img;
    img.rows = 1;
    img.cols = 40;
    img.range.resize(40);
    for (int i = 0; i < 40; ++i)  // a ramp up to column 20, then down: a corner at 20
        img.range[static_cast<std::size_t>(i)] =
            5.0f + 0.1f * static_cast<float>(std::min(i, 40 - i));
    img.point.assign(40, 0);
    img.label.assign(40, 1);
    const auto paper = smoothness(img);
    const auto loam = smoothness(img, true);
    // on the ramp: sum_k |r_j - r_k| = 0.1 * 2 * (1 + ... + 5) = 3
    EXPECT_NEAR(paper[10], 3.0 / (10 * 6.0), 1e-5);
    EXPECT_NEAR(loam[10], 0.0, 1e-5);
    // at the corner both see it: the ranges around are all 0.1 * |k| lower
    EXPECT_NEAR(paper[20], 3.0 / (10 * 7.0), 1e-5);
    EXPECT_NEAR(loam[20], 3.0 / (10 * 7.0), 1e-5);
}

// A wall's scan line in scan order (increasing x): the kept point of each 0.2 m voxel must sit at
// its voxel's centroid on average, and not depend on the order of the points. Keeping the first
// point of each voxel (the previous rule) shifts them by about -0.1 m along the scan.
TEST(LidarFeatures, ThinningIsUnbiasedAlongTheScan) {
    FeatureCloud line;
    for (int i = 0; i < 2000; ++i) {
        const float x = -5.0f + 0.005f * static_cast<float>(i);
        line.points.emplace_back(x, 3.01f + 0.01f * std::sin(7.0f * x), 0.51f);
        line.times.push_back(0.0f);
        line.rings.push_back(static_cast<std::uint16_t>(i % 16));
    }
    constexpr double kVoxel = 0.2;
    const FeatureCloud kept = thinToVoxels(line, kVoxel);
    ASSERT_EQ(kept.size(), 50u);
    double mean_offset = 0;
    for (const auto& p : kept.points) {
        const double lo = std::floor(p.x() / kVoxel) * kVoxel;
        double sum = 0;
        int n = 0;
        for (const auto& q : line.points)
            if (q.x() >= lo && q.x() < lo + kVoxel) {
                sum += q.x();
                ++n;
            }
        ASSERT_GT(n, 0);
        mean_offset += p.x() - sum / n;
    }
    mean_offset /= static_cast<double>(kept.size());
    EXPECT_LT(std::abs(mean_offset), 0.01);

    FeatureCloud reversed = line;
    std::reverse(reversed.points.begin(), reversed.points.end());
    const FeatureCloud kept_rev = thinToVoxels(reversed, kVoxel);
    ASSERT_EQ(kept_rev.size(), kept.size());
    for (std::size_t i = 0; i < kept.size(); ++i)
        EXPECT_EQ(kept.points[i], kept_rev.points[kept.size() - 1 - i]);
}

// Many voxels, three points each: one point per voxel, the voxels in first-seen order, each the
// point nearest its voxel's centroid.
TEST(LidarFeatures, ThinningKeepsEveryVoxelOnceInFirstSeenOrder) {
    constexpr double kVoxel = 0.2;
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.02f, 0.18f);
    std::vector<std::array<int, 3>> cells;
    for (int x = -30; x < 30; ++x)
        for (int y = -20; y < 20; ++y)
            for (int z = 0; z < 10; ++z) cells.push_back({x, y, z});
    std::shuffle(cells.begin(), cells.end(), rng);
    FeatureCloud in;
    for (int pass = 0; pass < 3; ++pass)  // three points per voxel, the voxels in the same order
        for (const auto& c : cells) {
            core::LidarPoint p;
            p.x = static_cast<float>(c[0] * kVoxel) + u(rng);
            p.y = static_cast<float>(c[1] * kVoxel) + u(rng);
            p.z = static_cast<float>(c[2] * kVoxel) + u(rng);
            in.add(p);
        }
    const FeatureCloud out = thinToVoxels(in, kVoxel);
    ASSERT_EQ(out.size(), cells.size());
    const std::size_t n = cells.size();
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3f centroid =
            (in.points[i] + in.points[n + i] + in.points[2 * n + i]) / 3.0f;
        std::size_t nearest = i;
        for (const std::size_t k : {n + i, 2 * n + i})
            if ((in.points[k] - centroid).squaredNorm() <
                (in.points[nearest] - centroid).squaredNorm())
                nearest = k;
        ASSERT_EQ(out.points[i], in.points[nearest]) << "voxel " << i;
    }
}

// One point per voxel: more voxels than the voxel table is first sized for (half the points),
// so it grows while filling; every point must come out, in order.
TEST(LidarFeatures, ThinningOfDistinctVoxelsKeepsEveryPointInOrder) {
    constexpr double kVoxel = 0.2;
    FeatureCloud in;
    for (int x = -40; x < 40; ++x)
        for (int y = -25; y < 25; ++y)
            for (int z = -3; z < 3; ++z) {
                core::LidarPoint p;
                p.x = static_cast<float>((x + 0.5) * kVoxel);
                p.y = static_cast<float>((y + 0.5) * kVoxel);
                p.z = static_cast<float>((z + 0.5) * kVoxel);
                in.add(p);
            }
    const FeatureCloud out = thinToVoxels(in, kVoxel);
    ASSERT_EQ(out.size(), in.size());
    for (std::size_t i = 0; i < in.size(); ++i) ASSERT_EQ(out.points[i], in.points[i]) << i;
}

TEST(ExtractFeatures, SetsAreNestedAndEdgesOffTheFloor) {
    const OdometryParams params;
    const auto f = roomTurn(0.01);
    const auto feats = extractFeatures(f, params);
    EXPECT_GT(feats.sharp_edges.size(), 10u);
    EXPECT_LE(feats.sharp_edges.size(), feats.edges.size());
    EXPECT_LE(feats.sharp_edges.size(),
              static_cast<std::size_t>(16 * 6 * params.sharp_edges_per_sector));
    EXPECT_LE(feats.flat_ground.size(), static_cast<std::size_t>(16 * 6 * params.flat_per_sector));
    EXPECT_GT(feats.flat_ground.size(), 50u);
    for (const auto& p : feats.flat_ground.points) EXPECT_LT(p.z(), -0.75f);
    for (const auto& p : feats.edges.points) EXPECT_GT(p.z(), -0.8f);
    for (const auto& p : feats.sharp_edges.points) {  // F_e is a subset of f_e
        bool found = false;
        for (const auto& q : feats.edges.points) found = found || (p - q).norm() < 1e-6f;
        EXPECT_TRUE(found);
    }
    // Edges are the columns' vertical edges: near x,y of a column corner (sensor at 0.3, 0.2).
    int near_corner = 0;
    for (const auto& p : feats.sharp_edges.points) {
        const Eigen::Vector2d w =
            Eigen::Rotation2Dd(0.1) * Eigen::Vector2d(p.x(), p.y()) + Eigen::Vector2d(0.3, 0.2);
        for (const auto& b : test::kColumns)
            for (double cx : {b.lo.x(), b.hi.x()})
                for (double cy : {b.lo.y(), b.hi.y()})
                    if ((w - Eigen::Vector2d(cx, cy)).norm() < 0.1) ++near_corner;
    }
    EXPECT_GT(near_corner, static_cast<int>(feats.sharp_edges.size()) / 2);
    EXPECT_GT(feats.planar.size(), 200u);
}

}  // namespace
}  // namespace coopmap::localmap
