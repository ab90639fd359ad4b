// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/sim/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace coopmap::sim {
namespace {
constexpr double kEps = 1e-9;

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() * b.y() - a.y() * b.x();
}

/// The sub-polyline of `pts` between distances d0 < d1 along it.
std::vector<Eigen::Vector2d> subPolyline(const std::vector<Eigen::Vector2d>& pts,
                                         double d0,
                                         double d1) {
    std::vector<Eigen::Vector2d> out;
    double s = 0;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
        const double len = (pts[i + 1] - pts[i]).norm();
        const double a = std::max(d0, s), b = std::min(d1, s + len);
        if (b > a + 1e-9) {
            const Eigen::Vector2d pa = pts[i] + (pts[i + 1] - pts[i]) * ((a - s) / len);
            const Eigen::Vector2d pb = pts[i] + (pts[i + 1] - pts[i]) * ((b - s) / len);
            if (out.empty() || (out.back() - pa).norm() > 1e-9) out.push_back(pa);
            if ((out.back() - pb).norm() > 1e-9) out.push_back(pb);
        }
        s += len;
    }
    return out;
}
}  // namespace

SceneGeometry::SceneGeometry(const Scene& scene,
                             double corner_min,
                             double corner_max,
                             double cell_size)
    : floor_z_(scene.floor_z),
      ceiling_z_(scene.floor_z + scene.ceiling_height),
      floor_refl_(static_cast<float>(scene.floor_reflectivity)),
      ceiling_refl_(static_cast<float>(scene.ceiling_reflectivity)),
      cell_(cell_size) {
    const auto top = [&](double h) {
        return h > 0 ? std::min(floor_z_ + h, ceiling_z_) : ceiling_z_;
    };
    const auto addStructure = [&](const std::string& id, StructureType t, double z_top) {
        structures_.push_back({id, t, {}, false, z_top - floor_z_});
        return static_cast<int>(structures_.size()) - 1;
    };

    for (const auto& w : scene.walls) {
        const int si = addStructure(w.id, wallType(w, corner_min, corner_max), top(w.height));
        std::vector<Eigen::Vector2d> pts = w.points;
        if (w.closed) pts.push_back(w.points.front());
        double length = 0;
        for (std::size_t i = 0; i + 1 < pts.size(); ++i) length += (pts[i + 1] - pts[i]).norm();
        const double z_top = top(w.height);
        // Pieces between openings; lintels above openings lower than the wall.
        std::vector<std::pair<double, double>> kept;
        double from = 0;
        for (const auto& op : w.openings) {
            if (op.at > from) kept.emplace_back(from, op.at);
            from = op.at + op.width;
            const double lintel = floor_z_ + op.height;
            if (lintel < z_top - 1e-6) {
                const auto gap = subPolyline(pts, op.at, op.at + op.width);
                for (std::size_t i = 0; i + 1 < gap.size(); ++i) {
                    Primitive p;
                    p.kind = Primitive::Kind::Segment;
                    p.a = gap[i];
                    p.b = gap[i + 1];
                    p.z_min = lintel;
                    p.z_max = z_top;
                    p.reflectivity = static_cast<float>(w.reflectivity);
                    p.structure = si;
                    p.part = -1;
                    prims_.push_back(p);
                }
            }
        }
        if (length > from + 1e-9) kept.emplace_back(from, length);
        auto& info = structures_[si];
        for (const auto& [d0, d1] : kept) info.pieces.push_back(subPolyline(pts, d0, d1));
        if (w.closed && !w.openings.empty() && kept.size() > 1 && kept.front().first == 0 &&
            kept.back().second >= length - 1e-9) {
            // The piece through the first point wraps around: join the last piece to the first.
            auto joined = info.pieces.back();
            joined.insert(joined.end(), info.pieces.front().begin() + 1, info.pieces.front().end());
            info.pieces.front() = std::move(joined);
            info.pieces.pop_back();
        }
        info.closed = w.closed && w.openings.empty();
        if (info.closed) info.pieces.front().pop_back();  // stored without the repeated point
        for (std::size_t k = 0; k < info.pieces.size(); ++k) {
            auto piece = info.pieces[k];
            if (info.closed) piece.push_back(piece.front());
            for (std::size_t i = 0; i + 1 < piece.size(); ++i) {
                Primitive p;
                p.kind = Primitive::Kind::Segment;
                p.a = piece[i];
                p.b = piece[i + 1];
                p.z_min = floor_z_;
                p.z_max = z_top;
                p.reflectivity = static_cast<float>(w.reflectivity);
                p.structure = si;
                p.piece = static_cast<int>(k);
                p.part = static_cast<int>(i);
                prims_.push_back(p);
            }
        }
    }
    for (const auto& a : scene.arcs) {
        Primitive p;
        p.kind = Primitive::Kind::Arc;
        p.a = a.center;
        p.radius = a.radius;
        p.angle_from = a.from;
        p.angle_span = a.to - a.from;
        p.z_min = floor_z_;
        p.z_max = top(a.height);
        p.reflectivity = static_cast<float>(a.reflectivity);
        p.structure = addStructure(a.id, StructureType::WallArc, p.z_max);
        p.part = 0;
        prims_.push_back(p);
    }
    for (const auto& c : scene.round_columns) {
        Primitive p;
        p.kind = Primitive::Kind::Cylinder;
        p.a = c.center;
        p.radius = c.radius;
        p.z_min = floor_z_;
        p.z_max = ceiling_z_;
        p.reflectivity = static_cast<float>(c.reflectivity);
        p.structure = addStructure(c.id, StructureType::RoundColumn, ceiling_z_);
        p.part = 0;
        prims_.push_back(p);
    }
    const auto box = [&](const Eigen::Vector2d& c,
                         const Eigen::Vector2d& half,
                         double yaw,
                         double z0,
                         double z1,
                         double refl,
                         int si) {
        Primitive p;
        p.kind = Primitive::Kind::Box;
        p.a = c;
        p.b = half;
        p.cos_yaw = std::cos(yaw);
        p.sin_yaw = std::sin(yaw);
        p.z_min = z0;
        p.z_max = z1;
        p.reflectivity = static_cast<float>(refl);
        p.structure = si;
        p.part = 0;
        prims_.push_back(p);
    };
    for (const auto& c : scene.rect_columns)
        box(c.center,
            c.size / 2,
            c.yaw,
            floor_z_,
            ceiling_z_,
            c.reflectivity,
            addStructure(c.id, StructureType::RectColumn, ceiling_z_));
    for (const auto& b : scene.beams) {
        const Eigen::Vector2d d = b.to - b.from;
        box((b.from + b.to) / 2,
            Eigen::Vector2d(d.norm() / 2, b.width / 2),
            std::atan2(d.y(), d.x()),
            ceiling_z_ - b.depth,
            ceiling_z_,
            b.reflectivity,
            addStructure(b.id, StructureType::Beam, ceiling_z_));
    }
    for (const auto& c : scene.clutter) {
        const int si = addStructure(c.id, StructureType::Clutter, floor_z_ + c.height);
        if (c.cylinder) {
            Primitive p;
            p.kind = Primitive::Kind::Cylinder;
            p.a = c.center;
            p.radius = c.size.x() / 2;
            p.z_min = floor_z_;
            p.z_max = floor_z_ + c.height;
            p.reflectivity = static_cast<float>(c.reflectivity);
            p.structure = si;
            p.part = 0;
            prims_.push_back(p);
        } else {
            box(c.center, c.size / 2, c.yaw, floor_z_, floor_z_ + c.height, c.reflectivity, si);
        }
    }

    // 2D bounds of every primitive, then the grid.
    std::vector<Eigen::Vector4d> boxes;
    double xmin = 1e18, ymin = 1e18, xmax = -1e18, ymax = -1e18;
    for (const auto& p : prims_) {
        Eigen::Vector4d bb;
        switch (p.kind) {
            case Primitive::Kind::Segment:
                bb << std::min(p.a.x(), p.b.x()), std::min(p.a.y(), p.b.y()),
                    std::max(p.a.x(), p.b.x()), std::max(p.a.y(), p.b.y());
                break;
            case Primitive::Kind::Arc:
            case Primitive::Kind::Cylinder:
                bb << p.a.x() - p.radius, p.a.y() - p.radius, p.a.x() + p.radius,
                    p.a.y() + p.radius;
                break;
            case Primitive::Kind::Box: {
                const double ex = std::abs(p.cos_yaw) * p.b.x() + std::abs(p.sin_yaw) * p.b.y();
                const double ey = std::abs(p.sin_yaw) * p.b.x() + std::abs(p.cos_yaw) * p.b.y();
                bb << p.a.x() - ex, p.a.y() - ey, p.a.x() + ex, p.a.y() + ey;
                break;
            }
        }
        boxes.push_back(bb);
        xmin = std::min(xmin, bb[0]);
        ymin = std::min(ymin, bb[1]);
        xmax = std::max(xmax, bb[2]);
        ymax = std::max(ymax, bb[3]);
    }
    if (prims_.empty()) xmin = ymin = -1, xmax = ymax = 1;
    x0_ = xmin - cell_;
    y0_ = ymin - cell_;
    nx_ = static_cast<int>(std::ceil((xmax - x0_) / cell_)) + 1;
    ny_ = static_cast<int>(std::ceil((ymax - y0_) / cell_)) + 1;
    std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(nx_) * ny_);
    for (std::size_t i = 0; i < prims_.size(); ++i) {
        const auto& bb = boxes[i];
        const int ix0 = static_cast<int>((bb[0] - x0_) / cell_),
                  ix1 = static_cast<int>((bb[2] - x0_) / cell_);
        const int iy0 = static_cast<int>((bb[1] - y0_) / cell_),
                  iy1 = static_cast<int>((bb[3] - y0_) / cell_);
        const auto& p = prims_[i];
        for (int iy = iy0; iy <= iy1; ++iy) {
            for (int ix = ix0; ix <= ix1; ++ix) {
                if (p.kind == Primitive::Kind::Segment) {
                    // Skip cells the segment does not cross (distance from the cell centre).
                    const Eigen::Vector2d c(x0_ + (ix + 0.5) * cell_, y0_ + (iy + 0.5) * cell_);
                    const Eigen::Vector2d e = p.b - p.a;
                    const double t = std::clamp((c - p.a).dot(e) / e.squaredNorm(), 0.0, 1.0);
                    if ((p.a + t * e - c).norm() > cell_ * 0.7072) continue;
                }
                cells[static_cast<std::size_t>(iy) * nx_ + ix].push_back(
                    static_cast<std::uint32_t>(i));
            }
        }
    }
    cell_start_.assign(cells.size() + 1, 0);
    for (std::size_t c = 0; c < cells.size(); ++c)
        cell_start_[c + 1] = cell_start_[c] + static_cast<std::uint32_t>(cells[c].size());
    cell_items_.reserve(cell_start_.back());
    for (const auto& c : cells) cell_items_.insert(cell_items_.end(), c.begin(), c.end());
}

