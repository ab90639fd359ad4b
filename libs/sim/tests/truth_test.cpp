// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/sim/truth.h>
#include <gtest/gtest.h>

#include <algorithm>

namespace coopmap::sim {
namespace {

// An L-shaped wall (one corner), a straight wall, a round column, a low bench and a tall rect
// column far outside the 10 m window.
Scene scene() {
    return parseScene(R"({"ceiling_height": 3,
      "walls": [{"id": "corner", "points": [[0, 6], [0, 0], [8, 0]]},
                {"id": "straight", "points": [[10, 2], [10, 9]]},
                {"id": "zigzag", "points": [[2, 9], [4, 9], [4, 11], [6, 11]]},
                {"id": "far", "points": [[30, -5], [30, 5]]},
                {"id": "parapet", "points": [[2, 7.5], [7, 7.5]], "height": 0.8}],
      "round_columns": [{"id": "pillar", "center": [6, 4], "radius": 0.3}],
      "clutter": [{"id": "bench", "center": [3, 2], "size": [1, 0.4], "height": 0.45}],
      "robots": [{"waypoints": [[4, 4], [5, 4]]}]})",
                      "truth.json");
}

TEST(VisibleStructures, TypesFollowWhatTheKeyframeSees) {
    const Scene s = scene();
    const SceneGeometry g(s);
    LidarModelParams lp;
    lp.range_noise = 0;
    lp.dropout = 0;
    const Vlp16Simulator sim(g, lp);
    const RobotMotion m(s.robots[0], MotionParams{.bump_roll = 0, .bump_pitch = 0}, 0.0, 1);
    Eigen::Isometry3d T_rs = Eigen::Isometry3d::Identity();
    T_rs.translation().z() = 0.85;
    std::mt19937_64 rng(1);
    const LidarTurn turn = sim.simulateTurn(m, T_rs, 0.0, 0.0, rng);
    const auto vis = visibleStructures(turn, g, m.isoWorldRobot(0) * T_rs, TruthParams{});
    const auto find = [&](const std::string& id) {
        return std::find_if(vis.begin(), vis.end(), [&](const VisibleStructure& v) {
            return g.structures()[v.structure].id == id;
        });
    };
    ASSERT_NE(find("corner"), vis.end());
    EXPECT_EQ(find("corner")->type, StructureType::Corner);
    ASSERT_NE(find("straight"), vis.end());
    EXPECT_EQ(find("straight")->type, StructureType::WallLine);
    ASSERT_NE(find("pillar"), vis.end());
    EXPECT_EQ(find("pillar")->type, StructureType::RoundColumn);
    EXPECT_EQ(find("far"), vis.end());      // 26 m away: outside the 10 m window
    EXPECT_EQ(find("bench"), vis.end());    // clutter is not a feature
    EXPECT_EQ(find("parapet"), vis.end());  // lower than H_min
    const auto G = attributeVector(vis);
    EXPECT_EQ(G[static_cast<int>(StructureType::Corner)], 1);
    EXPECT_EQ(G[static_cast<int>(StructureType::RoundColumn)], 1);
    EXPECT_EQ(G[static_cast<int>(StructureType::WallArc)], 0);
}

/// A turn with hits every 5 cm along the given parts of a wall (at 1 m height).
LidarTurn hitsAlong(const SceneGeometry& g, const std::string& id, const std::vector<int>& parts) {
    LidarTurn turn;
    for (std::size_t i = 0; i < g.primitives().size(); ++i) {
        const auto& p = g.primitives()[i];
        if (g.structures()[p.structure].id != id || p.part < 0) continue;
        if (std::find(parts.begin(), parts.end(), p.part) == parts.end()) continue;
        const double len = (p.b - p.a).norm();
        for (double u = 0.025; u < len; u += 0.05) {
            LidarReturn r;
            r.primitive = static_cast<int>(i);
            const Eigen::Vector2d q = p.a + (p.b - p.a) * (u / len);
            r.world = Eigen::Vector3f(static_cast<float>(q.x()), static_cast<float>(q.y()), 1.0f);
            turn.returns.push_back(r);
        }
    }
    return turn;
}

