// SPDX-License-Identifier: BSD-3-Clause
#include <coopmap/sim/scene.h>
#include <gtest/gtest.h>

#include <filesystem>

namespace coopmap::sim {
namespace {

std::string errorOf(const std::string& json) {
    try {
        (void)parseScene(json, "bad.json");
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}

const char* kMinimal = R"({
  "name": "box", "ceiling_height": 3,
  "walls": [{"id": "room", "closed": true, "points": [[0,0],[10,0],[10,5],[0,5]],
             "openings": [{"at": 2, "width": 1, "height": 2.1}]}],
  "arc_walls": [{"id": "arc", "center": [5, 2], "radius": 1, "from_deg": 0, "to_deg": 90}],
  "round_columns": [{"id": "rc", "center": [2, 2], "radius": 0.3}],
  "rect_columns": [{"id": "bc", "center": [8, 2], "size": [0.5, 0.6]}],
  "beams": [{"id": "b1", "from": [0, 2.5], "to": [10, 2.5]}],
  "clutter": [{"id": "bin", "shape": "cylinder", "center": [1, 4], "diameter": 0.4, "height": 0.7}],
  "robots": [{"waypoints": [[1,1],[9,1]]}, {"name": "r2", "start_time": 5, "waypoints": [[9,4],[1,4]]}]
})";

TEST(ParseScene, ReadsEveryKindOfStructure) {
    const Scene s = parseScene(kMinimal, "mem.json");
    EXPECT_EQ(s.name, "box");
    ASSERT_EQ(s.walls.size(), 1u);
    EXPECT_TRUE(s.walls[0].closed);
    ASSERT_EQ(s.walls[0].openings.size(), 1u);
    EXPECT_DOUBLE_EQ(s.walls[0].openings[0].height, 2.1);
    ASSERT_EQ(s.arcs.size(), 1u);
    EXPECT_NEAR(s.arcs[0].to, M_PI / 2, 1e-12);
    EXPECT_EQ(s.round_columns.size(), 1u);
    EXPECT_EQ(s.rect_columns.size(), 1u);
    EXPECT_EQ(s.beams.size(), 1u);
    ASSERT_EQ(s.clutter.size(), 1u);
    EXPECT_TRUE(s.clutter[0].cylinder);
    ASSERT_EQ(s.robots.size(), 2u);
    EXPECT_EQ(s.robots[0].name, "robot1");
    EXPECT_EQ(s.robots[1].name, "r2");
    EXPECT_DOUBLE_EQ(s.robots[1].start_time, 5);
    const RobotRoute single = singleRoute(s);
    ASSERT_EQ(single.waypoints.size(), 4u);
    EXPECT_EQ(single.waypoints.back(), Eigen::Vector2d(1, 4));
}

TEST(WallType, CountsFeetOfThePolyline) {
    WallPolyline w;
    w.points = {{0, 0}, {5, 0}};
    EXPECT_EQ(wallType(w, M_PI / 3, 2 * M_PI / 3), StructureType::WallLine);
    w.points = {{0, 0}, {5, 0}, {5, 5}};
    EXPECT_EQ(wallType(w, M_PI / 3, 2 * M_PI / 3), StructureType::Corner);
    w.points = {{0, 0}, {5, 0}, {5, 5}, {0, 5}};
    EXPECT_EQ(wallType(w, M_PI / 3, 2 * M_PI / 3), StructureType::MultiCorner);
    w.points = {{0, 0}, {5, 0}, {10, 0.5}};  // a 174 deg bend is no foot
    EXPECT_EQ(wallType(w, M_PI / 3, 2 * M_PI / 3), StructureType::WallLine);
    EXPECT_EQ(typeName(StructureType::MultiCorner), "p_F");
    EXPECT_FALSE(isFeatureType(StructureType::Clutter));
}

TEST(ParseScene, ErrorsNameTheFileAndTheProblem) {
    EXPECT_NE(errorOf("{ nope").find("bad.json: not valid JSON"), std::string::npos);
    EXPECT_NE(errorOf(R"({"walls": []})").find("bad.json: the scene has no robots"),
              std::string::npos);
    const std::string robots = R"("robots": [{"waypoints": [[0,0],[1,0]]}])";
    auto e = errorOf(R"({"walls": [{"id": "w", "points": [[0,0]]}], )" + robots + "}");
    EXPECT_NE(e.find("walls[0] 'w'"), std::string::npos) << e;
    EXPECT_NE(e.find("at least 2 points"), std::string::npos) << e;
    e = errorOf(R"({"round_columns": [{"id": "c", "center": [0,0], "radius": 0.3},
                                      {"id": "c", "center": [1,0], "radius": 0.3}], )" +
                robots + "}");
    EXPECT_NE(e.find("duplicate id 'c'"), std::string::npos) << e;
    e = errorOf(R"({"round_columns": [{"id": "c", "center": [0,0], "radius": "big"}], )" + robots +
                "}");
    EXPECT_NE(e.find("'radius' must be a number"), std::string::npos) << e;
    e = errorOf(R"({"clutter": [{"id": "seat", "center": [0,0], "height": 1.2}], )" + robots + "}");
    EXPECT_NE(e.find("lower than 1 m"), std::string::npos) << e;
    e = errorOf(
        R"({"walls": [{"id": "w", "points": [[0,0],[2,0]], "openings": [{"at": 1.5, "width": 1}]}], )" +
        robots + "}");
    EXPECT_NE(e.find("outside the wall"), std::string::npos) << e;
    e = errorOf(R"({"colums": [], )" + robots + "}");
    EXPECT_NE(e.find("unknown key 'colums'"), std::string::npos) << e;
}

TEST(LoadScene, MissingFileIsNamed) {
    try {
        (void)loadScene("/nonexistent/x.json");
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/x.json"), std::string::npos);
    }
    EXPECT_THROW((void)findScene("no_such_scene"), std::runtime_error);
}

}  // namespace
}  // namespace coopmap::sim
