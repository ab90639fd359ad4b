// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/sim/geometry.h>
#include <gtest/gtest.h>

#include <random>

namespace coopmap::sim {
namespace {

Scene roomScene() {
    return parseScene(R"({
      "ceiling_height": 3,
      "walls": [{"id": "room", "closed": true, "points": [[0,0],[10,0],[10,6],[0,6]],
                 "openings": [{"at": 2, "width": 1, "height": 2}]}],
      "arc_walls": [{"id": "arc", "center": [5, 3], "radius": 1, "from_deg": 0, "to_deg": 90}],
      "round_columns": [{"id": "rc", "center": [2, 3], "radius": 0.5}],
      "rect_columns": [{"id": "bc", "center": [8, 3], "size": [1, 2]}],
      "beams": [{"id": "beam", "from": [0, 1], "to": [10, 1], "width": 0.4, "depth": 0.5}],
      "clutter": [{"id": "bin", "center": [5, 5], "size": [0.4, 0.4], "height": 0.5}],
      "robots": [{"waypoints": [[1,1],[9,1]]}]
    })",
                      "room.json");
}

const StructureInfo& structureOf(const SceneGeometry& g, const RayHit& h) {
    return g.structures().at(g.primitives().at(h.primitive).structure);
}

TEST(CastRay, HitsAKnownWallAtTheRightRange) {
    const SceneGeometry g(roomScene());
    // From (5, 4.5, 1) towards +y: wall y = 6 at 1.5 m.
    auto h = g.castRay({5, 4.5, 1}, {0, 1, 0}, 100);
    ASSERT_TRUE(h);
    EXPECT_NEAR(h->range, 1.5, 1e-12);
    EXPECT_EQ(structureOf(g, *h).id, "room");
    EXPECT_NEAR(h->normal.y(), -1, 1e-12);
    // Oblique, 30 deg up: the wall x = 10 from (9, 4.5, 1) at 1 / cos(30) m.
    const double e = M_PI / 6;
    h = g.castRay({9, 4.5, 1}, {std::cos(e), 0, std::sin(e)}, 100);
    ASSERT_TRUE(h);
    EXPECT_NEAR(h->range, 1 / std::cos(e), 1e-12);
    // Diagonal in the plane, across several grid cells, past the column's corner to the wall x
    // = 10.
    h = g.castRay({6.8, 5.8, 1.0}, Eigen::Vector3d(1, -1, 0).normalized(), 100);
    ASSERT_TRUE(h);
    EXPECT_NEAR(h->range, 3.2 * std::sqrt(2.0), 1e-9);
    EXPECT_EQ(structureOf(g, *h).id, "room");
}