TEST(VisibleStructures, SeenLegsDecideLineCornerOrMultiCorner) {
    const Scene s = scene();
    const SceneGeometry g(s);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(4, 4, 0.85);
    const auto typeOf = [&](const std::string& id, const std::vector<int>& parts) {
        const auto v = visibleStructures(hitsAlong(g, id, parts), g, T, TruthParams{});
        EXPECT_EQ(v.size(), 1u) << id;
        return v.empty() ? StructureType::Beam : v[0].type;
    };
    EXPECT_EQ(typeOf("corner", {0, 1}), StructureType::Corner);
    EXPECT_EQ(typeOf("corner", {1}), StructureType::WallLine);  // the other leg hidden: a line
    EXPECT_EQ(typeOf("zigzag", {0, 1, 2}), StructureType::MultiCorner);
    EXPECT_EQ(typeOf("zigzag", {1, 2}), StructureType::Corner);
    // Two legs seen with the one between them hidden: two separate lines.
    const auto v = visibleStructures(hitsAlong(g, "zigzag", {0, 2}), g, T, TruthParams{});
    ASSERT_EQ(v.size(), 2u);
    EXPECT_EQ(v[0].type, StructureType::WallLine);
    EXPECT_EQ(v[1].type, StructureType::WallLine);
    EXPECT_EQ(v[0].first_part, 0);
    EXPECT_EQ(v[1].first_part, 2);
    // Hits above z_max (2.5 m) do not count.
    LidarTurn high = hitsAlong(g, "corner", {0, 1});
    for (auto& r : high.returns) r.world.z() = 2.8f;
    EXPECT_TRUE(visibleStructures(high, g, T, TruthParams{}).empty());
}

/// Hits every 5 cm along the parts of several walls.
LidarTurn hitsAlongAll(const SceneGeometry& g,
                       const std::vector<std::pair<std::string, std::vector<int>>>& walls) {
    LidarTurn turn;
    for (const auto& [id, parts] : walls) {
        const LidarTurn t = hitsAlong(g, id, parts);
        turn.returns.insert(turn.returns.end(), t.returns.begin(), t.returns.end());
    }
    return turn;
}

// The scene files model an L of walls as two polylines (teaching's north_wing and open_end):
// a keyframe that sees both legs and the vertex they share sees one corner, as a human labels
// it and as the points show it; with the vertex unseen they stay two lines.
TEST(VisibleStructures, TwoWallsMeetingAtASeenVertexAreOneFeature) {
    const Scene s = parseScene(
        R"({"walls": [{"id": "west", "points": [[0, 6], [0, 0]]},
                      {"id": "south", "points": [[0, 0], [8, 0]]},
                      {"id": "south2", "points": [[8, 0], [12, 0], [12, 3]]},
                      {"id": "alone", "points": [[3, 3], [5, 3]]}],
      "robots": [{"waypoints": [[4, 4], [5, 4]]}]})",
        "l.json");
    const SceneGeometry g(s);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(4, 4, 0.85);
    const auto idOf = [&](int si) { return g.structures()[static_cast<std::size_t>(si)].id; };
    // west + south: one p_f, the other wall listed as joined.
    auto v = visibleStructures(hitsAlongAll(g, {{"west", {0}}, {"south", {0}}}), g, T, {});
    ASSERT_EQ(v.size(), 1u);
    EXPECT_EQ(v[0].type, StructureType::Corner);
    ASSERT_EQ(v[0].joined.size(), 1u);
    EXPECT_EQ(idOf(v[0].structure), "south");  // the run with more cells reports the item
    EXPECT_EQ(idOf(v[0].joined[0].structure), "west");
    // All three walls and their two L vertices: a straight join at (8, 0) adds no foot; with
    // south2's corner at (12, 0) the chain has two feet (p_F). "alone" touches nothing.
    v = visibleStructures(
        hitsAlongAll(g, {{"west", {0}}, {"south", {0}}, {"south2", {0, 1}}, {"alone", {0}}}),
        g,
        T,
        {});
    ASSERT_EQ(v.size(), 2u);
    const auto chain = std::find_if(v.begin(), v.end(), [&](const VisibleStructure& x) {
        return idOf(x.structure) != "alone";
    });
    ASSERT_NE(chain, v.end());
    EXPECT_EQ(chain->type, StructureType::MultiCorner);
    EXPECT_EQ(chain->joined.size(), 2u);
    // The vertex (0, 0) unseen (no hits within corner_seen_distance of it): two lines.
    LidarTurn far = hitsAlongAll(g, {{"west", {0}}, {"south", {0}}});
    std::erase_if(far.returns,
                  [](const LidarReturn& r) { return r.world.head<2>().norm() < 1.0f; });
    v = visibleStructures(far, g, T, {});
    ASSERT_EQ(v.size(), 2u);
    EXPECT_EQ(v[0].type, StructureType::WallLine);
    EXPECT_EQ(v[1].type, StructureType::WallLine);
    EXPECT_TRUE(v[0].joined.empty());
    // wall_join_distance = 0 with the vertices 0 m apart still joins; ends 1 m apart never do.
    TruthParams tp;
    tp.wall_join_distance = 0;
    EXPECT_EQ(visibleStructures(hitsAlongAll(g, {{"west", {0}}, {"south", {0}}}), g, T, tp).size(),
              1u);
    EXPECT_EQ(visibleStructures(hitsAlongAll(g, {{"alone", {0}}, {"south", {0}}}), g, T, {}).size(),
              2u);
}

