// SPDX-License-Identifier: BSD-3-Clause
// The scene as 3D primitives (vertical wall quads and arcs, solid cylinders and boxes, floor and
// ceiling planes) and a fast ray caster over them (uniform 2D grid, vertical extrusion).
#pragma once

#include <coopmap/sim/scene.h>

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

namespace coopmap::sim {

/// One piece of geometry. Which structure it belongs to is `structure` (index into
/// SceneGeometry::structures), `part` says which segment of a wall piece (-1: not a feature part,
/// e.g. a lintel over a door).
struct Primitive {
    enum class Kind : std::uint8_t { Segment, Arc, Cylinder, Box };
    Kind kind = Kind::Segment;
    Eigen::Vector2d a{0, 0}, b{0, 0};       ///< Segment: end points. Arc/Cylinder: a = centre.
                                            ///< Box: a = centre, b = half sizes
    double radius = 0;                      ///< Arc/Cylinder
    double angle_from = 0, angle_span = 0;  ///< Arc: [rad] counter-clockwise span
    double cos_yaw = 1, sin_yaw = 0;        ///< Box orientation
    double z_min = 0, z_max = 0;            ///< [m] world heights
    float reflectivity = 50;
    int structure = -1;
    int piece = 0;  ///< Segment: which piece of the wall (openings split walls)
    int part = -1;  ///< Segment: index within its piece
};

/// A structure of the scene, as truth.json reports it.
struct StructureInfo {
    std::string id;
    StructureType type = StructureType::WallLine;
    /// Wall polylines only: the pieces left between openings, each an ordered list of points.
    std::vector<std::vector<Eigen::Vector2d>> pieces;
    bool closed = false;  ///< closed wall without openings: the single piece wraps around
    double height = 0;    ///< [m] top above the floor
};

/// A ray hit.
struct RayHit {
    double range = 0;    ///< [m] along the unit direction
    int primitive = -1;  ///< index into SceneGeometry::primitives; -1: floor, -2: ceiling
    Eigen::Vector3d normal{0, 0, 1};
    int face = -1;  ///< Box: which face (0/1: -x/+x, 2/3: -y/+y in its frame, 4/5: bottom/top)
};

/// Index of the floor / ceiling in RayHit::primitive.
inline constexpr int kFloorHit = -1;
inline constexpr int kCeilingHit = -2;

/// The scene's primitives and a grid to cast rays fast. Immutable after construction (thread-safe
/// casting).
class SceneGeometry {
public:
    explicit SceneGeometry(const Scene& scene,
                           double corner_min = M_PI / 3,
                           double corner_max = 2 * M_PI / 3,
                           double cell_size = 1.0);

    /// The closest hit of the ray `origin + r * dir` (dir: unit vector) with r in (0, max_range],
    /// floor and ceiling included; nullopt if nothing is hit within max_range.
    [[nodiscard]] std::optional<RayHit> castRay(const Eigen::Vector3d& origin,
                                                const Eigen::Vector3d& dir,
                                                double max_range) const;

    [[nodiscard]] const std::vector<Primitive>& primitives() const { return prims_; }
    [[nodiscard]] const std::vector<StructureInfo>& structures() const { return structures_; }
    [[nodiscard]] double floorZ() const { return floor_z_; }
    [[nodiscard]] double ceilingZ() const { return ceiling_z_; }
    /// Reflectivity of what a hit struck (0..255).
    [[nodiscard]] float reflectivity(const RayHit& h) const;
    /// [m] 2D bounds of all primitives: min x, min y, max x, max y.
    [[nodiscard]] Eigen::Vector4d bounds() const {
        return {x0_, y0_, x0_ + nx_ * cell_, y0_ + ny_ * cell_};
    }

private:
    [[nodiscard]] bool intersect(const Primitive& p,
                                 const Eigen::Vector3d& o,
                                 const Eigen::Vector3d& d,
                                 double r_max,
                                 RayHit& hit) const;

    std::vector<Primitive> prims_;
    std::vector<StructureInfo> structures_;
    double floor_z_ = 0, ceiling_z_ = 3;
    float floor_refl_ = 20, ceiling_refl_ = 40;
    double x0_ = 0, y0_ = 0, cell_ = 1;
    int nx_ = 1, ny_ = 1;
    std::vector<std::uint32_t> cell_start_;  ///< CSR: primitives of cell c are
    std::vector<std::uint32_t> cell_items_;  ///< cell_items_[cell_start_[c] .. cell_start_[c+1])
};

}  // namespace coopmap::sim