TEST(CastRay, FloorCeilingBeamColumnsArcAndClutter) {
    const SceneGeometry g(roomScene());
    // Straight down to the floor and up into the beam's underside (ceiling 3 m, beam 0.5 m deep).
    auto h = g.castRay({6, 1, 0.85}, {0, 0, -1}, 100);
    ASSERT_TRUE(h);
    EXPECT_EQ(h->primitive, kFloorHit);
    EXPECT_NEAR(h->range, 0.85, 1e-12);
    h = g.castRay({6, 1, 0.85}, {0, 0, 1}, 100);
    ASSERT_TRUE(h);
    EXPECT_NEAR(h->range, 2.5 - 0.85, 1e-12);
    EXPECT_EQ(structureOf(g, *h).type, StructureType::Beam);
    h = g.castRay({6, 4.5, 0.85}, {0, 0, 1}, 100);
    ASSERT_TRUE(h);
    EXPECT_EQ(h->primitive, kCeilingHit);
    // Round column radius 0.5 at (2, 3): from (4, 3) towards -x at 1.5 m.
    h = g.castRay({4, 3, 1}, {-1, 0, 0}, 100);
    ASSERT_TRUE(h);
    EXPECT_NEAR(h->range, 1.5, 1e-12);
    EXPECT_EQ(structureOf(g, *h).type, StructureType::RoundColumn);
    // Rectangular column 1 x 2 at (8, 3): its face x = 7.5.
    h = g.castRay({6.5, 3.5, 1}, {1, 0, 0}, 100);
    ASSERT_TRUE(h);
    EXPECT_NEAR(h->range, 1.0, 1e-12);
    EXPECT_EQ(structureOf(g, *h).type, StructureType::RectColumn);
    // The arc (first quadrant of a 1 m circle around (5, 3)) from its centre, at 45 deg.
    h = g.castRay({5, 3, 1}, Eigen::Vector3d(1, 1, 0).normalized(), 100);
    ASSERT_TRUE(h);
    EXPECT_NEAR(h->range, 1.0, 1e-12);
    EXPECT_EQ(structureOf(g, *h).type, StructureType::WallArc);
    // ... but not in the third quadrant, where the arc is open.
    h = g.castRay({5, 3, 1}, Eigen::Vector3d(-1, -1, 0).normalized(), 100);
    ASSERT_TRUE(h);
    EXPECT_NE(structureOf(g, *h).type, StructureType::WallArc);
    // The low bin (0.5 m) is hit at 0.3 m height, missed at 1 m.
    h = g.castRay({5, 4, 0.3}, {0, 1, 0}, 100);
    ASSERT_TRUE(h);
    EXPECT_NEAR(h->range, 0.8, 1e-12);
    EXPECT_EQ(structureOf(g, *h).type, StructureType::Clutter);
    h = g.castRay({5, 4, 1.0}, {0, 1, 0}, 100);
    ASSERT_TRUE(h);
    EXPECT_EQ(structureOf(g, *h).id, "room");
}

TEST(CastRay, DoorIsAGapWithALintel) {
    const SceneGeometry g(roomScene());
    // The opening is 2..3 m along the first wall (y = 0), 2 m high.
    auto h = g.castRay({2.5, 1.5, 1}, {0, -1, 0}, 20);
    EXPECT_FALSE(h && h->range < 1.6) << "ray through the door hit at " << h->range;
    h = g.castRay({2.5, 1.5, 1}, Eigen::Vector3d(0, -1, 1.2).normalized(), 20);
    ASSERT_TRUE(h);  // lintel at z in [2, 3] above the door: hit at y = 0, z = 2.8
    EXPECT_NEAR(h->range, 1.5 * Eigen::Vector2d(1, 1.2).norm(), 1e-9);
    EXPECT_EQ(g.primitives()[h->primitive].part, -1);
    // The wall is split into pieces around the door; the closed room joins the first and last.
    const auto& room = g.structures()[0];
    EXPECT_EQ(room.type, StructureType::MultiCorner);
    ASSERT_EQ(room.pieces.size(), 1u);
    EXPECT_EQ(room.pieces[0].size(), 6u);  // (3,0) (10,0) (10,6) (0,6) (0,0) (2,0)
}

TEST(CastRay, MatchesBruteForceOnRandomRays) {
    const SceneGeometry grid(roomScene(), M_PI / 3, 2 * M_PI / 3, 1.0);
    const SceneGeometry one_cell(roomScene(), M_PI / 3, 2 * M_PI / 3, 100.0);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> ux(0.2, 9.8), uy(0.2, 5.8), ua(-M_PI, M_PI),
        ue(-0.3, 0.3);
    int hits = 0;
    for (int i = 0; i < 5000; ++i) {
        const Eigen::Vector3d o(ux(rng), uy(rng), 0.85);
        const double a = ua(rng), e = ue(rng);
        const Eigen::Vector3d d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
        const auto h1 = grid.castRay(o, d, 100), h2 = one_cell.castRay(o, d, 100);
        ASSERT_EQ(h1.has_value(), h2.has_value()) << i;
        if (!h1) continue;
        ++hits;
        ASSERT_NEAR(h1->range, h2->range, 1e-9) << i;
    }
    EXPECT_GT(hits, 4900);  // enclosed room: almost every ray hits (except through the door)
}

TEST(CastRay, NothingWithinMaxRange) {
    const SceneGeometry g(roomScene());
    EXPECT_FALSE(g.castRay({5, 4.5, 1}, {0, 1, 0}, 1.0));
}

}  // namespace
}  // namespace coopmap::sim