// A partition ending on a back wall's face (a T) seen from one side: the back wall is seen up to
// the partition only (the far side is behind it), so the slice shows one corner: one p_f.
TEST(VisibleStructures, WallEndingOnAnotherSeenFromOneSideIsOneCorner) {
    const Scene s = parseScene(
        R"({"walls": [{"id": "back", "points": [[0, 0], [10, 0]]},
                      {"id": "partition", "points": [[5, 4], [5, 0]]}],
      "robots": [{"waypoints": [[2, 3], [3, 3]]}]})",
        "t.json");
    const SceneGeometry g(s);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(2, 3, 0.85);
    const auto idOf = [&](int si) { return g.structures()[static_cast<std::size_t>(si)].id; };
    const auto backId = [&](const LidarReturn& r) {
        return idOf(g.primitives()[static_cast<std::size_t>(r.primitive)].structure) == "back";
    };
    LidarTurn west = hitsAlongAll(g, {{"back", {0}}, {"partition", {0}}});
    std::erase_if(west.returns, [&](const LidarReturn& r) { return backId(r) && r.world.x() > 5; });
    auto v = visibleStructures(west, g, T, {});
    ASSERT_EQ(v.size(), 1u);
    EXPECT_EQ(v[0].type, StructureType::Corner);
    ASSERT_EQ(v[0].joined.size(), 1u);
    // Off: two lines, as before the rule.
    TruthParams off;
    off.join_tees = false;
    v = visibleStructures(west, g, T, off);
    ASSERT_EQ(v.size(), 2u);
    EXPECT_EQ(v[0].type, StructureType::WallLine);
    EXPECT_EQ(v[1].type, StructureType::WallLine);
    // The back wall seen on both sides of the partition (no single corner): two lines.
    v = visibleStructures(hitsAlongAll(g, {{"back", {0}}, {"partition", {0}}}), g, T, {});
    EXPECT_EQ(v.size(), 2u);
    // The junction not seen (the back wall's hits end 1 m before it): two lines.
    LidarTurn gap = west;
    std::erase_if(gap.returns, [&](const LidarReturn& r) { return backId(r) && r.world.x() > 4; });
    EXPECT_EQ(visibleStructures(gap, g, T, {}).size(), 2u);
    // The partition's hits ending 1 m before the back wall: two lines.
    LidarTurn high = west;
    std::erase_if(high.returns,
                  [&](const LidarReturn& r) { return !backId(r) && r.world.y() < 1; });
    EXPECT_EQ(visibleStructures(high, g, T, {}).size(), 2u);
}

