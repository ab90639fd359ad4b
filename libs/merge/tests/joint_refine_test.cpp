// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/merge/joint_refine.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <vector>

namespace {
using coopmap::merge::correctionAt;
using coopmap::merge::KeyframeLink;
using coopmap::merge::refineJointly;
using coopmap::merge::RefineParams;
using mrpt::poses::CPose2D;

/// Two robots in one 40 m corridor: A walks it along +x with exact odometry, B walks it back
/// (heading pi) later. B's local map is bent: its odometry turns 0.1 deg more per metre than it
/// should (about 4 deg and 1.4 m sideways over the corridor), so no rigid transform makes the
/// two maps agree along the whole overlap.
struct Corridor {
    std::vector<CPose2D> truth_a, truth_b, map_a, map_b;
    std::vector<KeyframeLink> links;  ///< every B keyframe with the nearest A keyframe, truth
    explicit Corridor(double bend_deg_per_m = 0.1) {
        for (int k = 0; k <= 80; ++k) truth_a.emplace_back(0.5 * k, 0, 0);
        for (int k = 0; k < 80; ++k) truth_b.emplace_back(39.75 - 0.5 * k, 0.3, M_PI);
        map_a = truth_a;
        map_b.emplace_back(0, 0, 0);
        for (std::size_t k = 1; k < truth_b.size(); ++k) {
            const CPose2D step = truth_b[k] - truth_b[k - 1];
            const CPose2D bent(
                step.x(), step.y(), step.phi() + bend_deg_per_m * M_PI / 180 * step.norm());
            map_b.push_back(map_b.back() + bent);
        }
        for (std::size_t j = 0; j < truth_b.size(); ++j) {
            std::size_t best = 0;
            for (std::size_t i = 0; i < truth_a.size(); ++i)
                if (truth_a[i].distanceTo(truth_b[j]) < truth_a[best].distanceTo(truth_b[j]))
                    best = i;
            links.push_back({0,
                             static_cast<int>(best),
                             1,
                             static_cast<int>(j),
                             truth_b[j] - truth_a[best],
                             std::nullopt});
        }
    }
    /// The rigid merge's T_global_map of B: right at B's start (the far end of the corridor).
    [[nodiscard]] CPose2D rigidB() const { return truth_b.front() + (-map_b.front()); }
};

/// RMS over the links of |where the poses put B's keyframe - where the link does| [m].
double linkRms(const std::vector<std::vector<CPose2D>>& G, const std::vector<KeyframeLink>& links) {
    double se = 0;
    for (const auto& l : links) se += std::pow((G[0][l.ka] + l.T_a_b).distanceTo(G[1][l.kb]), 2);
    return std::sqrt(se / static_cast<double>(links.size()));
}

double maxError(const std::vector<CPose2D>& est, const std::vector<CPose2D>& truth) {
    double m = 0;
    for (std::size_t k = 0; k < est.size(); ++k) m = std::max(m, est[k].distanceTo(truth[k]));
    return m;
}

TEST(RefineJointly, BendsABentLocalMapOntoTheOtherRobotsOverTheWholeOverlap) {
    const Corridor c;
    const std::vector<std::optional<CPose2D>> T{CPose2D(), c.rigidB()};
    const auto r = refineJointly({c.map_a, c.map_b}, T, c.links, 0, RefineParams{});
    ASSERT_TRUE(r.applied) << r.note;
    EXPECT_EQ(r.links_used, c.links.size());
    EXPECT_EQ(r.links_dropped, 0U);
    // Before: right at B's start, over a metre off at its end.
    std::vector<std::vector<CPose2D>> rigid(2);
    for (const auto& P : c.map_a) rigid[0].push_back(P);
    for (const auto& P : c.map_b) rigid[1].push_back(c.rigidB() + P);
    EXPECT_GT(maxError(rigid[1], c.truth_b), 1.0);
    EXPECT_GT(linkRms(rigid, c.links), 0.4);
    EXPECT_NEAR(r.link_rms_before, linkRms(rigid, c.links), 1e-9);
    // After: the robots agree along the overlap. Nothing says which robot's map is the right
    // one, so the graph meets halfway: both maps are bent, each by about half B's error.
    EXPECT_LT(linkRms(r.T_global_keyframe, c.links), 0.03);
    EXPECT_NEAR(r.link_rms_after, linkRms(r.T_global_keyframe, c.links), 1e-9);
    EXPECT_LT(maxError(r.T_global_keyframe[1], c.truth_b), 0.6 * maxError(rigid[1], c.truth_b));
    EXPECT_LT(maxError(r.T_global_keyframe[0], c.truth_a), 0.6 * maxError(rigid[1], c.truth_b));
    // Bent, not broken: no step changes length by more than a few centimetres.
    EXPECT_LT(r.max_step_change, 0.03);
}

TEST(RefineJointly, AWrongLinkIsDroppedAndDoesNotBendTheMaps) {
    Corridor c;
    const std::vector<std::optional<CPose2D>> T{CPose2D(), c.rigidB()};
    auto links = c.links;
    links[40].T_a_b =
        CPose2D(links[40].T_a_b.x() + 3.0, links[40].T_a_b.y(), links[40].T_a_b.phi());
    const auto r = refineJointly({c.map_a, c.map_b}, T, links, 0, RefineParams{});
    ASSERT_TRUE(r.applied);
    // The wrong link, and at most its two neighbours (which it pulled in the first solve).
    ASSERT_GE(r.dropped.size(), 1U);
    EXPECT_LE(r.dropped.size(), 3U);
    EXPECT_NE(std::find(r.dropped.begin(), r.dropped.end(), 40U), r.dropped.end());
    EXPECT_LT(linkRms(r.T_global_keyframe, c.links), 0.03);
    const auto clean = refineJointly({c.map_a, c.map_b}, T, c.links, 0, RefineParams{});
    EXPECT_LT(maxError(r.T_global_keyframe[1], clean.T_global_keyframe[1]), 0.01);
}

TEST(RefineJointly, WithoutLinksTheRigidMergeStays) {
    const Corridor c;
    const std::vector<std::optional<CPose2D>> T{CPose2D(), c.rigidB()};
    const auto r = refineJointly({c.map_a, c.map_b}, T, {}, 0, RefineParams{});
    EXPECT_FALSE(r.applied);
    EXPECT_FALSE(r.note.empty());
    for (std::size_t k = 0; k < c.map_b.size(); ++k)
        EXPECT_LT(r.T_global_keyframe[1][k].distanceTo(c.rigidB() + c.map_b[k]), 1e-12);
    // Too few links between the pair: not refined either.
    RefineParams p;
    p.min_links = 200;
    EXPECT_FALSE(refineJointly({c.map_a, c.map_b}, T, c.links, 0, p).applied);
}

TEST(RefineJointly, MapsThatAgreeWithinTheLinksNoiseAreNotBent) {
    // B's map is right (no bend): the links agree with the rigid merge to numerical precision.
    const Corridor c(0.0);
    const std::vector<std::optional<CPose2D>> T{CPose2D(), c.rigidB()};
    const auto r = refineJointly({c.map_a, c.map_b}, T, c.links, 0, RefineParams{});
    EXPECT_FALSE(r.applied);
    EXPECT_NE(r.note.find("min_link_rms"), std::string::npos) << r.note;
    EXPECT_LT(r.link_rms_before, 1e-9);
    // With the gate off it is solved, and changes nothing.
    RefineParams p;
    p.min_link_rms = 0;
    const auto forced = refineJointly({c.map_a, c.map_b}, T, c.links, 0, p);
    ASSERT_TRUE(forced.applied);
    EXPECT_LT(maxError(forced.T_global_keyframe[1], c.truth_b), 1e-3);
}

TEST(RefineJointly, ARobotOutsideTheGlobalFrameIsLeftOut) {
    const Corridor c;
    const std::vector<std::optional<CPose2D>> T{CPose2D(), std::nullopt};
    const auto r = refineJointly({c.map_a, c.map_b}, T, c.links, 0, RefineParams{});
    EXPECT_FALSE(r.applied);
    EXPECT_TRUE(r.T_global_keyframe[1].empty());
    auto bad = c.links;
    bad[0].kb = 1000;
    EXPECT_THROW((void)refineJointly({c.map_a, c.map_b}, {CPose2D(), c.rigidB()}, bad, 0, {}),
                 std::invalid_argument);
}

TEST(CorrectionAt, InterpolatesBetweenKeyframesAndClampsAtTheEnds) {
    const std::vector<double> t{10, 20};
    const std::vector<CPose2D> c{CPose2D(0, 0, 0), CPose2D(1, -2, 0.2)};
    const auto m = correctionAt(t, c, 15);
    EXPECT_NEAR(m.x(), 0.5, 1e-12);
    EXPECT_NEAR(m.y(), -1.0, 1e-12);
    EXPECT_NEAR(m.phi(), 0.1, 1e-12);
    EXPECT_NEAR(correctionAt(t, c, 5).x(), 0, 1e-12);
    EXPECT_NEAR(correctionAt(t, c, 25).y(), -2, 1e-12);
    // Across +-pi the short way.
    const std::vector<CPose2D> w{CPose2D(0, 0, M_PI - 0.1), CPose2D(0, 0, -M_PI + 0.1)};
    EXPECT_NEAR(std::abs(correctionAt(t, w, 15).phi()), M_PI, 1e-9);
}

}  // namespace
