// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/sim/scene.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

namespace coopmap::sim {
namespace {
using nlohmann::json;
constexpr double kDeg = M_PI / 180.0;

/// Reads fields of one JSON object, naming the object (e.g. "walls[2] 'w3'") in every error.
class Reader {
public:
    Reader(const json& j, std::string where, const std::filesystem::path& src)
        : j_(j), where_(std::move(where)), src_(src) {
        if (!j_.is_object()) fail("must be an object");
    }
    [[noreturn]] void fail(const std::string& what) const {
        throw std::runtime_error(src_.string() + ": " + where_ + ": " + what);
    }
    bool has(const char* key) const { return j_.contains(key); }
    double num(const char* key, std::optional<double> def = std::nullopt) const {
        if (!j_.contains(key)) {
            if (def) return *def;
            fail(std::string("missing number '") + key + "'");
        }
        const auto& v = j_.at(key);
        if (!v.is_number()) fail(std::string("'") + key + "' must be a number, not " + v.dump());
        const double d = v.get<double>();
        if (!std::isfinite(d)) fail(std::string("'") + key + "' is not finite");
        return d;
    }
    double positive(const char* key, std::optional<double> def = std::nullopt) const {
        const double d = num(key, def);
        if (!(d > 0)) fail(std::string("'") + key + "' must be > 0, not " + std::to_string(d));
        return d;
    }
    std::string str(const char* key, std::optional<std::string> def = std::nullopt) const {
        if (!j_.contains(key)) {
            if (def) return *def;
            fail(std::string("missing string '") + key + "'");
        }
        const auto& v = j_.at(key);
        if (!v.is_string()) fail(std::string("'") + key + "' must be a string, not " + v.dump());
        return v.get<std::string>();
    }
    bool boolean(const char* key, bool def) const {
        if (!j_.contains(key)) return def;
        if (!j_.at(key).is_boolean()) fail(std::string("'") + key + "' must be true or false");
        return j_.at(key).get<bool>();
    }
    Eigen::Vector2d point(const json& v, const std::string& what) const {
        if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
            fail(what + " must be [x, y], not " + v.dump());
        return {v[0].get<double>(), v[1].get<double>()};
    }
    Eigen::Vector2d vec2(const char* key, std::optional<Eigen::Vector2d> def = std::nullopt) const {
        if (!j_.contains(key)) {
            if (def) return *def;
            fail(std::string("missing [x, y] '") + key + "'");
        }
        return point(j_.at(key), std::string("'") + key + "'");
    }
    std::vector<Eigen::Vector2d> points(const char* key, std::size_t min_count) const {
        if (!j_.contains(key)) fail(std::string("missing point list '") + key + "'");
        const auto& v = j_.at(key);
        if (!v.is_array()) fail(std::string("'") + key + "' must be a list of [x, y]");
        std::vector<Eigen::Vector2d> out;
        for (std::size_t i = 0; i < v.size(); ++i)
            out.push_back(point(v[i], std::string(key) + "[" + std::to_string(i) + "]"));
        if (out.size() < min_count)
            fail(std::string("'") + key + "' needs at least " + std::to_string(min_count) +
                 " points, has " + std::to_string(out.size()));
        for (std::size_t i = 1; i < out.size(); ++i)
            if ((out[i] - out[i - 1]).norm() < 1e-6)
                fail(std::string(key) + "[" + std::to_string(i) + "] repeats the previous point");
        return out;
    }
    const json& at(const char* key) const { return j_.at(key); }
    const json& raw() const { return j_; }
    void onlyKeys(std::initializer_list<const char*> keys) const {
        std::set<std::string> known(keys.begin(), keys.end());
        for (const auto& [k, v] : j_.items())
            if (!known.count(k)) fail("unknown key '" + k + "'");
    }

private:
    const json& j_;
    std::string where_;
    const std::filesystem::path& src_;
};

template <class F>
void forEachIn(const json& root, const char* list, const std::filesystem::path& src, F&& f) {
    if (!root.contains(list)) return;
    const auto& arr = root.at(list);
    if (!arr.is_array()) throw std::runtime_error(src.string() + ": '" + list + "' must be a list");
    for (std::size_t i = 0; i < arr.size(); ++i) {
        std::string where = std::string(list) + "[" + std::to_string(i) + "]";
        if (arr[i].is_object() && arr[i].contains("id") && arr[i]["id"].is_string())
            where += " '" + arr[i]["id"].get<std::string>() + "'";
        f(Reader(arr[i], where, src));
    }
}

RobotRoute readRoute(const Reader& r, const std::string& default_name) {
    r.onlyKeys({"name", "start_time", "max_speed", "start_yaw_deg", "waypoints"});
    RobotRoute route;
    route.name = r.str("name", default_name);
    route.start_time = r.num("start_time", 0.0);
    if (route.start_time < 0) r.fail("'start_time' must be >= 0");
    route.max_speed = r.num("max_speed", 0.0);
    if (route.max_speed < 0) r.fail("'max_speed' must be >= 0");
    if (r.has("start_yaw_deg")) route.start_yaw = r.num("start_yaw_deg") * kDeg;
    route.waypoints = r.points("waypoints", 2);
    return route;
}

double interiorAngle(const Eigen::Vector2d& prev,
                     const Eigen::Vector2d& p,
                     const Eigen::Vector2d& next) {
    const Eigen::Vector2d a = (prev - p).normalized(), b = (next - p).normalized();
    return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}
}  // namespace

std::string_view typeName(StructureType t) {
    switch (t) {
        case StructureType::WallLine:
            return "l_w";
        case StructureType::WallArc:
            return "a_w";
        case StructureType::Corner:
            return "p_f";
        case StructureType::MultiCorner:
            return "p_F";
        case StructureType::RoundColumn:
            return "a_c";
        case StructureType::RectColumn:
            return "r_c";
        case StructureType::Beam:
            return "beam";
        case StructureType::Clutter:
            return "clutter";
    }
    return "?";
}

bool isFeatureType(StructureType t) {
    return t != StructureType::Beam && t != StructureType::Clutter;
}

StructureType wallType(const WallPolyline& w, double corner_min, double corner_max) {
    std::vector<Eigen::Vector2d> p = w.points;
    if (w.closed) {
        p.push_back(w.points[0]);
        p.push_back(w.points[1]);
    }
    int feet = 0;
    for (std::size_t i = 1; i + 1 < p.size(); ++i) {
        const double a = interiorAngle(p[i - 1], p[i], p[i + 1]);
        if (a >= corner_min && a <= corner_max) ++feet;
    }
    if (feet == 0) return StructureType::WallLine;
    return feet == 1 ? StructureType::Corner : StructureType::MultiCorner;
}

Scene parseScene(std::string_view json_text, const std::filesystem::path& source) {
    json root;
    try {
        root = json::parse(
            json_text.begin(), json_text.end(), nullptr, true, /*ignore_comments=*/true);
    } catch (const json::parse_error& e) {
        throw std::runtime_error(source.string() + ": not valid JSON: " + e.what());
    }
    const Reader top(root, "scene", source);
    top.onlyKeys({"name",
                  "description",
                  "floor_z",
                  "ceiling_height",
                  "start_time",
                  "floor_reflectivity",
                  "ceiling_reflectivity",
                  "walls",
                  "arc_walls",
                  "round_columns",
                  "rect_columns",
                  "beams",
                  "clutter",
                  "robots",
                  "single",
                  "default_robots"});
    Scene s;
    s.source = source;
    s.name = top.str("name", source.stem().string());
    s.floor_z = top.num("floor_z", 0.0);
    s.ceiling_height = top.positive("ceiling_height", 3.0);
    s.start_time = top.num("start_time", 1.7e9);
    s.floor_reflectivity = top.num("floor_reflectivity", 20.0);
    s.ceiling_reflectivity = top.num("ceiling_reflectivity", 40.0);

    std::set<std::string> ids;
    const auto takeId = [&](const Reader& r) {
        std::string id = r.str("id");
        if (id.empty()) r.fail("'id' must not be empty");
        if (!ids.insert(id).second) r.fail("duplicate id '" + id + "'");
        return id;
    };
    const auto heightOf = [&](const Reader& r) {
        const double h = r.num("height", 0.0);
        if (h < 0) r.fail("'height' must be >= 0 (0: up to the ceiling)");
        return h;
    };

    forEachIn(root, "walls", source, [&](const Reader& r) {
        r.onlyKeys({"id", "points", "closed", "height", "openings", "reflectivity"});
        WallPolyline w;
        w.id = takeId(r);
        w.closed = r.boolean("closed", false);
        w.points = r.points("points", w.closed ? 3 : 2);
        w.height = heightOf(r);
        w.reflectivity = r.num("reflectivity", 60.0);
        double length = 0;
        for (std::size_t i = 1; i < w.points.size(); ++i)
            length += (w.points[i] - w.points[i - 1]).norm();
        if (w.closed) length += (w.points.front() - w.points.back()).norm();
        forEachIn(r.raw(), "openings", source, [&](const Reader& o) {
            o.onlyKeys({"at", "width", "height"});
            Opening op;
            op.at = o.num("at");
            op.width = o.positive("width", 0.9);
            op.height = o.positive("height", 1e9);
            if (op.at < 0 || op.at + op.width > length + 1e-9)
                r.fail("opening at " + std::to_string(op.at) + " m (width " +
                       std::to_string(op.width) + ") is outside the wall (length " +
                       std::to_string(length) + " m)");
            w.openings.push_back(op);
        });
        std::sort(w.openings.begin(), w.openings.end(), [](const Opening& a, const Opening& b) {
            return a.at < b.at;
        });
        for (std::size_t i = 1; i < w.openings.size(); ++i)
            if (w.openings[i].at < w.openings[i - 1].at + w.openings[i - 1].width)
                r.fail("openings overlap");
        s.walls.push_back(std::move(w));
    });
    forEachIn(root, "arc_walls", source, [&](const Reader& r) {
        r.onlyKeys({"id", "center", "radius", "from_deg", "to_deg", "height", "reflectivity"});
        ArcWall a;
        a.id = takeId(r);
        a.center = r.vec2("center");
        a.radius = r.positive("radius");
        a.from = r.num("from_deg") * kDeg;
        a.to = r.num("to_deg") * kDeg;
        if (!(a.to > a.from) || a.to - a.from > 2 * M_PI)
            r.fail("'to_deg' must be greater than 'from_deg', by at most 360");
        a.height = heightOf(r);
        a.reflectivity = r.num("reflectivity", 60.0);
        s.arcs.push_back(a);
    });
    forEachIn(root, "round_columns", source, [&](const Reader& r) {
        r.onlyKeys({"id", "center", "radius", "reflectivity"});
        RoundColumn c;
        c.id = takeId(r);
        c.center = r.vec2("center");
        c.radius = r.positive("radius");
        c.reflectivity = r.num("reflectivity", 80.0);
        s.round_columns.push_back(c);
    });
    forEachIn(root, "rect_columns", source, [&](const Reader& r) {
        r.onlyKeys({"id", "center", "size", "yaw_deg", "reflectivity"});
        RectColumn c;
        c.id = takeId(r);
        c.center = r.vec2("center");
        c.size = r.vec2("size", Eigen::Vector2d(0.6, 0.6));
        if (!(c.size.minCoeff() > 0)) r.fail("'size' must be positive");
        c.yaw = r.num("yaw_deg", 0.0) * kDeg;
        c.reflectivity = r.num("reflectivity", 80.0);
        s.rect_columns.push_back(c);
    });
    forEachIn(root, "beams", source, [&](const Reader& r) {
        r.onlyKeys({"id", "from", "to", "width", "depth", "reflectivity"});
        Beam b;
        b.id = takeId(r);
        b.from = r.vec2("from");
        b.to = r.vec2("to");
        if ((b.to - b.from).norm() < 1e-6) r.fail("'from' and 'to' coincide");
        b.width = r.positive("width", 0.3);
        b.depth = r.positive("depth", 0.5);
        if (b.depth >= s.ceiling_height) r.fail("'depth' must be less than the ceiling height");
        b.reflectivity = r.num("reflectivity", 50.0);
        s.beams.push_back(b);
    });
    forEachIn(root, "clutter", source, [&](const Reader& r) {
        r.onlyKeys(
            {"id", "shape", "center", "size", "diameter", "yaw_deg", "height", "reflectivity"});
        Clutter c;
        c.id = takeId(r);
        const std::string shape = r.str("shape", "box");
        if (shape != "box" && shape != "cylinder")
            r.fail("'shape' must be \"box\" or \"cylinder\"");
        c.cylinder = shape == "cylinder";
        c.center = r.vec2("center");
        if (c.cylinder) {
            const double d = r.positive("diameter", 0.5);
            c.size = {d, d};
        } else {
            c.size = r.vec2("size", Eigen::Vector2d(0.5, 0.5));
            if (!(c.size.minCoeff() > 0)) r.fail("'size' must be positive");
        }
        c.yaw = r.num("yaw_deg", 0.0) * kDeg;
        c.height = r.positive("height", 0.6);
        if (c.height >= 1.0)
            r.fail("clutter must be lower than 1 m (H_min), is " + std::to_string(c.height));
        c.reflectivity = r.num("reflectivity", 30.0);
        s.clutter.push_back(c);
    });
    int k = 0;
    forEachIn(root, "robots", source, [&](const Reader& r) {
        s.robots.push_back(readRoute(r, "robot" + std::to_string(++k)));
    });
    if (s.robots.empty()) throw std::runtime_error(source.string() + ": the scene has no robots");
    if (root.contains("single"))
        s.single = readRoute(Reader(root.at("single"), "single", source), "single");
    s.default_robots = static_cast<int>(
        top.num("default_robots", std::min<double>(2.0, static_cast<double>(s.robots.size()))));
    if (s.default_robots < 1 || s.default_robots > static_cast<int>(s.robots.size()))
        top.fail("'default_robots' must be between 1 and the number of robots");
    return s;
}

Scene loadScene(const std::filesystem::path& path) {
    std::ifstream f(path);
    if (!f) throw std::runtime_error(path.string() + ": cannot open scene file");
    std::stringstream ss;
    ss << f.rdbuf();
    return parseScene(ss.str(), path);
}

std::filesystem::path builtinSceneDir() {
    return std::filesystem::path(COOPMAP_SHARE_DIR) / "scenes";
}

Scene findScene(const std::string& name_or_path) {
    const std::filesystem::path p(name_or_path);
    if (p.extension() == ".json" || std::filesystem::is_regular_file(p)) return loadScene(p);
    const auto builtin = builtinSceneDir() / (name_or_path + ".json");
    if (!std::filesystem::exists(builtin)) {
        std::string list;
        for (const auto& e : std::filesystem::directory_iterator(builtinSceneDir()))
            if (e.path().extension() == ".json")
                list += (list.empty() ? "" : ", ") + e.path().stem().string();
        throw std::runtime_error("unknown scene '" + name_or_path + "' (built-in: " + list +
                                 "; or give a .json file)");
    }
    return loadScene(builtin);
}

RobotRoute singleRoute(const Scene& scene) {
    if (scene.single) return *scene.single;
    RobotRoute r = scene.robots.at(0);
    r.name = "single";
    if (scene.robots.size() > 1) {
        for (const auto& p : scene.robots[1].waypoints)
            if ((p - r.waypoints.back()).norm() > 1e-6) r.waypoints.push_back(p);
    }
    return r;
}

}  // namespace coopmap::sim