// A corner whose vertex lies just outside the window (eq. 7): hits within corner_seen_distance
// of it on both legs, but the slice holds nothing beyond the window: two lines.
TEST(VisibleStructures, CornerOutsideTheWindowIsTwoLines) {
    const Scene s = parseScene(
        R"({"walls": [{"id": "v", "points": [[6, 9.2], [10.2, 5], [6, 0.8]]}],
      "robots": [{"waypoints": [[0, 5], [1, 5]]}]})",
        "v.json");
    const SceneGeometry g(s);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(0, 5, 0.85);
    const LidarTurn turn = hitsAlong(g, "v", {0, 1});
    auto v = visibleStructures(turn, g, T, {});
    ASSERT_EQ(v.size(), 2u);
    EXPECT_EQ(v[0].type, StructureType::WallLine);
    EXPECT_EQ(v[1].type, StructureType::WallLine);
    TruthParams wide;
    wide.vertex_window_margin = 0.3;  // the vertex 0.2 m outside: inside the widened window
    v = visibleStructures(turn, g, T, wide);
    ASSERT_EQ(v.size(), 1u);
    EXPECT_EQ(v[0].type, StructureType::Corner);
    TruthParams off;
    off.vertex_window_margin = -1;  // no test: hits 0.28 m from the vertex join the legs
    EXPECT_EQ(visibleStructures(turn, g, T, off).size(), 1u);
}

TEST(VisibleStructures, ClosedRoomSeenWholeCountsEveryCorner) {
    const Scene s = parseScene(
        R"({"walls": [{"id": "room", "closed": true, "points": [[0,0],[6,0],[6,4],[0,4]]}],
      "robots": [{"waypoints": [[1,1],[2,1]]}]})",
        "room.json");
    const SceneGeometry g(s);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(3, 2, 0.85);
    auto v = visibleStructures(hitsAlong(g, "room", {0, 1, 2, 3}), g, T, TruthParams{});
    ASSERT_EQ(v.size(), 1u);
    EXPECT_EQ(v[0].type, StructureType::MultiCorner);
    // Three walls seen, the one through the first point hidden: one run of 3 legs wrapping round.
    v = visibleStructures(hitsAlong(g, "room", {0, 1, 3}), g, T, TruthParams{});
    ASSERT_EQ(v.size(), 1u);
    EXPECT_EQ(v[0].type, StructureType::MultiCorner);  // feet at (0,0) and (6,0)
    EXPECT_EQ(v[0].first_part, 3);
    EXPECT_EQ(v[0].last_part, 1);
}

// The furnished office of the features tests (`officeScene()` in synthetic_scene.h: one closed
// room wall, a R 0.25 m column, a 0.5 m square column, a low bin) seen from the pose of
// `ComputeFeatures.OfficeRoom_ExpectedFeatures` (0.3, 0.2, yaw 0.4 rad). The columns shadow
// two stretches of the room's wall: the square column's the middle of its y = -4 leg, the round
// column's the left leg next to the (-6, 4) corner. Truth lists the room as one polyline (the
// leg cut by a shadow is one leg; the corner in the shadow ends the run), so the fit's two
// polylines on either side of a shadow are one item and a duplicate (doc/features.md,
// "Bridging across shadows").
TEST(VisibleStructures, OfficeRoomSeenPastItsColumnsIsOnePolyline) {
    const Scene s = parseScene(
        R"({"ceiling_height": 3,
      "walls": [{"id": "room", "closed": true,
                 "points": [[-6, -4], [6, -4], [6, 1], [4.5, 1], [4.5, 4], [-6, 4]]}],
      "round_columns": [{"id": "col", "center": [-3, 2], "radius": 0.25}],
      "rect_columns": [{"id": "box", "center": [2.5, -2], "size": [0.5, 0.5],
                        "yaw_deg": 17.19}],
      "clutter": [{"id": "bin", "shape": "cylinder", "center": [-1.5, -2.5], "diameter": 0.4,
                   "height": 0.8}],
      "robots": [{"waypoints": [[0.3, 0.2], [1.2, 0.58]]}]})",
        "office.json");
    const SceneGeometry g(s);
    LidarModelParams lp;
    lp.range_noise = 0.01;
    const Vlp16Simulator sim(g, lp);
    RobotRoute route{.name = "r"};
    route.waypoints = {{0.3, 0.2}, {0.3 + std::cos(0.4), 0.2 + std::sin(0.4)}};
    const RobotMotion m(route, MotionParams{.bump_roll = 0, .bump_pitch = 0}, 0.0, 1);
    Eigen::Isometry3d T_rs = Eigen::Isometry3d::Identity();
    T_rs.translation().z() = 0.85;
    std::mt19937_64 rng(1);
    const LidarTurn turn = sim.simulateTurn(m, T_rs, 0.0, 0.0, rng);
    // The square column's shadow on the y = -4 leg (the fit sees x 3.65-5.6 m empty there).
    const auto hitsOnBottom = [&](double x0, double x1) {
        return std::count_if(turn.returns.begin(), turn.returns.end(), [&](const LidarReturn& r) {
            return r.primitive >= 0 && std::abs(r.world.y() + 4) < 0.05 && r.world.x() > x0 &&
                   r.world.x() < x1;
        });
    };
    EXPECT_EQ(hitsOnBottom(4.0, 5.2), 0);
    EXPECT_GT(hitsOnBottom(2.5, 3.5), 0);
    EXPECT_GT(hitsOnBottom(5.7, 6.0), 0);
    const auto vis = visibleStructures(turn, g, m.isoWorldRobot(0) * T_rs, TruthParams{});
    int walls = 0, polylines = 0, round = 0, rect = 0;
    for (const auto& v : vis) {
        const auto& id = g.structures()[static_cast<std::size_t>(v.structure)].id;
        walls += id == "room";
        polylines += id == "room" && v.type == StructureType::MultiCorner;
        round += v.type == StructureType::RoundColumn;
        rect += v.type == StructureType::RectColumn;
    }
    EXPECT_EQ(walls, 1);
    EXPECT_EQ(polylines, 1);
    EXPECT_EQ(round, 1);
    EXPECT_EQ(rect, 1);
}

