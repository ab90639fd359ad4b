// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/features/keyframe_features.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <iostream>
#include <random>

#include "synthetic_scene.h"

namespace {
using namespace coopmap::features;
using V2 = Eigen::Vector2d;
namespace syn = coopmap::features::test;

/// Type of the feature with most points, -1 if none.
int dominantType(const KeyframeFeatures& kf) {
    int best = -1, n = 0;
    for (const auto& f : kf.features) {
        if (f.num_points > n) {
            n = f.num_points;
            best = static_cast<int>(f.type);
        }
    }
    return best;
}

/// Fraction of `trials` random instances of `type` whose dominant feature has that type.
/// `confusion[k]`: how often the dominant type was k (index 6: no feature).
double classificationRate(int type,
                          double sigma,
                          const FittingParams& fp,
                          int trials,
                          unsigned seed,
                          std::array<int, 7>* confusion = nullptr) {
    std::mt19937 rng(seed + static_cast<unsigned>(type));
    int ok = 0;
    for (int i = 0; i < trials; ++i) {
        const auto c = syn::randomShape(type, rng);
        const auto pts = syn::scan2D(c.scene, c.sensor, c.yaw, sigma, rng);
        const int got = dominantType(computeFeatures2D(pts, ExtractionParams{}, fp));
        ok += got == type;
        if (confusion) ++(*confusion)[static_cast<std::size_t>(got < 0 ? 6 : got)];
    }
    return static_cast<double>(ok) / trials;
}

struct ShapeNoise {
    int type;
    double sigma;
};
class ClassifyShape : public testing::TestWithParam<ShapeNoise> {};

// Each shape is seen by a planar scanner (1800 beams, range noise sigma) from a random pose,
// goes through eq. 7-8 and clustering, then the four fitting steps with the paper's defaults.
TEST_P(ClassifyShape, DominantFeatureHasTheRightType_RandomPoses) {
    const auto [type, sigma] = GetParam();
    const double rate = classificationRate(type, sigma, FittingParams{}, 150, 100);
    // r_c at 2 cm: measured 96.7 %. Noise smears a column over more 2D voxels, and from
    // num_thr = 15 voxels on it is no longer a column candidate (Step 2) but a corner (p_f).
    const double need = type == 5 && sigma >= 0.02 ? 0.95 : 0.97;
    EXPECT_GE(rate, need) << toString(static_cast<FeatureType>(type)) << " sigma " << sigma;
}
std::vector<ShapeNoise> shapeCases() {
    std::vector<ShapeNoise> v;
    for (double s : {0.0, 0.01, 0.02})
        for (int t = 0; t < kNumFeatureTypes; ++t) v.push_back({t, s});
    return v;
}
INSTANTIATE_TEST_SUITE_P(
    TypesAndSigmas, ClassifyShape, testing::ValuesIn(shapeCases()), [](const auto& info) {
        return std::string(toString(static_cast<FeatureType>(info.param.type))) + "_sigma" +
               std::to_string(static_cast<int>(info.param.sigma * 1000)) + "mm";
    });

class ClassifyShape3D : public testing::TestWithParam<double> {};
// The same shapes seen by the VLP-16 model (16 rings x 1800 columns, sensor 0.85 m high), through
// the whole 3D extraction. Measured (30 instances): 100 % of every type at 1 cm; at 2 cm 100 %
// except a_c and r_c (93 %); with min_voxel_returns = 1 (the paper's plain voxel grid) only
// l_w 53 %, a_c 76 %, r_c 50 % at 2 cm (doc/features.md).
TEST_P(ClassifyShape3D, DominantFeatureHasTheRightType_RandomPoses) {
    const double sigma = GetParam();
    for (int type = 0; type < kNumFeatureTypes; ++type) {
        std::mt19937 rng(700 + static_cast<unsigned>(type));
        int ok = 0;
        const int trials = 20;
        for (int i = 0; i < trials; ++i) {
            auto c = syn::randomShape(type, rng);
            c.scene.ceiling = 0;
            const auto f = syn::scan3D(c.scene, c.sensor, c.yaw, sigma, rng);
            ok += dominantType(computeFeatures(f.points, ExtractionParams{}, FittingParams{})) ==
                  type;
        }
        EXPECT_GE(ok, sigma < 0.015 ? trials - 1 : trials - 3)
            << toString(static_cast<FeatureType>(type)) << " sigma " << sigma;
    }
}
INSTANTIATE_TEST_SUITE_P(Sigmas, ClassifyShape3D, testing::Values(0.01, 0.02));

// What the paper's error_l = 0.02 m means after the 0.15 m voxel grid: a wall's centroids keep
// ~0.6-0.9 sigma of the range noise (a wall near a cell border splits into two rows of
// centroids offset by ~0.8 sigma), so at sigma = 3 cm most walls fail the paper's Step 1. The
// default also takes a line up to line_noise_error when two segments fit it no better
// (line_split_gain): that restores the walls without turning the other shapes into lines.
TEST(ClassifyShape, WallsAtThreeCmNoise_PaperThresholdFailsNoiseAwareTestWorks) {
    std::array<int, 7> confusion{};
    FittingParams paper;
    paper.line_noise_error = 0;
    paper.segment_clusters = false;
    EXPECT_LT(classificationRate(0, 0.03, paper, 150, 200, &confusion), 0.3);
    // The walls that fail Step 1 become noise, never a wall arc or a polyline.
    EXPECT_EQ(confusion[1], 0);
    EXPECT_EQ(confusion[2] + confusion[3], 0);
    const FittingParams def;
    EXPECT_GE(classificationRate(0, 0.03, def, 150, 200), 0.97);
    // The noise-aware line test does not turn the other shapes into lines.
    for (int t = 1; t < kNumFeatureTypes; ++t) {
        std::array<int, 7> conf{};
        EXPECT_GE(classificationRate(t, 0.03, def, 100, 300, &conf), t == 5 ? 0.7 : 0.85)
            << toString(static_cast<FeatureType>(t));
        EXPECT_LE(conf[0], 5) << toString(static_cast<FeatureType>(t)) << " taken for l_w";
    }
}

TEST(FitFeatures, EdgeCases_EmptyOnePointCollinear) {
    const FittingParams fp;
    const auto empty = fitFeatures({}, fp);
    EXPECT_TRUE(empty.features.empty());
    EXPECT_EQ(empty.main_feature, -1);
    for (int g : empty.G) EXPECT_EQ(g, 0);

    std::vector<Cluster> cl(2);
    cl[0].points = {V2(1, 1)};
    for (int i = 0; i < 12; ++i) cl[1].points.emplace_back(2 + 0.15 * i, 2 + 0.15 * i);
    const auto kf = fitFeatures(cl, fp);
    EXPECT_EQ(kf.noise_clusters, 1);
    ASSERT_EQ(kf.features.size(), 1u);
    EXPECT_EQ(kf.features[0].type, FeatureType::l_w);
    EXPECT_EQ(kf.features[0].cluster, 1);
    EXPECT_NEAR(kf.features[0].fit_error, 0, 1e-12);
    EXPECT_EQ(kf.G[0], 1);
    EXPECT_EQ(kf.main_feature, 0);
}

TEST(FitFeatures, CanonicalFrameAlignsMainLineAndCentresFeatures) {
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> U(-M_PI, M_PI);
    for (int trial = 0; trial < 20; ++trial) {
        syn::Scene s;
        const double a = U(rng);
        const V2 d(std::cos(a), std::sin(a)), n(-d.y(), d.x());
        s.walls.push_back({3 * n - 3 * d, 3 * n + 3 * d, 3});    // long wall: main line
        s.walls.push_back({-3 * n - 1 * d, -3 * n + 1 * d, 3});  // short parallel wall
        s.columns.push_back({2 * d, 0.4, 3});
        const auto pts = syn::scan2D(s, V2::Zero(), 0, 0.005, rng);
        const auto kf = computeFeatures2D(pts, ExtractionParams{}, FittingParams{});
        ASSERT_GE(kf.main_feature, 0) << trial;
        const auto& m = kf.features[static_cast<std::size_t>(kf.main_feature)];
        ASSERT_EQ(m.type, FeatureType::l_w);
        EXPECT_GT(m.num_points, 30);
        const V2 dc = m.canonical.vertices[1] - m.canonical.vertices[0];
        EXPECT_LT(std::abs(dc.y()), 0.01 * dc.norm()) << trial;  // parallel to canonical x
        EXPECT_NEAR(m.canonical.vertices[0].y(), m.canonical.vertices[1].y(), 0.05);
        // Lengths survive the rigid transform; everything fits in the 10 m square.
        EXPECT_NEAR(dc.norm(), (m.sensor.vertices[1] - m.sensor.vertices[0]).norm(), 1e-9);
        for (const auto& f : kf.features) {
            for (const auto& v : f.canonical.vertices) {
                EXPECT_GE(v.minCoeff(), 0.0);
                EXPECT_LE(v.maxCoeff(), 10.0);
            }
        }
        EXPECT_EQ(kf.G[0], 2);
        EXPECT_EQ(kf.G[4], 1);
    }
}

TEST(FitFeatures, DirectionRelationsOfSeparateWalls) {
    syn::Scene s;
    s.walls.push_back({V2(-3, 3), V2(3, 3), 3});         // 0: along x
    s.walls.push_back({V2(-2, -3), V2(2, -3), 3});       // 1: parallel to 0
    s.walls.push_back({V2(5, -2), V2(5, 1.5), 3});       // 2: perpendicular
    const V2 o(-5, 0), d(std::cos(1.0), std::sin(1.0));  // 3: oblique (57 deg)
    s.walls.push_back({o - 1.2 * d, o + 1.2 * d, 3});
    std::mt19937 rng(4);
    const auto kf = computeFeatures2D(
        syn::scan2D(s, V2::Zero(), 0.3, 0.0, rng), ExtractionParams{}, FittingParams{});
    ASSERT_EQ(kf.G[0], 4);
    EXPECT_EQ(kf.relations.size(), 6u);
    int count[3] = {0, 0, 0};
    for (const auto& r : kf.relations) ++count[static_cast<int>(r.kind)];
    EXPECT_EQ(count[0], 1);  // 0-1
    EXPECT_EQ(count[1], 2);  // 0-2, 1-2
    EXPECT_EQ(count[2], 3);  // each with 3
    EXPECT_EQ(kf.relation_kinds, 7u);
    EXPECT_STREQ(toString(Direction::Perpendicular), "perpendicular");
}

TEST(FitFeatures, SmallIrregularBlobIsNotAColumn) {
    // Clutter (a chair, legs): a few scattered voxels that a circle fits within the paper's lax
    // error_c = 0.1 m, but not as a meaningful arc (error / radius, angular span, better than
    // two segments).
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> U(-0.25, 0.25);
    FittingParams paper_only;  // only the paper's error_c and our radius range
    paper_only.column_min_span = 0;
    paper_only.circle_relative_error = 1e9;
    paper_only.arc_beats_two_segments = false;
    int columns = 0, paper_columns = 0;
    for (int trial = 0; trial < 200; ++trial) {
        std::vector<Cluster> cl(1);
        for (int i = 0; i < 7; ++i) cl[0].points.emplace_back(4 + U(rng), 1 + U(rng));
        columns += fitFeatures(cl, FittingParams{}).G[4];
        paper_columns += fitFeatures(cl, paper_only).G[4];
    }
    EXPECT_LE(columns, 10);  // of 200
    EXPECT_GT(paper_columns, 5 * std::max(columns, 1));
    std::cout << "blobs taken for a_c: " << columns
              << " of 200 (paper's error_c alone: " << paper_columns << ")\n";
}

// Beyond the paper (line_end_trim, off by default, 3 in feat10's measurements): a wall's cluster
// whose bearing order ends on one stray voxel of the next wall (0.1-0.2 m off the line at a corner
// whose other leg is hidden) fails the noise-aware line test when the best split puts a short
// segment over that voxel; the segmentation's piece is then no line and the whole 4-6 m wall was
// lost (FrameRotation trial 4, rotation 1.2). Such a wall is an l_w without the stray point; a real
// bend is not trimmed.
TEST(FitFeatures, WallWithAStrayVoxelAtItsEndIsALine_RandomPoses) {
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> U(0, 1);
    FittingParams off, on;
    off.line_end_trim = 0;
    on.line_end_trim = 3;
    int lines = 0, lines_off = 0, clean_lines = 0, bent_lines = 0, bent_lines_off = 0;
    const int trials = 60;
    for (int trial = 0; trial < trials; ++trial) {
        const double L = 4 + 2 * U(rng), d = 4 + 4 * U(rng), th = 2 * M_PI * U(rng);
        const double sigma = 0.015 + 0.01 * U(rng);
        std::normal_distribution<double> N(0, sigma);
        const V2 dir(std::cos(th), std::sin(th)), nrm(-dir.y(), dir.x());
        const V2 start = d * nrm - 0.5 * L * dir;
        std::vector<Cluster> cl(1), bent(1);
        for (double t = 0; t <= L; t += 0.13) {
            cl[0].points.push_back(start + t * dir + N(rng) * nrm);
            // The same wall with its last 0.4 m bent by 20 deg: a corner, not a stray voxel.
            const double over = std::max(0.0, t - (L - 0.4));
            bent[0].points.push_back(start + (t - over) * dir + over * std::cos(0.35) * dir +
                                     (N(rng) + over * std::sin(0.35)) * nrm);
        }
        const auto longLine = [](const KeyframeFeatures& kf, double min_len) {
            for (const auto& f : kf.features)
                if (f.type == FeatureType::l_w && f.length() > min_len) return true;
            return false;
        };
        auto clean = cl;
        clean[0].max_height = 2.5;
        clean_lines += longLine(fitFeatures(clean, on), 0.9 * L);
        // One voxel of the next wall, 0.1-0.2 m off the line beyond the end, towards the sensor
        // (the corner's other leg turns towards it; behind the line it would be hidden).
        cl[0].points.push_back(start + (L + 0.05) * dir - (0.1 + 0.1 * U(rng)) * nrm);
        for (auto* c : {&cl, &bent}) (*c)[0].max_height = 2.5;
        lines += longLine(fitFeatures(cl, on), 0.9 * L);
        lines_off += longLine(fitFeatures(cl, off), 0.9 * L);
        bent_lines += longLine(fitFeatures(bent, on), L - 0.05);
        bent_lines_off += longLine(fitFeatures(bent, off), L - 0.05);
    }
    std::cout << "walls with a stray end voxel as l_w: " << lines << " of " << trials
              << " (line_end_trim 0: " << lines_off << "; without the stray voxel: " << clean_lines
              << "); bent end taken into a line: " << bent_lines << " (" << bent_lines_off << ")\n";
    EXPECT_GE(lines, clean_lines - trials / 20);  // the stray voxel costs (almost) nothing
    EXPECT_LT(lines_off, clean_lines / 2);        // it cost half of the walls before
    EXPECT_EQ(bent_lines, bent_lines_off);        // a bend is not trimmed into a line
}

TEST(FitFeatures, SmallRoundColumnsAtThreeCmNoiseAreColumns_SquareOnesStayCorners) {
    // The simulator's round columns (R 0.22-0.35 m) 5-9.5 m away at 3 cm range noise: 5-13
    // voxels that two 3-point segments fit as well as the circle. column_circle_ratio and
    // column_blunt_angle (options, off by default) take them for a_c; square columns (0.5-0.8 m)
    // seen at a corner stay r_c (their two faces meet near 90 deg and fit far better than any
    // circle).
    std::mt19937 rng(21);
    std::uniform_real_distribution<double> U(0, 1);
    const FittingParams before;  // the defaults (the options off)
    FittingParams now;
    now.column_circle_ratio = 1.15;
    now.column_blunt_angle = 105 * M_PI / 180;
    now.column_min_span = 70 * M_PI / 180;
    int round_now = 0, round_before = 0, square_ac = 0, square_rc = 0, square_rc_before = 0;
    const int trials = 150;
    for (int trial = 0; trial < trials; ++trial) {
        const double th = -M_PI + 2 * M_PI * U(rng), d = 5 + 4.5 * U(rng);
        const V2 dir(std::cos(th), std::sin(th));
        syn::Scene round;
        round.columns.push_back({d * dir, 0.22 + 0.13 * U(rng), 3});
        const auto rp = syn::scan2D(round, V2::Zero(), 0, 0.03, rng);
        round_now += dominantType(computeFeatures2D(rp, ExtractionParams{}, now)) == 4;
        round_before += dominantType(computeFeatures2D(rp, ExtractionParams{}, before)) == 4;
        syn::Scene square;
        const double side = 0.5 + 0.3 * U(rng);
        square.addBox(d * dir, side, side, th + (25 + 40 * U(rng)) * M_PI / 180);
        const auto sp = syn::scan2D(square, V2::Zero(), 0, 0.03, rng);
        const int t = dominantType(computeFeatures2D(sp, ExtractionParams{}, now));
        square_ac += t == 4;
        square_rc += t == 5;
        square_rc_before += dominantType(computeFeatures2D(sp, ExtractionParams{}, before)) == 5;
    }
    std::cout << "round columns a_c: " << round_now << " of " << trials << " (before "
              << round_before << "); square columns r_c " << square_rc << " (before "
              << square_rc_before << "), a_c " << square_ac << "\n";
    EXPECT_GE(round_now, round_before + trials / 20);  // measured 130 vs 119 of 150
    EXPECT_GE(round_now, trials * 8 / 10);
    EXPECT_LE(square_ac, trials / 20);
    EXPECT_GE(square_rc, square_rc_before - trials / 50);
}

// column_sized_polylines = false (an option; the default stays true for the real splits,
// doc/features.md "Lead's review of feat10"): a column-sized cluster that fails the column tests is
// never a corner of short legs; such p_f were all on columns in the simulator. Round R 0.22-0.35 m
// columns at 3 cm noise that the defaults take for a p_f become a_c (or noise); square columns seen
// at a corner stay r_c.
TEST(FitFeatures, ColumnSizedCornersAreColumnsOrNoiseWithTheOption) {
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> U(0, 1);
    FittingParams opt, def;
    opt.column_sized_polylines = false;
    def.column_sized_polylines = true;  // the default
    int pf_def = 0, pf_opt = 0, ac_def = 0, ac_opt = 0, rc_def = 0, rc_opt = 0;
    const int trials = 300;
    for (int trial = 0; trial < trials; ++trial) {
        const double th = -M_PI + 2 * M_PI * U(rng), d = 3 + 7 * U(rng);
        const V2 dir(std::cos(th), std::sin(th));
        syn::Scene round;
        round.columns.push_back({d * dir, 0.2 + 0.1 * U(rng), 3});
        const auto rp = syn::scan2D(round, V2::Zero(), 0, 0.03, rng);
        const int td = dominantType(computeFeatures2D(rp, ExtractionParams{}, def));
        const int to = dominantType(computeFeatures2D(rp, ExtractionParams{}, opt));
        pf_def += td == 2;
        pf_opt += to == 2;
        ac_def += td == 4;
        ac_opt += to == 4;
        syn::Scene square;
        const double side = 0.5 + 0.3 * U(rng);
        square.addBox(d * dir, side, side, th + (25 + 40 * U(rng)) * M_PI / 180);
        const auto sp = syn::scan2D(square, V2::Zero(), 0, 0.03, rng);
        rc_def += dominantType(computeFeatures2D(sp, ExtractionParams{}, def)) == 5;
        rc_opt += dominantType(computeFeatures2D(sp, ExtractionParams{}, opt)) == 5;
    }
    std::cout << "round columns p_f " << pf_def << " -> " << pf_opt << ", a_c " << ac_def << " -> "
              << ac_opt << " of " << trials << "; square columns r_c " << rc_def << " -> " << rc_opt
              << "\n";
    EXPECT_GT(pf_def, trials / 50);  // measured 14 of 300: some round columns become corners
    EXPECT_EQ(pf_opt, 0);
    EXPECT_GT(ac_opt, ac_def);
    EXPECT_GE(rc_opt, rc_def - trials / 50);
}

TEST(ComputeFeatures, ScanFrameAndKeyframeEntryPoints_SameAsPoints) {
    // A room corner and a column seen by a 180-beam, 180 deg planar scanner (Radish-like).
    syn::Scene s;
    s.addPolyline({V2(4, -3), V2(4, 3), V2(-1, 3)});
    s.columns.push_back({V2(2, -1.5), 0.4, 3});
    coopmap::core::ScanFrame scan;
    scan.angle_start = -M_PI / 2;
    scan.aperture = M_PI;
    scan.max_range = 30;
    for (int i = 0; i < 361; ++i) {
        const double a = scan.angle_start + scan.aperture * i / 360;
        const auto hits = syn::horizontalHits(s, V2::Zero(), V2(std::cos(a), std::sin(a)));
        scan.ranges.push_back(hits.empty() ? 30.0f : static_cast<float>(hits.front().first));
        scan.valid.push_back(!hits.empty());
    }
    const auto a = computeFeatures(scan, ExtractionParams{}, FittingParams{});
    EXPECT_EQ(a.ground_status, GroundStatus::NotApplicable);
    EXPECT_EQ(a.G[2], 1);  // the corner
    EXPECT_EQ(a.G[4], 1);  // the column
    coopmap::core::Keyframe kf;
    kf.data = scan;
    EXPECT_EQ(computeFeatures(kf, ExtractionParams{}, FittingParams{}).G, a.G);
}

TEST(ComputeFeatures2D, DoesNotDependOnPointOrder) {
    std::mt19937 rng(31);
    for (int type = 0; type < kNumFeatureTypes; ++type) {
        const auto c = syn::randomShape(type, rng);
        auto pts = syn::scan2D(c.scene, c.sensor, c.yaw, 0.01, rng);
        const auto a = computeFeatures2D(pts, ExtractionParams{}, FittingParams{});
        std::shuffle(pts.begin(), pts.end(), rng);
        const auto b = computeFeatures2D(pts, ExtractionParams{}, FittingParams{});
        EXPECT_EQ(a.G, b.G) << type;
        ASSERT_EQ(a.features.size(), b.features.size());
        for (std::size_t i = 0; i < a.features.size(); ++i)
            EXPECT_NEAR(a.features[i].fit_error, b.features[i].fit_error, 1e-9);
    }
}

TEST(FeatureType, PaperNames) {
    EXPECT_STREQ(toString(FeatureType::l_w), "l_w");
    EXPECT_STREQ(toString(FeatureType::a_w), "a_w");
    EXPECT_STREQ(toString(FeatureType::p_f), "p_f");
    EXPECT_STREQ(toString(FeatureType::p_F), "p_F");
    EXPECT_STREQ(toString(FeatureType::a_c), "a_c");
    EXPECT_STREQ(toString(FeatureType::r_c), "r_c");
}

TEST(ComputeFeatures, ClutterUnderHminIsDropped) {
    for (const double h : {0.8, 1.5}) {
        syn::Scene s;
        s.ceiling = 0;
        s.columns.push_back({V2(2.5, 0.5), 0.4, h});
        std::mt19937 rng(6);
        const auto f = syn::scan3D(s, V2::Zero(), 0, 0.01, rng);
        const auto kf = computeFeatures(f.points, ExtractionParams{}, FittingParams{});
        EXPECT_EQ(kf.ground_status, GroundStatus::Fitted);
        if (h < 1.0) {
            EXPECT_TRUE(kf.features.empty());
            // Nothing above the sensor here (no ceiling, a lone bin): the sensor's highest beam
            // is unknown, so the voxel rule keeps out and the cluster test drops it.
            EXPECT_EQ(kf.counts.voxels_low, 0);
            EXPECT_EQ(kf.counts.clusters_low, 1);
            const auto paper =
                computeFeatures(f.points, ExtractionParams{.voxel_h_min = 0}, FittingParams{});
            EXPECT_TRUE(paper.features.empty());
            EXPECT_EQ(paper.counts.clusters_low, 1);
        } else {
            ASSERT_EQ(kf.features.size(), 1u);
            EXPECT_EQ(kf.features[0].type, FeatureType::a_c);
            EXPECT_NEAR(kf.features[0].sensor.radius, 0.4, 0.05);
        }
    }
}

/// The office scene through the whole 3D pipeline.
KeyframeFeatures officeFeatures(const V2& pos,
                                double yaw,
                                double sigma,
                                std::mt19937& rng,
                                double frame_rotation = 0,
                                const FittingParams& fp = {}) {
    auto f = syn::scan3D(syn::officeScene(), pos, yaw, sigma, rng, 0.85, 0.02, -0.03);
    const float c = static_cast<float>(std::cos(frame_rotation)),
                s = static_cast<float>(std::sin(frame_rotation));
    for (auto& q : f.points) {
        const float x = q.x, y = q.y;
        q.x = c * x - s * y;
        q.y = s * x + c * y;
    }
    return computeFeatures(f.points, ExtractionParams{}, fp);
}

TEST(ComputeFeatures, OfficeRoom_ExpectedFeatures) {
    std::mt19937 rng(12);
    const auto kf = officeFeatures(V2(0.3, 0.2), 0.4, 0.01, rng);
    EXPECT_EQ(kf.ground_status, GroundStatus::Fitted);
    // The room's closed wall, cut by the square column's shadow into two clusters, is what the
    // slice shows as one polyline (and the simulator's truth lists: test
    // VisibleStructures.OfficeRoomSeenPastItsColumnsIsOnePolyline): the bridging of two
    // polylines (on by default) joins the two pieces. Plus the two columns; the 0.4 m bin is
    // dropped.
    EXPECT_EQ(kf.G[2], 0);
    EXPECT_EQ(kf.G[3], 1);  // the room: one polyline, five feet (its sixth corner is shadowed)
    EXPECT_EQ(kf.G[4], 1);
    EXPECT_EQ(kf.G[5], 1);
    for (const auto& f : kf.features)
        if (f.type == FeatureType::p_F) {
            EXPECT_EQ(f.sensor.feet.size(), 5u);
        }
    EXPECT_EQ(kf.counts.clusters_low, 0);  // the bin's voxels are dropped one by one
    EXPECT_GE(kf.counts.voxels_low, 5);
    for (const auto& f : kf.features) {
        if (f.type == FeatureType::a_c) {
            EXPECT_NEAR(f.sensor.radius, 0.25, 0.04);
        }
    }
    // Without the bridging the two pieces are two polylines: one is a duplicate.
    FittingParams unbridged;
    unbridged.bridge_max_gap = 0;
    std::mt19937 rng2(12);
    const auto ku = officeFeatures(V2(0.3, 0.2), 0.4, 0.01, rng2, 0, unbridged);
    EXPECT_EQ(ku.G[2] + ku.G[3], 2);
    EXPECT_EQ(ku.G[4], 1);
    EXPECT_EQ(ku.G[5], 1);
}

// Beyond the paper (segmentation): a pier standing against a wall is one cluster with the wall;
// it yields an r_c at the pier's near corner and an l_w along the wall, not one polyline. Random
// pier positions and scene rotations, 0-2 cm noise, planar scanner.
TEST(FitFeatures, WallWithPierYieldsLineAndColumn_RandomPoses) {
    std::mt19937 rng(41);
    std::uniform_real_distribution<double> U(0, 1);
    int ok = 0, paper_polyline = 0;
    const int trials = 40;
    FittingParams paper;
    paper.segment_clusters = false;
    for (int i = 0; i < trials; ++i) {
        const double px = 0.8 + 1.2 * U(rng), wall_y = 2.5 + 1.5 * U(rng), side = 0.6;
        const double rot = (U(rng) * 2 - 1) * M_PI, sigma = 0.02 * U(rng);
        const Eigen::Rotation2Dd R(rot);
        syn::Scene sc;
        sc.walls.push_back({R * V2(-5, wall_y), R * V2(5, wall_y), 3});
        sc.addBox(R * V2(px, wall_y - side / 2), side, side, rot);
        const auto pts = syn::scan2D(sc, V2::Zero(), 0, sigma, rng);
        // The corner of the pier nearest the sensor (its front face and the side facing x = 0).
        const V2 corner = R * V2(px - side / 2, wall_y - side);
        const auto kf = computeFeatures2D(pts, ExtractionParams{}, FittingParams{});
        bool column = false, wall = false;
        for (const auto& f : kf.features) {
            if (f.type == FeatureType::r_c && (f.sensor.feet.at(0) - corner).norm() < 0.15)
                column = true;
            if (f.type == FeatureType::l_w && f.length() > 1.0) {
                const V2 a = R.inverse() * f.sensor.vertices[0];
                const V2 b = R.inverse() * f.sensor.vertices[1];
                wall = wall || (std::abs(a.y() - wall_y) < 0.1 && std::abs(b.y() - wall_y) < 0.1);
            }
        }
        ok += column && wall;
        // The paper's one feature per cluster: the wall and the pier's faces are one polyline.
        for (const auto& f : computeFeatures2D(pts, ExtractionParams{}, paper).features)
            paper_polyline += f.type == FeatureType::p_F && (f.sensor.feet.size() >= 2);
    }
    EXPECT_GE(ok, trials * 95 / 100);
    EXPECT_GE(paper_polyline, trials / 2);  // what the segmentation fixes
}

// Parking's channel: a straight wall that continues tangentially into a convex wall arc of
// R 6-8 m, seen from inside the channel. The visible part of the arc (up to the tangent from
// the sensor) is 2-3.5 m long and bends 0.1-0.2 m off its chord: one straight piece of the
// segmentation within segment_error, and the wall's piece takes the first part of the arc.
// single_piece_arcs reads it as a_w (extended into the wall's piece); without it the cluster
// gives the wall and the arc's points are left over.
TEST(FitFeatures, WallContinuingIntoAnArcYieldsLineAndArc_RandomPoses) {
    std::mt19937 rng(47);
    std::uniform_real_distribution<double> U(0, 1);
    int ok = 0, ok_off = 0, wall_ok = 0;
    const int trials = 40;
    FittingParams off;
    off.single_piece_arcs = false;
    for (int i = 0; i < trials; ++i) {
        const double R = 6 + 2 * U(rng), wx = 1.6 + 0.8 * U(rng), sy = 1.5 + 1.5 * U(rng);
        const double rot = (U(rng) * 2 - 1) * M_PI, sigma = 0.01 + 0.02 * U(rng);
        const Eigen::Rotation2Dd Rot(rot);
        syn::Scene sc;
        std::vector<V2> v{Rot * V2(wx, 6)};
        const V2 ctr(wx + R, 0);
        for (int k = 0; k <= 90; ++k) {
            const double a = M_PI + (M_PI / 2) * k / 90;
            v.push_back(Rot * (ctr + R * V2(std::cos(a), std::sin(a))));
        }
        sc.addPolyline(v);
        const auto pts = syn::scan2D(sc, Rot * V2(0, sy), 0, sigma, rng);
        const auto hasArc = [&](const FittingParams& fp, bool* wall) {
            bool arc = false;
            for (const auto& f : computeFeatures2D(pts, ExtractionParams{}, fp).features) {
                if (f.type == FeatureType::a_w &&
                    (f.sensor.centre - Rot * (ctr - V2(0, sy))).norm() < 0.25 * R &&
                    std::abs(f.sensor.radius - R) < 0.25 * R)
                    arc = true;
                if (wall && f.type == FeatureType::l_w && f.length() > 3) *wall = true;
            }
            return arc;
        };
        bool wall = false;
        const bool arc = hasArc(FittingParams{}, &wall);
        ok += arc && wall;
        wall_ok += wall;
        ok_off += hasArc(off, nullptr);
    }
    std::cout << "[          ] wall and arc " << ok << " of " << trials << ", wall " << wall_ok
              << ", arc with single_piece_arcs = 0: " << ok_off << "\n";
    EXPECT_GE(ok, trials * 3 / 4);  // measured 33 of 40 (misses: the visible arc too short)
    EXPECT_LE(ok_off, trials / 4);  // what single_piece_arcs fixes (measured 0)
}

// Parking's channel_outer: a concave wall arc (R 9-12 m, sensor inside) that continues
// tangentially into straight walls at both ends is one cluster and fits one circle within
// error_c, the straight ends included. arc_peel_gain takes the straight ends off as lines.
TEST(FitFeatures, ArcWithStraightTangentEndsYieldsArcAndLines_RandomPoses) {
    std::mt19937 rng(59);
    std::uniform_real_distribution<double> U(0, 1);
    int ok = 0, ok_off = 0;
    const int trials = 40;
    FittingParams off;
    off.arc_peel_gain = 0;
    for (int i = 0; i < trials; ++i) {
        const double R = 9 + 3 * U(rng), half = (25 + 10 * U(rng)) * M_PI / 180;
        const double L1 = 1.5 + 1.5 * U(rng), L2 = 1.5 + 1.5 * U(rng);
        const double rot = (U(rng) * 2 - 1) * M_PI, sigma = 0.01 + 0.02 * U(rng);
        const Eigen::Rotation2Dd Rot(rot);
        // Circle centre (0, R - 4): the sensor at the origin is 4 m from the arc's middle.
        const V2 ctr(0, R - 4);
        std::vector<V2> v;
        const auto at = [&](double a) -> V2 { return ctr + R * V2(std::sin(a), -std::cos(a)); };
        const auto tangent = [&](double a) -> V2 { return V2(std::cos(a), std::sin(a)); };
        v.push_back(at(-half) - L1 * tangent(-half));
        for (int k = 0; k <= 60; ++k) v.push_back(at(-half + 2 * half * k / 60));
        v.push_back(at(half) + L2 * tangent(half));
        for (auto& q : v) q = Rot * q;
        syn::Scene sc;
        sc.addPolyline(v);
        const auto pts = syn::scan2D(sc, V2::Zero(), 0, sigma, rng);
        const auto count = [&](const FittingParams& fp) {
            int arcs = 0, lines = 0;
            for (const auto& f : computeFeatures2D(pts, ExtractionParams{}, fp).features) {
                arcs += f.type == FeatureType::a_w && std::abs(f.sensor.radius - R) < 0.2 * R;
                lines += f.type == FeatureType::l_w && f.length() > 1.0;
            }
            return std::pair(arcs, lines);
        };
        const auto [arcs, lines] = count(FittingParams{});
        ok += arcs == 1 && lines >= 1;
        const auto [arcs_off, lines_off] = count(off);
        ok_off += arcs_off == 1 && lines_off >= 1;
    }
    std::cout << "[          ] arc and straight ends " << ok << " of " << trials
              << " (arc_peel_gain = 0: " << ok_off << ")\n";
    EXPECT_GE(ok, trials * 3 / 5);   // measured 28 of 40 (misses: one end left on the arc)
    EXPECT_LE(ok_off, trials / 10);  // measured 0
}

// A wall cut by the shadow of a column between it and the sensor gives two clusters; the
// bridging (bridge_max_gap) makes them one l_w. The same wall with a 0.9 m door and nothing in
// front of the gap stays two lines (a door is an opening, not a shadow).
TEST(FitFeatures, WallCutByAColumnShadowIsOneLine_ADoorStaysTwo_RandomPoses) {
    std::mt19937 rng(53);
    std::uniform_real_distribution<double> U(0, 1);
    int one = 0, one_off = 0, door_two = 0;
    const int trials = 40;
    FittingParams on, off;
    on.bridge_max_gap = 6;  // off by default (doc/features.md, "Bridging")
    off.bridge_max_gap = 0;
    const auto longLines = [](const KeyframeFeatures& kf, double min_len) {
        int n = 0;
        for (const auto& f : kf.features) n += f.type == FeatureType::l_w && f.length() > min_len;
        return n;
    };
    for (int i = 0; i < trials; ++i) {
        const double wall_y = 3 + 2 * U(rng), cx = 2 * U(rng) - 1, cd = 0.3 + 0.4 * U(rng);
        const double rot = (U(rng) * 2 - 1) * M_PI, sigma = 0.01 + 0.02 * U(rng);
        const Eigen::Rotation2Dd R(rot);
        syn::Scene sc;
        sc.walls.push_back({R * V2(-6, wall_y), R * V2(6, wall_y), 3});
        sc.columns.push_back({R * V2(cx, cd * wall_y), 0.3, 3});
        const auto pts = syn::scan2D(sc, V2::Zero(), 0, sigma, rng);
        one += longLines(computeFeatures2D(pts, ExtractionParams{}, on), 8) == 1;
        one_off += longLines(computeFeatures2D(pts, ExtractionParams{}, off), 8) == 1;
        // A door 0.9 m wide, no column.
        syn::Scene door;
        const double dx = 2 * U(rng) - 1;
        door.walls.push_back({R * V2(-6, wall_y), R * V2(dx - 0.45, wall_y), 3});
        door.walls.push_back({R * V2(dx + 0.45, wall_y), R * V2(6, wall_y), 3});
        const auto dp = syn::scan2D(door, V2::Zero(), 0, sigma, rng);
        door_two += longLines(computeFeatures2D(dp, ExtractionParams{}, on), 3) == 2;
    }
    std::cout << "[          ] one line behind a column " << one << " of " << trials
              << " (bridge_max_gap = 0: " << one_off << "), a door two lines " << door_two << "\n";
    EXPECT_GE(one, trials * 9 / 10);
    EXPECT_LE(one_off, trials / 10);
    EXPECT_EQ(door_two, trials);
}

// The back wall of a U (two corners) cut by a column's shadow: two p_f; with the bridging and
// bridge_polylines, one p_F (the slice shows one wall behind the shadow); without
// bridge_polylines two polylines are never bridged.
TEST(FitFeatures, UCutByAColumnShadowIsOneMultiCornerWithBridgePolylines_RandomPoses) {
    std::mt19937 rng(71);
    std::uniform_real_distribution<double> U(0, 1);
    int one = 0, one_off = 0;
    const int trials = 30;
    FittingParams on, off;
    on.bridge_max_gap = 6;
    on.bridge_polylines = true;
    off.bridge_max_gap = 6;
    off.bridge_polylines = false;
    const auto multi = [](const KeyframeFeatures& kf) {
        int n = 0;
        for (const auto& f : kf.features) n += f.type == FeatureType::p_F;
        return n;
    };
    for (int i = 0; i < trials; ++i) {
        const double back = 4 + 1.5 * U(rng), half = 2.5 + U(rng), cx = 0.6 * U(rng) - 0.3;
        const double rot = (U(rng) * 2 - 1) * M_PI, sigma = 0.01 + 0.01 * U(rng);
        const Eigen::Rotation2Dd R(rot);
        syn::Scene sc;
        sc.addPolyline(
            {R * V2(-half, 1.5), R * V2(-half, back), R * V2(half, back), R * V2(half, 1.5)});
        sc.columns.push_back({R * V2(cx, 0.4 * back), 0.3, 3});
        const auto pts = syn::scan2D(sc, V2::Zero(), 0, sigma, rng);
        one += multi(computeFeatures2D(pts, ExtractionParams{}, on)) == 1;
        one_off += multi(computeFeatures2D(pts, ExtractionParams{}, off)) == 1;
    }
    std::cout << "[          ] U behind a column: one p_F " << one << " of " << trials
              << " (bridge_polylines off: " << one_off << ")\n";
    EXPECT_GE(one, trials * 9 / 10);
    EXPECT_LE(one_off, trials / 10);
}

// A 0.6 m column centred on a wall line (the lab's columns in the parapet) stands out by 0.3 m:
// its side faces are 2-3 voxels. Pieces of piece_min_points = 3 let the segmentation see its
// corner; with 4 (a polyline segment's size) it is lost in the wall. Measured on these planar
// scans: 4 of 40 with 3, 0 with 4 -- a small gain, not a reliable detector of such columns (on
// the simulator's VLP-16 keyframes the lab's open_col* misses went from 60 to 34).
TEST(FitFeatures, ColumnHalfInAWallSometimesYieldsColumn_RandomPoses) {
    std::mt19937 rng(43);
    std::uniform_real_distribution<double> U(0, 1);
    int ok = 0, ok4 = 0;
    const int trials = 40;
    FittingParams four;
    four.piece_min_points = 4;
    for (int i = 0; i < trials; ++i) {
        const double px = 0.8 + 1.2 * U(rng), wall_y = 2.5 + 1.5 * U(rng), side = 0.6;
        const double rot = (U(rng) * 2 - 1) * M_PI, sigma = 0.02 * U(rng);
        const Eigen::Rotation2Dd R(rot);
        syn::Scene sc;
        sc.walls.push_back({R * V2(-5, wall_y), R * V2(5, wall_y), 3});
        sc.addBox(R * V2(px, wall_y), side, side, rot);
        const auto pts = syn::scan2D(sc, V2::Zero(), 0, sigma, rng);
        const V2 corner = R * V2(px - side / 2, wall_y - side / 2);
        const auto hasColumn = [&](const FittingParams& fp) {
            for (const auto& f : computeFeatures2D(pts, ExtractionParams{}, fp).features)
                if (f.type == FeatureType::r_c && (f.sensor.feet.at(0) - corner).norm() < 0.15)
                    return true;
            return false;
        };
        ok += hasColumn(FittingParams{});
        ok4 += hasColumn(four);
    }
    std::cout << "column in a wall: r_c " << ok << " / " << trials
              << " (piece_min_points 4: " << ok4 << ")\n";
    EXPECT_GT(ok, ok4);
    EXPECT_GE(ok, 3);
}

class FrameRotation : public testing::TestWithParam<double> {};
// A constant rotation of the frame about the vertical changes the voxel grid's alignment but
// should not change what is found. Measured: G is identical in ~85-95 % of (pose, rotation)
// pairs; the rest differ by one feature (a 0.4-0.5 m wall stub at an occlusion edge that is or
// is not a segment of its own, turning a p_F into a p_f or a cluster into noise).
void expectGKeptUnderFrameRotation(double sigma, const FittingParams& fp) {
    std::mt19937 rng(21);
    std::uniform_real_distribution<double> U(-1, 1);
    int same = 0, total = 0;
    for (int trial = 0; trial < 8; ++trial) {
        const V2 pos(2 * U(rng), 1.5 * U(rng));
        const double yaw = M_PI * U(rng);
        std::mt19937 noise_a(100 + trial), noise_b(100 + trial);  // same noise draws
        const auto ref = officeFeatures(pos, yaw, sigma, noise_a, 0, fp);
        for (const double rot : {0.3, 1.2, 2.5}) {
            std::mt19937 nb = noise_b;
            const auto kf = officeFeatures(pos, yaw, sigma, nb, rot, fp);
            ++total;
            int l1 = 0;
            for (std::size_t k = 0; k < kNumFeatureTypes; ++k) l1 += std::abs(kf.G[k] - ref.G[k]);
            EXPECT_LE(l1, 2) << "trial " << trial << " rotation " << rot;  // one feature
            if (l1 == 0) {
                ++same;
                EXPECT_EQ(kf.relation_kinds, ref.relation_kinds) << trial << " " << rot;
            }
        }
    }
    EXPECT_GE(same, (8 * total) / 10) << "G changed under a frame rotation";
}
TEST_P(FrameRotation, KeepsG_RandomPoses) { expectGKeptUnderFrameRotation(GetParam(), {}); }
// The defaults bridge (bridge_max_gap, bridge_polylines) and trim stray line ends
// (line_end_trim 3) since the fifteenth session. With the bridging alone, trial 4 at rotation
// 1.2 rad and 2 cm noise failed (L1 4): a 5 m wall carrying the first voxel of the next wall
// at its end was noise in one grid alignment, and the trim makes it an l_w. Earlier (before
// the stubs, doc/features.md "Bridging") the same trial failed at every noise level.
// Below: the configuration feat10 measured, the defaults plus column-sized clusters never
// polylines (column_sized_polylines false: not a default, for the real splits' sake).
TEST_P(FrameRotation, KeepsG_RandomPoses_Bridged) {
    FittingParams fp;
    fp.bridge_max_gap = 6;
    fp.bridge_polylines = true;
    fp.line_end_trim = 3;
    fp.column_sized_polylines = false;
    expectGKeptUnderFrameRotation(GetParam(), fp);
}
INSTANTIATE_TEST_SUITE_P(Sigmas, FrameRotation, testing::Values(0.0, 0.01, 0.02));

}  // namespace
