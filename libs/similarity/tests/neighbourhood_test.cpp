// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/features/extraction.h>
#include <coopmap/features/keyframe_features.h>
#include <coopmap/similarity/match.h>
#include <coopmap/test/room2d.h>
#include <gtest/gtest.h>
#include <mrpt/math/wrap2pi.h>

#include <algorithm>
#include <numeric>

namespace {
using namespace coopmap::similarity;
using mrpt::poses::CPose2D;

constexpr double kRange = 1.8;  // [m] a short-range scanner: each scan sees little structure

/// A 25 m corridor, 3 m wide: doorways at irregular places in one wall, two alcoves in the other,
/// three square columns.
std::vector<coopmap::test::Segment2D> corridor() {
    std::vector<coopmap::test::Segment2D> w;
    const auto poly = [&w](std::vector<Eigen::Vector2d> v) {
        for (std::size_t i = 0; i + 1 < v.size(); ++i) w.push_back({v[i], v[i + 1]});
    };
    poly({{-3, -1.5},
          {6, -1.5},
          {6, -2.3},
          {7.5, -2.3},
          {7.5, -1.5},
          {14, -1.5},
          {14, -2},
          {15, -2},
          {15, -1.5},
          {22, -1.5}});
    for (const auto& [x0, x1] : std::vector<std::pair<double, double>>{{-3, 0.5},
                                                                       {1.5, 2.5},
                                                                       {3.4, 5.8},
                                                                       {6.6, 7.4},
                                                                       {8.5, 11},
                                                                       {12, 12.8},
                                                                       {13.6, 16},
                                                                       {17, 18.2},
                                                                       {19, 22}})
        poly({{x0, 1.5}, {x1, 1.5}});
    for (const auto& [cx, cy] :
         std::vector<std::pair<double, double>>{{3, -0.9}, {9.7, 0.9}, {16.5, -0.9}})
        poly({{cx - 0.2, cy - 0.2},
              {cx + 0.2, cy - 0.2},
              {cx + 0.2, cy + 0.2},
              {cx - 0.2, cy + 0.2},
              {cx - 0.2, cy - 0.2}});
    return w;
}

int featureCount(const KeyframeDescriptor& d) { return std::accumulate(d.G.begin(), d.G.end(), 0); }

/// Keyframes every 0.5 m along `path` (world poses) in room2d(), the scan's returns cut at kRange;
/// the map frame is the first pose.
std::vector<KeyframeDescriptor> drive(const std::vector<CPose2D>& path, unsigned seed) {
    std::mt19937 rng(seed);
    const coopmap::features::ExtractionParams ep;
    const coopmap::features::FittingParams fp;
    std::vector<KeyframeDescriptor> out;
    for (const auto& pose : path) {
        const auto scan = coopmap::test::castScan2d(corridor(), pose, 0.01, rng);
        std::vector<Eigen::Vector2d> pts;
        for (const auto& p : scan.points())
            if (p.norm() <= kRange) pts.push_back(p);
        const auto ex = coopmap::features::extractClusters2D(pts, ep);
        const auto kf = coopmap::features::fitFeatures(ex.clusters, fp);
        auto d = describeKeyframe(static_cast<int>(out.size()), kf, ex.clusters, fp.canonical_size);
        d.T_map_sensor = pose - path.front();
        out.push_back(std::move(d));
    }
    return out;
}

std::vector<CPose2D> line(double x0, double x1, double y, double phi) {
    std::vector<CPose2D> p;
    for (double x = x0; x <= x1 + 1e-9; x += 0.5) p.emplace_back(x, y, phi);
    return p;
}

// Robot A drives the whole corridor, robot B a stretch of it (maps: their first poses). Every one
// of B's scans holds fewer than min_features features, so the paper's single-keyframe descriptor
// leaves B out of the funnel; fitted on 3 m of path around each keyframe, the features find the
// overlap, with the right transform.
TEST(DescribeNeighbourhoods, AKeyframeWithTooFewFeaturesMatchesWithItsNeighbours) {
    const auto pa = line(0, 18, 0, 0.05), pb = line(2.25, 7.75, 0.2, -0.05);
    const auto a = drive(pa, 1), b = drive(pb, 2);
    MatchParams p;
    p.attribute.keep_fraction = 0.5;  // a small problem: keep more than the paper's 15 %
    for (const auto& d : b) ASSERT_LT(featureCount(d), p.attribute.min_features) << d.keyframe;
    const auto single = matchKeyframes(a, b, p);
    EXPECT_EQ(single.funnel.attribute, 0u);
    EXPECT_FALSE(single.best.has_value());

    DescriptorParams dp;
    dp.neighbours = 6;
    dp.neighbour_distance = 3.0;
    const auto an = describeNeighbourhoods(a, dp, {}, {});
    const auto bn = describeNeighbourhoods(b, dp, {}, {});
    ASSERT_EQ(bn.size(), b.size());
    std::size_t enough = 0;
    for (std::size_t j = 0; j < b.size(); ++j) {
        enough += featureCount(bn[j]) >= p.attribute.min_features;
        // Only the features change: the ICP and verification clouds stay the keyframe's own.
        EXPECT_EQ(bn[j].points.size(), b[j].points.size());
        EXPECT_EQ(bn[j].T_map_sensor->distanceTo(*b[j].T_map_sensor), 0.0);
    }
    EXPECT_EQ(enough, b.size());
    // Seen 1.8 m deep, this corridor also fits itself half-turned (submap scores 0.16-0.19
    // against 0.12 for the truth): the candidate-level ambiguity test, when on, refuses the
    // pair. The descriptors are what this test is about: it is off (the default) below.
    p.icp.ambiguity_ratio = 2;
    const auto refused = matchKeyframes(an, bn, p);
    EXPECT_FALSE(refused.best.has_value());
    EXPECT_TRUE(std::any_of(refused.candidates.begin(),
                            refused.candidates.end(),
                            [](const Candidate& c) { return c.ambiguous; }));
    p.icp.ambiguity_ratio = 0;
    const auto r = matchKeyframes(an, bn, p);
    ASSERT_TRUE(r.best.has_value()) << "no accepted pair";
    const auto ia = static_cast<std::size_t>(r.best->a), jb = static_cast<std::size_t>(r.best->b);
    EXPECT_LT(pa[ia].distanceTo(pb[jb]), 1.0) << ia << "," << jb << " is not an overlap";
    const CPose2D truth = pb[jb] - pa[ia];
    // A 1.8 m scanner in a corridor pins the pose along its axis only loosely.
    EXPECT_LT(r.best->T_a_b.distanceTo(truth), 0.15);
    EXPECT_LT(std::abs(mrpt::math::wrapToPi(r.best->T_a_b.phi() - truth.phi())), 0.02);
}

TEST(NeighbourhoodPoints, MovesTheNeighboursIntoTheCentresFrame) {
    std::vector<KeyframeDescriptor> seq(5);
    for (int k = 0; k < 5; ++k) {
        seq[static_cast<std::size_t>(k)].points = {Eigen::Vector2d(1, 0)};
        // Keyframes 1 m apart along x, each turned a quarter turn more.
        seq[static_cast<std::size_t>(k)].T_map_sensor = CPose2D(k, 0, k * M_PI / 2);
    }
    // Radius 1 around keyframe 2: keyframes 1..3; the centre's own point first.
    const auto pts = neighbourhoodPoints(seq, 2, 1, 10.0);
    ASSERT_EQ(pts.size(), 3u);
    EXPECT_LT((pts[0] - Eigen::Vector2d(1, 0)).norm(), 1e-12);
    // Keyframe 1's point (1, 0) is at map (1, 1); seen from keyframe 2 (at (2, 0), facing -x):
    // (1, -1). Keyframe 3's, at map (3, -1): (-1, 1).
    EXPECT_LT((pts[1] - Eigen::Vector2d(1, -1)).norm(), 1e-9);
    EXPECT_LT((pts[2] - Eigen::Vector2d(-1, 1)).norm(), 1e-9);
    // The distance limit drops keyframes whose sensor is farther than it.
    EXPECT_EQ(neighbourhoodPoints(seq, 2, 2, 1.5).size(), 3u);
    EXPECT_EQ(neighbourhoodPoints(seq, 2, 2, 2.5).size(), 5u);
    // Without poses: the keyframe's own points.
    seq[2].T_map_sensor.reset();
    EXPECT_EQ(neighbourhoodPoints(seq, 2, 2, 10.0).size(), 1u);
}

TEST(DescribeNeighbourhoods, NoNeighboursIsThePapersDescriptor) {
    const auto a = drive(line(0, 4, 0, 0.05), 3);
    const auto same = describeNeighbourhoods(a, DescriptorParams{}, {}, {});
    ASSERT_EQ(same.size(), a.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_EQ(same[k].G, a[k].G);
        EXPECT_EQ(same[k].grid.masks, a[k].grid.masks);
    }
}

}  // namespace