int facesSeenFrom(const Eigen::Vector2d& at) {
    const Scene s =
        parseScene(R"({"rect_columns": [{"id": "col", "center": [5, 0], "size": [1, 1]}],
      "robots": [{"waypoints": [[0, 0], [1, 0]]}]})",
                   "col.json");
    const SceneGeometry g(s);
    LidarModelParams lp;
    lp.range_noise = 0;
    lp.dropout = 0;
    const Vlp16Simulator sim(g, lp);
    RobotRoute route{.name = "r"};
    route.waypoints = {at, at + Eigen::Vector2d(1, 0)};
    const RobotMotion m(route, MotionParams{.bump_roll = 0, .bump_pitch = 0}, 0.0, 1);
    Eigen::Isometry3d T_rs = Eigen::Isometry3d::Identity();
    T_rs.translation().z() = 0.85;
    std::mt19937_64 rng(1);
    const auto vis = visibleStructures(
        sim.simulateTurn(m, T_rs, 0.0, 0.0, rng), g, m.isoWorldRobot(0) * T_rs, TruthParams{});
    EXPECT_EQ(vis.size(), 1u);
    return vis.empty() ? -1 : vis[0].faces;
}

TEST(VisibleStructures, RectangularColumnsReportTheFacesSeen) {
    EXPECT_EQ(facesSeenFrom({0, 0}), 1);   // square on: one face, a short line to the fitting
    EXPECT_EQ(facesSeenFrom({1, -4}), 2);  // from the side: two faces, the paper's r_c
}

TEST(OverlapPairs, PairsCloserThanTheDistance) {
    const std::vector<Eigen::Vector2d> a = {{0, 0}, {1, 0}, {2, 0}},
                                       b = {{5, 5}, {1.5, 0.5}, {2.2, 0}};
    const auto pairs = overlapPairs(a, b, 1.0);
    ASSERT_EQ(pairs.size(), 3u);  // (1, 1) 0.71, (2, 1) 0.71, (2, 2) 0.2
    EXPECT_EQ(pairs[2].keyframe_a, 2);
    EXPECT_EQ(pairs[2].keyframe_b, 2);
    EXPECT_NEAR(pairs[2].distance, 0.2, 1e-12);
    EXPECT_TRUE(overlapPairs(a, {}, 1.0).empty());
}

}  // namespace
}  // namespace coopmap::sim
