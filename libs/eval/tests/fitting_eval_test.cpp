// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/eval/fitting_eval.h"

#include <gtest/gtest.h>

#include <cmath>

namespace {
using namespace coopmap;
using features::FeatureType;
using sim::StructureType;

/// An L-shaped wall (corner at (4, 0)), a round column, a rectangular column and a low bin.
sim::Scene scene() {
    sim::Scene s;
    s.name = "test";
    sim::WallPolyline w;
    w.id = "wall";
    w.points = {{0, 0}, {4, 0}, {4, 3}};
    s.walls.push_back(w);
    s.round_columns.push_back({"round", {2, 2}, 0.3, 80});
    s.rect_columns.push_back({"rect", {1, 2}, {0.6, 0.6}, 0, 80});
    sim::Clutter c;
    c.id = "bin";
    c.center = {3, 1.5};
    c.size = {0.4, 0.4};
    c.height = 0.7;
    s.clutter.push_back(c);
    return s;
}

int structureIndex(const sim::SceneGeometry& g, const std::string& id) {
    for (std::size_t i = 0; i < g.structures().size(); ++i)
        if (g.structures()[i].id == id) return static_cast<int>(i);
    return -1;
}

std::vector<Eigen::Vector2d> onSegment(Eigen::Vector2d a,
                                       Eigen::Vector2d b,
                                       int n,
                                       double off = 0) {
    std::vector<Eigen::Vector2d> out;
    const Eigen::Vector2d d = (b - a).normalized(), nrm(-d.y(), d.x());
    for (int i = 0; i < n; ++i) out.push_back(a + (b - a) * (i + 0.5) / n + off * nrm);
    return out;
}

std::vector<Eigen::Vector2d> onCircle(Eigen::Vector2d c, double r, double a0, double a1, int n) {
    std::vector<Eigen::Vector2d> out;
    for (int i = 0; i < n; ++i) {
        const double a = a0 + (a1 - a0) * i / (n - 1);
        out.push_back(c + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    return out;
}

features::Feature feature(FeatureType t, int cluster) {
    features::Feature f;
    f.type = t;
    f.cluster = cluster;
    return f;
}

struct Fixture {
    sim::SceneGeometry g{scene()};
    eval::TruthItem wallRun(StructureType t, int first, int last) const {
        return {"wall", structureIndex(g, "wall"), t, 0, first, last, 0, {}};
    }
    eval::TruthItem round() const {
        return {"round", structureIndex(g, "round"), StructureType::RoundColumn, -1, -1, -1, 0, {}};
    }
    eval::TruthItem rect(int faces) const {
        return {
            "rect", structureIndex(g, "rect"), StructureType::RectColumn, -1, -1, -1, faces, {}};
    }
    // The rectangular column's faces towards -x and -y (0.6 m sides around (1, 2)).
    static std::vector<Eigen::Vector2d> rectPoints() {
        auto a = onSegment({0.7, 2.3}, {0.7, 1.7}, 5);
        const auto b = onSegment({0.7, 1.7}, {1.3, 1.7}, 5);
        a.insert(a.end(), b.begin(), b.end());
        return a;
    }
    static std::vector<Eigen::Vector2d> cornerPoints() {
        auto a = onSegment({0.5, 0}, {4, 0}, 20);
        const auto b = onSegment({4, 0}, {4, 2.5}, 15);
        a.insert(a.end(), b.begin(), b.end());
        return a;
    }
};

TEST(DistanceToPrimitive, ExactOnEachKind) {
    sim::Primitive seg;
    seg.kind = sim::Primitive::Kind::Segment;
    seg.a = {0, 0};
    seg.b = {2, 0};
    EXPECT_NEAR(eval::distanceToPrimitive(seg, {1, 0.3}), 0.3, 1e-12);
    EXPECT_NEAR(eval::distanceToPrimitive(seg, {3, 0}), 1.0, 1e-12);
    sim::Primitive cyl;
    cyl.kind = sim::Primitive::Kind::Cylinder;
    cyl.a = {1, 1};
    cyl.radius = 0.5;
    EXPECT_NEAR(eval::distanceToPrimitive(cyl, {1, 2}), 0.5, 1e-12);
    EXPECT_NEAR(eval::distanceToPrimitive(cyl, {1, 1.25}), 0.25, 1e-12);
    sim::Primitive box;
    box.kind = sim::Primitive::Kind::Box;
    box.a = {0, 0};
    box.b = {1, 0.5};
    box.cos_yaw = std::cos(M_PI / 2);
    box.sin_yaw = std::sin(M_PI / 2);  // long side along world y
    EXPECT_NEAR(eval::distanceToPrimitive(box, {0, 1.5}), 0.5, 1e-12);
    EXPECT_NEAR(eval::distanceToPrimitive(box, {0.8, 0}), 0.3, 1e-12);
    EXPECT_NEAR(eval::distanceToPrimitive(box, {0.1, 0}), 0.4, 1e-12);  // inside: to the outline
    sim::Primitive arc;
    arc.kind = sim::Primitive::Kind::Arc;
    arc.a = {0, 0};
    arc.radius = 2;
    arc.angle_from = 0;
    arc.angle_span = M_PI / 2;
    EXPECT_NEAR(eval::distanceToPrimitive(arc, {0, 2.5}), 0.5, 1e-12);
    EXPECT_NEAR(
        eval::distanceToPrimitive(arc, {0, -2}), std::sqrt(8.0), 1e-12);  // nearest end (2, 0)
}

TEST(ScoreKeyframe, RightTypesOnTheirStructuresAreAllCorrect) {
    Fixture fx;
    features::KeyframeFeatures kf;
    kf.features = {
        feature(FeatureType::p_f, 0), feature(FeatureType::a_c, 1), feature(FeatureType::r_c, 2)};
    const std::vector<std::vector<Eigen::Vector2d>> clusters = {
        Fixture::cornerPoints(), onCircle({2, 2}, 0.3, M_PI, 1.5 * M_PI, 8), Fixture::rectPoints()};
    const std::vector<eval::TruthItem> items = {
        fx.wallRun(StructureType::Corner, 0, 1), fx.round(), fx.rect(2)};
    const auto s = eval::scoreKeyframe(kf, clusters, fx.g, items, {});
    EXPECT_EQ(s.feature_item, (std::vector<int>{0, 1, 2}));
    EXPECT_EQ(s.item_feature, (std::vector<int>{0, 1, 2}));
    EXPECT_EQ(s.truth, (std::array<int, 6>{0, 0, 1, 0, 1, 1}));
    EXPECT_EQ(s.correct, s.truth);
    EXPECT_EQ(s.wrong, (std::array<int, 6>{}));
}

TEST(ScoreKeyframe, WrongTypeIsAMissAndAWrongFit) {
    Fixture fx;
    features::KeyframeFeatures kf;
    kf.features = {feature(FeatureType::l_w, 0)};
    const std::vector<eval::TruthItem> items = {fx.wallRun(StructureType::Corner, 0, 1)};
    const auto s = eval::scoreKeyframe(kf, {Fixture::cornerPoints()}, fx.g, items, {});
    EXPECT_EQ(s.truth[2], 1);
    EXPECT_EQ(s.correct[2], 0);
    EXPECT_EQ(s.wrong[0], 1);
    EXPECT_EQ(s.item_miss[0], eval::MissReason::OtherType);
}

TEST(ScoreKeyframe, SplitWallCountsOnceAndTheDuplicateIsWrong) {
    Fixture fx;
    features::KeyframeFeatures kf;
    kf.features = {feature(FeatureType::l_w, 0), feature(FeatureType::l_w, 1)};
    const std::vector<std::vector<Eigen::Vector2d>> clusters = {onSegment({0.2, 0}, {1.8, 0}, 11),
                                                                onSegment({2.2, 0}, {3.5, 0}, 9)};
    const std::vector<eval::TruthItem> items = {fx.wallRun(StructureType::WallLine, 0, 0)};
    const auto s = eval::scoreKeyframe(kf, clusters, fx.g, items, {});
    EXPECT_EQ(s.correct[0], 1);
    EXPECT_EQ(s.wrong[0], 1);
    EXPECT_EQ(s.item_feature[0], 0);  // the one with more points on the wall
}

// A feature bridged across a shadow (Feature::joined) votes with the points of both clusters:
// one correct l_w, no duplicate; its points off the wall count against it like its own.
TEST(ScoreKeyframe, BridgedFeatureVotesWithTheJoinedClustersPoints) {
    Fixture fx;
    features::KeyframeFeatures kf;
    auto f = feature(FeatureType::l_w, 0);
    f.points.assign({0, 1, 2});
    f.joined.push_back({1, {0, 1, 2, 3, 4, 5, 6, 7, 8}});
    kf.features = {f};
    const std::vector<eval::TruthItem> items = {fx.wallRun(StructureType::WallLine, 0, 0)};
    // Its own cluster has 3 points on the wall, the joined one 9: the feature is on the wall.
    auto off = onSegment({2.2, 1}, {3.5, 1}, 9);  // 1 m off the wall: on nothing
    auto s = eval::scoreKeyframe(
        kf, {onSegment({0.2, 0}, {1.8, 0}, 3), onSegment({2.2, 0}, {3.5, 0}, 9)}, fx.g, items, {});
    EXPECT_EQ(s.correct[0], 1);
    EXPECT_EQ(s.wrong[0], 0);
    EXPECT_EQ(s.feature_item[0], 0);
    // The joined points on nothing: 3 of 12 on the wall, under min_point_share.
    s = eval::scoreKeyframe(kf, {onSegment({0.2, 0}, {1.8, 0}, 3), off}, fx.g, items, {});
    EXPECT_EQ(s.feature_item[0], -1);
    EXPECT_EQ(s.wrong[0], 1);
}

TEST(ScoreKeyframe, PointsOffEveryStructureAreNotExtractedAndTheirFeatureIsWrong) {
    Fixture fx;
    features::KeyframeFeatures kf;
    kf.features = {feature(FeatureType::l_w, 0)};
    const std::vector<eval::TruthItem> items = {fx.wallRun(StructureType::WallLine, 0, 0)};
    // 0.3 m off the wall: beyond the 0.15 m tolerance.
    auto s = eval::scoreKeyframe(kf, {onSegment({0.2, 0}, {3.5, 0}, 20, 0.3)}, fx.g, items, {});
    EXPECT_EQ(s.feature_item[0], -1);
    EXPECT_EQ(s.item_miss[0], eval::MissReason::NotExtracted);
    EXPECT_EQ(s.wrong[0], 1);
    // 0.1 m off: within it.
    s = eval::scoreKeyframe(kf, {onSegment({0.2, 0}, {3.5, 0}, 20, 0.1)}, fx.g, items, {});
    EXPECT_EQ(s.correct[0], 1);
    EXPECT_EQ(s.wrong[0], 0);
}

TEST(ScoreKeyframe, MixedClusterBelongsToTheMajorityOnlyAboveTheShare) {
    Fixture fx;
    features::KeyframeFeatures kf;
    kf.features = {feature(FeatureType::l_w, 0)};
    const std::vector<eval::TruthItem> items = {fx.wallRun(StructureType::WallLine, 0, 0)};
    auto pts = onSegment({0.2, 0}, {3.5, 0}, 6);
    for (const auto& q : onSegment({0.2, 1}, {3.5, 1}, 7)) pts.push_back(q);  // 7 of 13 on nothing
    auto s = eval::scoreKeyframe(kf, {pts}, fx.g, items, {});
    EXPECT_EQ(s.feature_item[0], -1);
    EXPECT_EQ(s.item_miss[0], eval::MissReason::Merged);  // 6 of its points in another's cluster
    s = eval::scoreKeyframe(kf, {pts}, fx.g, items, {.min_point_share = 0.4});
    EXPECT_EQ(s.feature_item[0], 0);
}

TEST(ScoreKeyframe, NoiseClusterOnAStructureSaysNoise) {
    Fixture fx;
    features::KeyframeFeatures kf;  // no feature: the cluster fitted no type
    const std::vector<eval::TruthItem> items = {fx.round()};
    const auto s = eval::scoreKeyframe(kf, {onCircle({2, 2}, 0.3, 0, 2, 8)}, fx.g, items, {});
    EXPECT_EQ(s.cluster_item[0], 0);
    EXPECT_EQ(s.item_miss[0], eval::MissReason::Noise);
    EXPECT_EQ(s.truth[4], 1);
    EXPECT_EQ(s.correct[4], 0);
}

TEST(ScoreKeyframe, OneFacedColumnIsNotScoredAndNotWrong) {
    Fixture fx;
    features::KeyframeFeatures kf;
    kf.features = {feature(FeatureType::l_w, 0)};
    const std::vector<eval::TruthItem> items = {fx.rect(1)};
    const auto s = eval::scoreKeyframe(kf, {onSegment({0.7, 2.3}, {0.7, 1.7}, 5)}, fx.g, items, {});
    EXPECT_EQ(s.item_miss[0], eval::MissReason::NotScored);
    EXPECT_EQ(s.truth, (std::array<int, 6>{}));
    EXPECT_EQ(s.wrong, (std::array<int, 6>{}));
    const auto s1 = eval::scoreKeyframe(
        kf, {onSegment({0.7, 2.3}, {0.7, 1.7}, 5)}, fx.g, items, {.rect_min_faces = 1});
    EXPECT_EQ(s1.truth[5], 1);
    EXPECT_EQ(s1.wrong[0], 1);
}

TEST(ScoreKeyframe, FeatureOnUnlistedClutterIsWrong) {
    Fixture fx;
    features::KeyframeFeatures kf;
    kf.features = {feature(FeatureType::a_c, 0)};
    // The bin (0.4 m box at (3, 1.5)) is not a feature structure: truth does not list it.
    const auto s = eval::scoreKeyframe(kf, {onSegment({2.8, 1.3}, {3.2, 1.3}, 5)}, fx.g, {}, {});
    EXPECT_EQ(s.feature_item[0], -1);
    EXPECT_EQ(s.wrong[4], 1);
}

}  // namespace

namespace {
// An L of two wall polylines (truth joins their runs at the seen vertex, sim::visibleStructures):
// the corner's points on both walls belong to the one joined item.
TEST(ScoreKeyframe, JoinedRunsOfTwoWallsAreOneItem) {
    sim::Scene s;
    s.name = "l";
    sim::WallPolyline a, b;
    a.id = "a";
    a.points = {{0, 0}, {4, 0}};
    b.id = "b";
    b.points = {{4, 0}, {4, 3}};
    s.walls = {a, b};
    const sim::SceneGeometry g(s);
    features::KeyframeFeatures kf;
    kf.features = {feature(FeatureType::p_f, 0)};
    eval::TruthItem corner{"a", structureIndex(g, "a"), StructureType::Corner, 0, 0, 0, 0, {}};
    corner.joined.push_back({structureIndex(g, "b"), 0, 0, 0});
    const auto sc = eval::scoreKeyframe(
        kf, {Fixture::cornerPoints()}, g, std::vector<eval::TruthItem>{corner}, {});
    EXPECT_EQ(sc.correct[2], 1);
    EXPECT_EQ(sc.wrong, (std::array<int, 6>{}));
    // Without the join the points of b are on nothing listed, and those of a are only 57 % of
    // the cluster: the p_f still belongs to a's item but a is a line, so the p_f is wrong.
    corner.joined.clear();
    corner.type = StructureType::WallLine;
    const auto s2 = eval::scoreKeyframe(
        kf, {Fixture::cornerPoints()}, g, std::vector<eval::TruthItem>{corner}, {});
    EXPECT_EQ(s2.correct[0], 0);
    EXPECT_EQ(s2.wrong[2], 1);
}
}  // namespace