float SceneGeometry::reflectivity(const RayHit& h) const {
    if (h.primitive == kFloorHit) return floor_refl_;
    if (h.primitive == kCeilingHit) return ceiling_refl_;
    return prims_[h.primitive].reflectivity;
}

bool SceneGeometry::intersect(const Primitive& p,
                              const Eigen::Vector3d& o,
                              const Eigen::Vector3d& d,
                              double r_max,
                              RayHit& hit) const {
    const Eigen::Vector2d o2 = o.head<2>(), d2 = d.head<2>();
    const auto zOk = [&](double r) {
        const double z = o.z() + r * d.z();
        return z >= p.z_min && z <= p.z_max;
    };
    switch (p.kind) {
        case Primitive::Kind::Segment: {
            const Eigen::Vector2d e = p.b - p.a;
            const double den = cross2(d2, e);
            if (std::abs(den) < kEps) return false;
            const Eigen::Vector2d ao = p.a - o2;
            const double r = cross2(ao, e) / den;
            const double s = cross2(ao, d2) / den;
            if (r <= kEps || r >= r_max || s < 0 || s > 1 || !zOk(r)) return false;
            Eigen::Vector2d n(-e.y(), e.x());
            n.normalize();
            if (n.dot(d2) > 0) n = -n;
            hit = {r, -1, Eigen::Vector3d(n.x(), n.y(), 0)};
            return true;
        }
        case Primitive::Kind::Arc:
        case Primitive::Kind::Cylinder: {
            const Eigen::Vector2d oc = o2 - p.a;
            const double A = d2.squaredNorm();
            bool found = false;
            double best = r_max;
            Eigen::Vector3d n(0, 0, 1);
            if (A > kEps) {
                const double B = 2 * oc.dot(d2), C = oc.squaredNorm() - p.radius * p.radius;
                const double disc = B * B - 4 * A * C;
                if (disc >= 0) {
                    const double sq = std::sqrt(disc);
                    for (const double r : {(-B - sq) / (2 * A), (-B + sq) / (2 * A)}) {
                        if (r <= kEps || r >= best || !zOk(r)) continue;
                        const Eigen::Vector2d q = oc + r * d2;
                        if (p.kind == Primitive::Kind::Arc) {
                            double ang = std::atan2(q.y(), q.x()) - p.angle_from;
                            ang = std::fmod(ang, 2 * M_PI);
                            if (ang < 0) ang += 2 * M_PI;
                            if (ang > p.angle_span) continue;
                        }
                        const Eigen::Vector2d qn = q.normalized();
                        n = {qn.x(), qn.y(), 0};
                        if (n.head<2>().dot(d2) > 0) n = -n;
                        best = r;
                        found = true;
                        break;
                    }
                }
            }
            if (p.kind == Primitive::Kind::Cylinder && std::abs(d.z()) > kEps) {
                for (const double zc : {p.z_min, p.z_max}) {
                    const double r = (zc - o.z()) / d.z();
                    if (r <= kEps || r >= best) continue;
                    if ((oc + r * d2).squaredNorm() > p.radius * p.radius) continue;
                    best = r;
                    n = {0, 0, d.z() > 0 ? -1.0 : 1.0};
                    found = true;
                }
            }
            if (!found) return false;
            hit = {best, -1, n};
            return true;
        }
        case Primitive::Kind::Box: {
            // Slabs in the box frame.
            const Eigen::Vector2d q = o2 - p.a;
            const double lo[3] = {p.cos_yaw * q.x() + p.sin_yaw * q.y(),
                                  -p.sin_yaw * q.x() + p.cos_yaw * q.y(),
                                  o.z()};
            const double ld[3] = {p.cos_yaw * d.x() + p.sin_yaw * d.y(),
                                  -p.sin_yaw * d.x() + p.cos_yaw * d.y(),
                                  d.z()};
            const double mn[3] = {-p.b.x(), -p.b.y(), p.z_min}, mx[3] = {p.b.x(), p.b.y(), p.z_max};
            double t0 = -std::numeric_limits<double>::infinity(),
                   t1 = std::numeric_limits<double>::infinity();
            int axis = -1;
            double sign = 1;
            for (int k = 0; k < 3; ++k) {
                if (std::abs(ld[k]) < kEps) {
                    if (lo[k] < mn[k] || lo[k] > mx[k]) return false;
                    continue;
                }
                double ta = (mn[k] - lo[k]) / ld[k], tb = (mx[k] - lo[k]) / ld[k];
                double s = -1;  // entering through the min face: outward normal is -axis
                if (ta > tb) {
                    std::swap(ta, tb);
                    s = 1;
                }
                if (ta > t0) {
                    t0 = ta;
                    axis = k;
                    sign = s;
                }
                t1 = std::min(t1, tb);
            }
            if (t0 > t1 || t0 <= kEps || t0 >= r_max || axis < 0) return false;
            Eigen::Vector3d n(0, 0, 0);
            if (axis == 2) {
                n.z() = sign;
            } else {
                const Eigen::Vector2d local =
                    axis == 0 ? Eigen::Vector2d(sign, 0) : Eigen::Vector2d(0, sign);
                n.x() = p.cos_yaw * local.x() - p.sin_yaw * local.y();
                n.y() = p.sin_yaw * local.x() + p.cos_yaw * local.y();
            }
            hit = {t0, -1, n, 2 * axis + (sign > 0 ? 1 : 0)};
            return true;
        }
    }
    return false;
}

