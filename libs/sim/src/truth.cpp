// SPDX-License-Identifier: BSD-3-Clause
#include "coopmap/sim/truth.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

namespace coopmap::sim {
namespace {
double interiorAngle(const Eigen::Vector2d& prev,
                     const Eigen::Vector2d& p,
                     const Eigen::Vector2d& next) {
    const Eigen::Vector2d a = (prev - p).normalized(), b = (next - p).normalized();
    return std::acos(std::clamp(a.dot(b), -1.0, 1.0));
}
}  // namespace

std::vector<VisibleStructure> visibleStructures(const LidarTurn& turn,
                                                const SceneGeometry& g,
                                                const Eigen::Isometry3d& T_world_sensor,
                                                const TruthParams& p) {
    const Eigen::Matrix3d& R = T_world_sensor.linear();
    const double yaw = std::atan2(R(1, 0), R(0, 0));
    const double c = std::cos(yaw), s = std::sin(yaw);
    const Eigen::Vector2d o = T_world_sensor.translation().head<2>();
    // A vertex outside the window (eq. 7) is not in the slice, whatever is seen next to it.
    const auto inWindow = [&](const Eigen::Vector2d& q) {
        const Eigen::Vector2d d = q - o;
        const double lx = c * d.x() + s * d.y(), ly = -s * d.x() + c * d.y();
        const double h = p.window_half_size + p.vertex_window_margin;
        return p.vertex_window_margin < 0 || (std::abs(lx) <= h && std::abs(ly) <= h);
    };
    // (primitive, face, cell x, cell y) of every counted hit.
    std::vector<std::tuple<int, int, int, int>> keys;
    keys.reserve(turn.returns.size() / 2);
    for (const auto& r : turn.returns) {
        if (r.primitive < 0) continue;
        const double h = r.world.z() - g.floorZ();
        if (h < p.z_min || h > p.z_max) continue;
        const Eigen::Vector2d d = r.world.head<2>().cast<double>() - o;
        const double lx = c * d.x() + s * d.y(), ly = -s * d.x() + c * d.y();
        if (std::abs(lx) > p.window_half_size || std::abs(ly) > p.window_half_size) continue;
        keys.emplace_back(r.primitive,
                          r.face,
                          static_cast<int>(std::floor(r.world.x() / p.cell_size)),
                          static_cast<int>(std::floor(r.world.y() / p.cell_size)));
    }
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    // A cell on the edge between two faces counts for both: count cells once per primitive.
    std::map<int, int> cells_of_prim;
    std::map<std::pair<int, int>, int> cells_of_face;
    std::set<int> near_start, near_end;
    std::vector<std::tuple<int, int, int>> cells;  // (primitive, cell x, cell y), sorted
    {
        for (const auto& [prim, face, cx, cy] : keys) {
            cells.emplace_back(prim, cx, cy);
            if (face >= 0 && face < 4) ++cells_of_face[{prim, face}];
        }
        std::sort(cells.begin(), cells.end());
        cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
        for (const auto& c : cells) ++cells_of_prim[std::get<0>(c)];
        // Wall segments with hit cells near their start / end vertex.
        for (const auto& [prim, cx, cy] : cells) {
            const Primitive& pr = g.primitives()[prim];
            if (pr.kind != Primitive::Kind::Segment || pr.part < 0) continue;
            const Eigen::Vector2d ctr((cx + 0.5) * p.cell_size, (cy + 0.5) * p.cell_size);
            if ((ctr - pr.a).norm() <= p.corner_seen_distance && inWindow(pr.a))
                near_start.insert(prim);
            if ((ctr - pr.b).norm() <= p.corner_seen_distance && inWindow(pr.b))
                near_end.insert(prim);
        }
    }
    // (structure, piece, part) -> its primitive.
    std::map<std::tuple<int, int, int>, int> prim_of_part;
    for (const auto& [prim, n] : cells_of_prim) {
        const Primitive& pr = g.primitives()[prim];
        if (pr.kind == Primitive::Kind::Segment && pr.part >= 0)
            prim_of_part[{pr.structure, pr.piece, pr.part}] = prim;
    }
    std::map<int, int> faces_of_structure;
    for (const auto& [key, n] : cells_of_face)
        if (n >= 2) ++faces_of_structure[g.primitives()[key.first].structure];

    // Cells per structure (non-walls) and per wall (piece, part).
    std::map<int, int> cells_of_structure;
    std::map<std::pair<int, int>, std::map<int, int>>
        wall_parts;  // (structure, piece) -> part -> cells
    for (const auto& [prim, n] : cells_of_prim) {
        const Primitive& pr = g.primitives()[prim];
        const StructureInfo& st = g.structures()[pr.structure];
        if (!isFeatureType(st.type) || st.height < p.h_min) continue;
        if (pr.kind == Primitive::Kind::Segment) {
            if (pr.part >= 0) wall_parts[{pr.structure, pr.piece}][pr.part] += n;
        } else {
            cells_of_structure[pr.structure] += n;
        }
    }
    std::vector<VisibleStructure> out;
    for (const auto& [si, n] : cells_of_structure) {
        if (n < p.min_cells) continue;
        out.push_back(
            {si,
             g.structures()[si].type,
             -1,
             -1,
             -1,
             n,
             g.structures()[si].type == StructureType::RectColumn ? faces_of_structure[si] : 0,
             {}});
    }
    // Runs of seen, joined legs of each wall, with their open ends (for joins across walls).
    struct End {
        Eigen::Vector2d at, towards;  ///< the end vertex and a point of its leg
        bool seen = false;            ///< hit cells within corner_seen_distance of the vertex
    };
    struct Run {
        VisibleStructure v;
        int feet = 0;
        bool open = false;  ///< false: a closed wall seen all round (no ends)
        End start, end;
    };
    std::vector<Run> runs;
    for (const auto& [key, parts] : wall_parts) {
        const auto [si, piece] = key;
        const StructureInfo& st = g.structures()[si];
        const auto& pts = st.pieces[piece];
        const int nparts = static_cast<int>(st.closed ? pts.size() : pts.size() - 1);
        std::vector<int> cells(nparts, 0);
        for (const auto& [part, n] : parts) cells[part] = n;
        std::vector<bool> seen(nparts);
        for (int i = 0; i < nparts; ++i) seen[i] = cells[i] >= p.min_cells;
        const auto point = [&](int i) {
            return pts[((i % static_cast<int>(pts.size())) + static_cast<int>(pts.size())) %
                       static_cast<int>(pts.size())];
        };
        const auto wrap = [&](int i) { return ((i % nparts) + nparts) % nparts; };
        // Legs i and i + 1 join when their shared vertex is seen on both.
        const auto joined = [&](int i) {
            const auto a = prim_of_part.find({si, piece, wrap(i)});
            const auto b = prim_of_part.find({si, piece, wrap(i + 1)});
            return a != prim_of_part.end() && b != prim_of_part.end() &&
                   near_end.count(a->second) > 0 && near_start.count(b->second) > 0;
        };
        // Vertex between part i and part i + 1 is point i + 1.
        const auto isFoot = [&](int i) {
            const double a = interiorAngle(point(i), point(i + 1), point(i + 2));
            return a >= p.corner_angle_min && a <= p.corner_angle_max;
        };
        const auto emit = [&](int first, int last, int feet, bool open) {
            Run r;
            r.v = VisibleStructure{si, StructureType::WallLine, piece, first, last, 0, 0, {}};
            for (int i = first; i <= last; ++i) r.v.cells += cells[wrap(i)];
            r.v.last_part = wrap(last);
            r.feet = feet;
            r.open = open;
            if (open) {
                const Primitive& a = g.primitives()[prim_of_part.at({si, piece, wrap(first)})];
                const Primitive& b = g.primitives()[prim_of_part.at({si, piece, wrap(last)})];
                r.start = {
                    a.a, a.b, near_start.count(prim_of_part.at({si, piece, wrap(first)})) > 0};
                r.end = {b.b, b.a, near_end.count(prim_of_part.at({si, piece, wrap(last)})) > 0};
            }
            runs.push_back(r);
        };
        bool all_joined = true;
        for (int i = 0; i < nparts; ++i) all_joined = all_joined && joined(i);
        if (st.closed && all_joined &&
            std::all_of(seen.begin(), seen.end(), [](bool b) { return b; })) {
            int feet = 0;
            for (int i = 0; i < nparts; ++i) feet += isFoot(i) ? 1 : 0;
            emit(0, nparts - 1, feet, false);
            continue;
        }
        // Start after an unseen part when the polyline is closed, so that no run wraps unseen.
        int start = 0;
        if (st.closed) {
            while (seen[start] && joined(start)) ++start;
            start += 1;
        }
        for (int k = 0; k < nparts;) {
            const int i = start + k;
            if (!seen[wrap(i)]) {
                ++k;
                continue;
            }
            int j = k;
            int feet = 0;
            while (j + 1 < nparts && seen[wrap(start + j + 1)] && joined(start + j)) {
                if (isFoot(start + j)) ++feet;
                ++j;
            }
            const int first = wrap(start + k), last = wrap(start + j);
            emit(first, last < first ? last + nparts : last, feet, true);
            k = j + 1;
        }
    }
    // Runs of different walls whose ends meet at a vertex seen on both are one feature (an L
    // modelled as two polylines); chains of them join transitively.
    std::vector<int> root(runs.size());
    for (std::size_t i = 0; i < runs.size(); ++i) root[i] = static_cast<int>(i);
    const auto find = [&](int i) {
        while (root[static_cast<std::size_t>(i)] != i) i = root[static_cast<std::size_t>(i)];
        return i;
    };
    std::vector<int> join_feet(runs.size(), 0);
    for (std::size_t i = 0; i < runs.size(); ++i) {
        for (std::size_t j = i + 1; j < runs.size(); ++j) {
            if (!runs[i].open || !runs[j].open || runs[i].v.structure == runs[j].v.structure)
                continue;
            for (const End* a : {&runs[i].start, &runs[i].end})
                for (const End* b : {&runs[j].start, &runs[j].end}) {
                    if (!a->seen || !b->seen || (a->at - b->at).norm() > p.wall_join_distance)
                        continue;
                    const int ri = find(static_cast<int>(i)), rj = find(static_cast<int>(j));
                    if (ri == rj) continue;
                    root[static_cast<std::size_t>(rj)] = ri;
                    const double ang = interiorAngle(a->towards, a->at, b->towards);
                    join_feet[static_cast<std::size_t>(ri)] +=
                        join_feet[static_cast<std::size_t>(rj)] +
                        (ang >= p.corner_angle_min && ang <= p.corner_angle_max ? 1 : 0);
                }
        }
    }
    // A wall ending on the face of another (a T, not at the other's vertex) whose run is seen on
    // one side of the junction only and up to it: the slice shows one corner (the far side is
    // behind the first wall), so the two runs are one feature, as at an L.
    if (p.join_tees) {
        const auto cellsOf = [&](int prim) {
            const auto lo = std::lower_bound(
                cells.begin(), cells.end(), std::make_tuple(prim, INT_MIN, INT_MIN));
            auto hi = lo;
            while (hi != cells.end() && std::get<0>(*hi) == prim) ++hi;
            return std::make_pair(lo, hi);
        };
        for (std::size_t i = 0; i < runs.size(); ++i) {
            if (!runs[i].open) continue;
            for (const End* a : {&runs[i].start, &runs[i].end}) {
                if (!a->seen) continue;
                for (std::size_t j = 0; j < runs.size(); ++j) {
                    const Run& rj = runs[j];
                    if (j == i || rj.v.structure == runs[i].v.structure) continue;
                    const StructureInfo& st = g.structures()[rj.v.structure];
                    const int np = static_cast<int>(st.closed ? st.pieces[rj.v.piece].size()
                                                              : st.pieces[rj.v.piece].size() - 1);
                    const int last =
                        rj.v.last_part < rj.v.first_part ? rj.v.last_part + np : rj.v.last_part;
                    for (int q = rj.v.first_part; q <= last; ++q) {
                        const auto it = prim_of_part.find({rj.v.structure, rj.v.piece, q % np});
                        if (it == prim_of_part.end()) continue;
                        const Primitive& pr = g.primitives()[it->second];
                        const double len = (pr.b - pr.a).norm();
                        if (len <= 2 * p.wall_join_distance) continue;
                        const Eigen::Vector2d u = (pr.b - pr.a) / len;
                        const double t0 = (a->at - pr.a).dot(u);
                        if (t0 <= p.wall_join_distance || t0 >= len - p.wall_join_distance ||
                            std::abs((a->at - pr.a).dot(Eigen::Vector2d(-u.y(), u.x()))) >
                                p.wall_join_distance)
                            continue;
                        // Its cells: all on one side of the junction, some within reach of it.
                        int before = 0, after = 0;
                        bool near = false;
                        const auto [lo, hi] = cellsOf(it->second);
                        for (auto c = lo; c != hi; ++c) {
                            const Eigen::Vector2d ctr((std::get<1>(*c) + 0.5) * p.cell_size,
                                                      (std::get<2>(*c) + 0.5) * p.cell_size);
                            const double t = (ctr - pr.a).dot(u) - t0;
                            near = near || (ctr - a->at).norm() <= p.corner_seen_distance;
                            before += t < -p.cell_size;
                            after += t > p.cell_size;
                        }
                        // The junction ends the run: the seen side is towards the run's
                        // other parts (none beyond the junction).
                        const bool ends_here = (after == 0 && before > 0 && q == last) ||
                                               (before == 0 && after > 0 && q == rj.v.first_part);
                        if (!near || !ends_here) continue;
                        const int ri = find(static_cast<int>(i)),
                                  rj_root = find(static_cast<int>(j));
                        if (ri == rj_root) continue;
                        root[static_cast<std::size_t>(rj_root)] = ri;
                        const Eigen::Vector2d side = after == 0 ? pr.a : pr.b;
                        const double ang = interiorAngle(a->towards, a->at, side);
                        join_feet[static_cast<std::size_t>(ri)] +=
                            join_feet[static_cast<std::size_t>(rj_root)] +
                            (ang >= p.corner_angle_min && ang <= p.corner_angle_max ? 1 : 0);
                    }
                }
            }
        }
    }
    // Each group is reported as its run with most cells, the others listed in `joined`.
    std::map<int, std::vector<int>> groups;
    for (std::size_t i = 0; i < runs.size(); ++i)
        groups[find(static_cast<int>(i))].push_back(static_cast<int>(i));
    for (const auto& [r, members] : groups) {
        int best = members.front(), feet = join_feet[static_cast<std::size_t>(r)], cells = 0;
        for (const int m : members) {
            const auto& run = runs[static_cast<std::size_t>(m)];
            feet += run.feet;
            cells += run.v.cells;
            if (run.v.cells > runs[static_cast<std::size_t>(best)].v.cells) best = m;
        }
        VisibleStructure v = runs[static_cast<std::size_t>(best)].v;
        v.cells = cells;
        v.type = feet == 0   ? StructureType::WallLine
                 : feet == 1 ? StructureType::Corner
                             : StructureType::MultiCorner;
        for (const int m : members)
            if (m != best) {
                const auto& o = runs[static_cast<std::size_t>(m)].v;
                v.joined.push_back({o.structure, o.piece, o.first_part, o.last_part});
            }
        out.push_back(std::move(v));
    }
    return out;
}

std::array<int, 6> attributeVector(const std::vector<VisibleStructure>& visible) {
    std::array<int, 6> g{0, 0, 0, 0, 0, 0};
    for (const auto& v : visible)
        if (isFeatureType(v.type)) ++g[static_cast<std::size_t>(v.type)];
    return g;
}

std::vector<OverlapPair> overlapPairs(const std::vector<Eigen::Vector2d>& a,
                                      const std::vector<Eigen::Vector2d>& b,
                                      double max_distance) {
    std::vector<OverlapPair> out;
    for (std::size_t i = 0; i < a.size(); ++i)
        for (std::size_t j = 0; j < b.size(); ++j) {
            const double d = (a[i] - b[j]).norm();
            if (d < max_distance) out.push_back({static_cast<int>(i), static_cast<int>(j), d});
        }
    return out;
}

}  // namespace coopmap::sim
