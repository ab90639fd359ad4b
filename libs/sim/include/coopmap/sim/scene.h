// SPDX-License-Identifier: BSD-3-Clause
// A simulated indoor building: walls, columns, beams, clutter and the robots' routes (JSON file,
// format in share/coopmap/scenes/README.md).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace coopmap::sim {

/// The six geometric feature types of the paper (Sec. III-B), plus the structures the method must
/// ignore. The order of the first six is the attribute vector's G = [a..f].
enum class StructureType {
    WallLine,
    WallArc,
    Corner,
    MultiCorner,
    RoundColumn,
    RectColumn,
    Beam,
    Clutter
};

/// The paper's short name ("l_w", "a_w", "p_f", "p_F", "a_c", "r_c") or "beam" / "clutter".
[[nodiscard]] std::string_view typeName(StructureType t);
/// True for the six types of the paper.
[[nodiscard]] bool isFeatureType(StructureType t);

/// A gap in a wall polyline (door, passage). A gap lower than the wall leaves a lintel above it.
struct Opening {
    double at = 0;  ///< [m] distance along the polyline from its first point to the gap's start
    double width = 0.9;   ///< [m]
    double height = 1e9;  ///< [m] top of the gap above the floor (>= wall height: no lintel)
};

/// A straight wall polyline, extruded from the floor to `height`.
struct WallPolyline {
    std::string id;
    std::vector<Eigen::Vector2d> points;  ///< [m] at least two
    bool closed = false;                  ///< the last point joins the first
    double height = 0;                    ///< [m] 0: up to the ceiling
    std::vector<Opening> openings;
    double reflectivity = 60;  ///< 0..255
};

/// A circular wall arc, counter-clockwise from `from` to `to`.
struct ArcWall {
    std::string id;
    Eigen::Vector2d center{0, 0};
    double radius = 1;  ///< [m]
    double from = 0;    ///< [rad]
    double to = M_PI;   ///< [rad], > from
    double height = 0;  ///< [m] 0: up to the ceiling
    double reflectivity = 60;
};

/// A round column from floor to ceiling.
struct RoundColumn {
    std::string id;
    Eigen::Vector2d center{0, 0};
    double radius = 0.3;  ///< [m]
    double reflectivity = 80;
};

/// A rectangular column from floor to ceiling.
struct RectColumn {
    std::string id;
    Eigen::Vector2d center{0, 0};
    Eigen::Vector2d size{0.6, 0.6};  ///< [m] along its own x and y
    double yaw = 0;                  ///< [rad]
    double reflectivity = 80;
};

/// A ceiling beam: a box hanging below the ceiling along a straight line.
struct Beam {
    std::string id;
    Eigen::Vector2d from{0, 0}, to{1, 0};
    double width = 0.3;  ///< [m]
    double depth = 0.5;  ///< [m] below the ceiling
    double reflectivity = 50;
};

/// Low clutter standing on the floor (bins, seats): a box or a cylinder under 1 m.
struct Clutter {
    std::string id;
    bool cylinder = false;
    Eigen::Vector2d center{0, 0};
    Eigen::Vector2d size{0.5, 0.5};  ///< [m] box sides (cylinder: size.x() is the diameter)
    double yaw = 0;                  ///< [rad]
    double height = 0.6;             ///< [m]
    double reflectivity = 30;
};

/// One robot's route.
struct RobotRoute {
    std::string name{};
    double start_time = 0;                     ///< [s] after the scene's start time
    double max_speed = 0;                      ///< [m/s] 0: the motion parameters' max_speed
    std::optional<double> start_yaw{};         ///< [rad] default: facing the first leg
    std::vector<Eigen::Vector2d> waypoints{};  ///< [m] at least two
};

/// A whole scene.
struct Scene {
    std::string name;
    std::filesystem::path source;  ///< the file it was loaded from (for messages)
    double floor_z = 0;            ///< [m]
    double ceiling_height = 3.0;   ///< [m] above the floor
    double start_time = 1.7e9;     ///< [s] UNIX time of t = 0
    double floor_reflectivity = 20, ceiling_reflectivity = 40;
    std::vector<WallPolyline> walls;
    std::vector<ArcWall> arcs;
    std::vector<RoundColumn> round_columns;
    std::vector<RectColumn> rect_columns;
    std::vector<Beam> beams;
    std::vector<Clutter> clutter;
    std::vector<RobotRoute> robots;
    int default_robots = 2;            ///< robots simulated unless --robots says otherwise
    std::optional<RobotRoute> single;  ///< the single-robot baseline (default: robot 1's
                                       ///< waypoints, then robot 2's)
};

/// Parses a scene from JSON text; `source` names it in error messages. Throws std::runtime_error
/// "<source>: <what is wrong>" on malformed JSON, a missing or bad field, or a duplicate id.
[[nodiscard]] Scene parseScene(std::string_view json_text, const std::filesystem::path& source);
/// Loads a scene file (see parseScene); a missing file is an error naming it.
[[nodiscard]] Scene loadScene(const std::filesystem::path& path);
/// A built-in scene ("lab", "teaching", ...) from share/coopmap/scenes, or a path to a .json file.
[[nodiscard]] Scene findScene(const std::string& name_or_path);
/// The folder of the built-in scenes.
[[nodiscard]] std::filesystem::path builtinSceneDir();
/// The single-robot baseline route: `scene.single`, or robot 1's waypoints followed by robot 2's.
[[nodiscard]] RobotRoute singleRoute(const Scene& scene);

/// The whole-structure type of a wall polyline (one segment l_w, one foot p_f, more p_F).
[[nodiscard]] StructureType wallType(const WallPolyline& w, double corner_min, double corner_max);

}  // namespace coopmap::sim