std::optional<RayHit> SceneGeometry::castRay(const Eigen::Vector3d& o,
                                             const Eigen::Vector3d& d,
                                             double max_range) const {
    RayHit best{max_range, -3, {0, 0, 1}};
    if (d.z() < -kEps) {
        const double r = (floor_z_ - o.z()) / d.z();
        if (r > 0 && r < best.range) best = {r, kFloorHit, {0, 0, 1}};
    } else if (d.z() > kEps) {
        const double r = (ceiling_z_ - o.z()) / d.z();
        if (r > 0 && r < best.range) best = {r, kCeilingHit, {0, 0, -1}};
    }
    const auto testCell = [&](int ix, int iy) {
        const std::size_t c = static_cast<std::size_t>(iy) * nx_ + ix;
        for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
            const std::uint32_t i = cell_items_[k];
            RayHit h;
            if (intersect(prims_[i], o, d, best.range, h)) {
                h.primitive = static_cast<int>(i);
                best = h;
            }
        }
    };
    const double dx = d.x(), dy = d.y();
    // Clip the ray to the grid.
    double r_in = 0, r_out = best.range;
    const double gx1 = x0_ + nx_ * cell_, gy1 = y0_ + ny_ * cell_;
    const auto clip = [&](double oo, double dd, double lo, double hi) {
        if (std::abs(dd) < kEps) return oo >= lo && oo <= hi;
        double ta = (lo - oo) / dd, tb = (hi - oo) / dd;
        if (ta > tb) std::swap(ta, tb);
        r_in = std::max(r_in, ta);
        r_out = std::min(r_out, tb);
        return r_in <= r_out;
    };
    if (clip(o.x(), dx, x0_, gx1) && clip(o.y(), dy, y0_, gy1)) {
        const double sx = o.x() + r_in * dx, sy = o.y() + r_in * dy;
        int ix = std::clamp(static_cast<int>((sx - x0_) / cell_), 0, nx_ - 1);
        int iy = std::clamp(static_cast<int>((sy - y0_) / cell_), 0, ny_ - 1);
        const int stepx = dx > 0 ? 1 : -1, stepy = dy > 0 ? 1 : -1;
        const double inf = std::numeric_limits<double>::infinity();
        const double tdx = std::abs(dx) > kEps ? cell_ / std::abs(dx) : inf;
        const double tdy = std::abs(dy) > kEps ? cell_ / std::abs(dy) : inf;
        double tmx =
            std::abs(dx) > kEps ? (x0_ + (ix + (dx > 0 ? 1 : 0)) * cell_ - o.x()) / dx : inf;
        double tmy =
            std::abs(dy) > kEps ? (y0_ + (iy + (dy > 0 ? 1 : 0)) * cell_ - o.y()) / dy : inf;
        double r_cell = r_in;
        while (r_cell <= best.range) {
            testCell(ix, iy);
            if (tmx < tmy) {
                r_cell = tmx;
                tmx += tdx;
                ix += stepx;
                if (ix < 0 || ix >= nx_) break;
            } else {
                if (tmy == inf) break;
                r_cell = tmy;
                tmy += tdy;
                iy += stepy;
                if (iy < 0 || iy >= ny_) break;
            }
        }
    }
    if (best.primitive == -3) return std::nullopt;
    return best;
}

}  // namespace coopmap::sim
