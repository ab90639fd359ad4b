#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
# Writes the built-in simulator scenes share/coopmap/scenes/*.json (format: scenes/README.md).
# The JSON files are the source of truth; this script is how they were laid out (rerun it after
# editing a building, then check the top views: coopmap simulate --scene NAME --max-turns 1 ...).
import json
import math
import os

OUT = os.path.join(os.path.dirname(__file__), "..", "share", "coopmap", "scenes")


def length(pts):
    return sum(math.dist(a, b) for a, b in zip(pts, pts[1:]))


def cum(pts):
    c = [0.0]
    for a, b in zip(pts, pts[1:]):
        c.append(c[-1] + math.dist(a, b))
    return c


def door(at, width=0.9, height=2.1):
    return {"at": round(at, 3), "width": width, "height": height}


def arc_points(c, r, a0, a1, step=10):
    n = max(1, int(abs(a1 - a0) / step))
    return [(round(c[0] + r * math.cos(math.radians(a0 + (a1 - a0) * i / n)), 3),
             round(c[1] + r * math.sin(math.radians(a0 + (a1 - a0) * i / n)), 3)) for i in range(n + 1)]


def clean(o):
    if isinstance(o, tuple):
        return [float(v) for v in o]
    if isinstance(o, list):
        return [clean(v) for v in o]
    if isinstance(o, dict):
        return {k: clean(v) for k, v in o.items()}
    return o


def write(name, scene):
    with open(os.path.join(OUT, name + ".json"), "w") as f:
        json.dump(clean(scene), f, indent=1)
        f.write("\n")


# --- lab (paper scenario 1) ------------------------------------------------------------------
def lab_building():
    outer = [(43.3, 12), (51, 12), (51, -5), (35, -5), (35, 0), (0, 0), (0, 2.4), (35, 2.4), (35, 12),
             (39, 12), (39, 36), (25, 36)]
    c = cum(outer)
    ops = ([door(c[4] + (35 - x) - 0.45) for x in (30, 23, 16, 9)] +
           [door(c[6] + x - 0.45) for x in (5, 12, 19, 26)] +
           [door(c[9] + (y - 12) - 0.45) for y in (20, 28)])
    walls = [{"id": "outer", "points": outer, "openings": ops},
             {"id": "offices_south", "points": [(0, 0), (0, -4), (35, -4)]},
             {"id": "offices_north", "points": [(0, 2.4), (0, 6.4), (35, 6.4)]},
             {"id": "rooms_west", "points": [(35, 12), (35, 36)]},
             {"id": "rooms_west_partition", "points": [(35, 24), (39, 24)]},
             {"id": "parapet", "points": [(43.3, 12), (43.3, 36)], "height": 0.9},
             {"id": "west_corridor_north", "points": [(43.3, 36), (43.3, 39.5), (25, 39.5), (25, 36)]}]
    walls += [{"id": f"office_s{i + 1}", "points": [(x, 0), (x, -4)]} for i, x in enumerate((6.5, 13.5, 20.5, 27.5))]
    walls += [{"id": f"office_n{i + 1}", "points": [(x, 2.4), (x, 6.4)]} for i, x in enumerate((8.5, 15.5, 22.5, 29.5))]
    cols = [{"id": f"lobby_col{i + 1}", "center": [x, y], "size": [0.8, 0.8]}
            for i, (x, y) in enumerate([(x, y) for y in (-1.5, 4.5, 9) for x in (39, 43, 47)])]
    cols += [{"id": f"open_col{i + 1}", "center": [43.3, y], "size": [0.6, 0.6]}
             for i, y in enumerate((14, 18, 22, 26, 30, 34))]
    beams = [{"id": f"lobby_beam{i + 1}", "from": [35, y], "to": [51, y], "width": 0.4, "depth": 0.5}
             for i, y in enumerate((-1.5, 4.5, 9))]
    beams += [{"id": f"corridor_beam{i + 1}", "from": [x, 0], "to": [x, 2.4], "width": 0.3, "depth": 0.3}
              for i, x in enumerate(range(5, 35, 5))]
    clutter = [
        {"id": "bench1", "center": [36.5, 10.5], "size": [1.5, 0.5], "height": 0.45},
        {"id": "bench2", "center": [49.5, 7], "size": [0.5, 1.5], "height": 0.45},
        {"id": "planter1", "center": [49.5, -4], "size": [0.8, 0.8], "height": 0.8},
        {"id": "bin1", "shape": "cylinder", "center": [10, 0.3], "diameter": 0.4, "height": 0.7},
        {"id": "bin2", "shape": "cylinder", "center": [25, 2.1], "diameter": 0.4, "height": 0.7},
        {"id": "bin3", "shape": "cylinder", "center": [36, -4.4], "diameter": 0.5, "height": 0.8},
        {"id": "bench3", "center": [39.4, 25], "size": [0.4, 1.5], "height": 0.45},
        {"id": "seat1", "center": [50.4, 1], "size": [0.5, 0.5], "height": 0.45}]
    return {"ceiling_height": 3.0, "walls": walls, "rect_columns": cols, "beams": beams, "clutter": clutter}


lab = {"name": "lab",
       "description": "Laboratory building (paper scenario 1): an enclosed corridor with offices, a lobby "
                      "with rectangular columns and ceiling beams, an open corridor along a courtyard "
                      "(columns and a low parapet) turning west. Robot 1: enclosed corridor and lobby; "
                      "robot 2: lobby and open corridor; they overlap in the lobby."}
lab.update(lab_building())
lab["robots"] = [{"name": "robot1", "waypoints": [(0.6, 1.2), (36.5, 1.2), (45, 1.2), (45, 7), (38, 7)]},
                 {"name": "robot2", "waypoints": [(49.5, -3), (45, -3), (45, 7), (41, 7), (41, 12), (41, 37.7),
                                                  (31, 37.7)]}]
lab["single"] = {"name": "single", "waypoints": [(0.6, 1.2), (36.5, 1.2), (41, 1.2), (41, 12), (41, 37.7), (31, 37.7)]}
write("lab", lab)

lab_disjoint = {"name": "lab_disjoint",
                "description": "The lab building with two robots that never see the same area: robot 1 "
                               "in the west half of the enclosed corridor, robot 2 in the north part of "
                               "the open corridor (for testing that no false merge is made)."}
lab_disjoint.update(lab_building())
lab_disjoint["robots"] = [{"name": "robot1", "waypoints": [(0.6, 1.2), (20, 1.2)]},
                          {"name": "robot2", "waypoints": [(41, 18), (41, 37.7), (28, 37.7)]}]
write("lab_disjoint", lab_disjoint)


# --- teaching (paper scenario 2) ---------------------------------------------------------------
def teaching():
    # Lobby 20 x 20 m at the origin with round columns; an enclosed corridor east (y 14..16.5) to
    # x = 55; an aisle south along x 55..58 to y = -10, then west along y -10..-7 back to the
    # lobby's south door; an open corridor west of the lobby (y 6..9) with columns on its south side.
    lobby_sw = [(9, 0), (0, 0), (0, 5.5)]
    north = [(-16, 9), (0, 9), (0, 20), (20, 20), (20, 16.5), (55, 16.5), (55, 17.5), (58, 17.5)]
    east = [(58, 17.5), (58, -10), (9, -10), (9, 0)]
    inner = [(12, -7), (55, -7), (55, 14), (20, 14), (20, 0), (12, 0), (12, -7)]
    cn = cum(north)
    north_ops = [door(cn[4] + (x - 20) - 0.45) for x in (25, 32, 39, 46)]
    north_ops += [door(cn[0] + (x + 16) - 0.45) for x in (-12, -6)]
    ci = cum(inner)
    inner_ops = [door(ci[2] + (55 - x) - 0.45) for x in (50, 43, 36, 29)]
    inner_ops += [door(ci[1] + (y + 7) - 0.45) for y in (-2, 5)]
    walls = [{"id": "lobby_sw", "points": lobby_sw},
             {"id": "north_wing", "points": north, "openings": north_ops},
             {"id": "east_wing", "points": east},
             {"id": "inner_block", "points": inner, "openings": inner_ops},
             {"id": "offices_back", "points": [(20, 20), (55, 20), (55, 17.5)]},
             {"id": "garden_parapet", "points": [(0, 5.5), (-16, 5.5)], "height": 0.8},
             {"id": "open_end", "points": [(-16, 5.5), (-16, 9)]},
             {"id": "classroom_wall", "points": [(20, 4), (51, 4), (51, 10), (24, 10), (24, 14)]}]
    for i, x in enumerate((27.5, 34.5, 41.5, 48.5)):
        walls.append({"id": f"office_{i + 1}", "points": [(x, 16.5), (x, 20)]})
    round_cols = [{"id": f"lobby_col{i + 1}", "center": [x, y], "radius": 0.35}
                  for i, (x, y) in enumerate([(x, y) for y in (5, 10, 15) for x in (5, 10, 15)])]
    round_cols += [{"id": f"open_col{i + 1}", "center": [x, 6.0], "radius": 0.25}
                   for i, x in enumerate((-3, -7, -11, -15))]
    rect_cols = [{"id": f"aisle_pier{i + 1}", "center": [57.7, y], "size": [0.6, 0.6]}
                 for i, y in enumerate((12, 6, 0, -5))]
    rect_cols += [{"id": f"south_pier{i + 1}", "center": [x, -9.7], "size": [0.6, 0.6]}
                  for i, x in enumerate((50, 42, 34, 26, 18))]
    beams = [{"id": f"lobby_beam{i + 1}", "from": [0, y], "to": [20, y], "width": 0.4, "depth": 0.6}
             for i, y in enumerate((5, 10, 15))]
    clutter = [{"id": "bench1", "center": [2, 12.5], "size": [0.5, 1.8], "height": 0.45},
               {"id": "bench2", "center": [18, 7.5], "size": [0.5, 1.8], "height": 0.45},
               {"id": "bin1", "shape": "cylinder", "center": [19.5, 0.5], "diameter": 0.4, "height": 0.7},
               {"id": "bin2", "shape": "cylinder", "center": [40, 14.3], "diameter": 0.4, "height": 0.7},
               {"id": "bin3", "shape": "cylinder", "center": [57.6, 3], "diameter": 0.4, "height": 0.7},
               {"id": "planter1", "center": [-8, 8.6], "size": [0.8, 0.5], "height": 0.7}]
    return {"ceiling_height": 3.2, "walls": walls, "round_columns": round_cols, "rect_columns": rect_cols,
            "beams": beams, "clutter": clutter}


t = {"name": "teaching",
     "description": "Teaching building (paper scenario 2): a lobby with round columns, an enclosed "
                    "corridor with offices, an aisle with piers round the classroom block, and an open "
                    "corridor along a garden. Robot 1 leaves the lobby through the corridor and the "
                    "aisle and comes back; robot 2 starts where robot 1 ends and takes the open corridor."}
t.update(teaching())
r1 = [(2.5, 0.8), (2.5, 12.5), (12.5, 12.5), (17.5, 15.25), (56.5, 15.25), (56.5, -8.2), (10.5, -8.2),
      (10.5, 2.5), (5, 2.5)]
r2 = [(5, 3), (2.5, 3), (2.5, 7.5), (-13, 7.5), (-13, 7.4), (2, 7.5), (2.5, 3)]
t["robots"] = [{"name": "robot1", "waypoints": r1}, {"name": "robot2", "waypoints": r2}]
t["single"] = {"name": "single", "waypoints": r1[:-1] + [(5, 3)] + r2[1:]}
write("teaching", t)


# --- parking (paper scenario 3) -----------------------------------------------------------------
def parking():
    # An entrance channel from the north: straight, then a quarter turn between two arc walls
    # (centre (10, 10), radii 7 and 11), into a parking hall x 12..52, y -28..9 with a grid of
    # rectangular columns and a rounded corner (arc wall) in the south-east.
    walls = [{"id": "channel_west", "points": [(-1, 16), (-1, 10)]},
             {"id": "channel_east", "points": [(3, 16), (3, 10)]},
             {"id": "channel_end", "points": [(-1, 16), (3, 16)], "height": 1.1},
             {"id": "hall_north", "points": [(10, 3), (12, 3), (12, 9), (52, 9), (52, -22)]},
             {"id": "hall_south", "points": [(46, -28), (12, -28), (12, -1), (10, -1)]},
             {"id": "ramp_curb", "points": [(13, -27.5), (22, -27.5)], "height": 0.15}]
    arcs = [{"id": "channel_inner", "center": [10, 10], "radius": 7, "from_deg": 180, "to_deg": 270},
            {"id": "channel_outer", "center": [10, 10], "radius": 11, "from_deg": 180, "to_deg": 270},
            {"id": "hall_corner", "center": [46, -22], "radius": 6, "from_deg": 270, "to_deg": 360}]
    cols = [{"id": f"col_{i}_{j}", "center": [x, y], "size": [0.8, 0.8]}
            for i, y in enumerate((6, -4, -14, -24)) for j, x in enumerate((16, 24, 32, 40, 48))]
    beams = [{"id": f"beam_{i}", "from": [12, y], "to": [52, y], "width": 0.5, "depth": 0.6}
             for i, y in enumerate((6, -4, -14, -24))]
    clutter = [{"id": f"wheel_stop_{i}", "center": [x, y], "size": [1.6, 0.2], "height": 0.15}
               for i, (x, y) in enumerate([(20, 4.5), (28, 4.5), (36, -5.5), (44, -15.5), (28, -25.5)])]
    clutter += [{"id": "bollard1", "shape": "cylinder", "center": [12.8, 2.5], "diameter": 0.2, "height": 0.9},
                {"id": "bollard2", "shape": "cylinder", "center": [12.8, -0.5], "diameter": 0.2, "height": 0.9}]
    return {"ceiling_height": 3.0, "walls": walls, "arc_walls": arcs, "rect_columns": cols, "beams": beams,
            "clutter": clutter}


channel = [(1, 12), (1, 10)] + arc_points((10, 10), 9, 180, 270)[1:] + [(13, 1)]
p2 = {"name": "parking",
      "description": "Underground parking (paper scenario 3): an entrance channel between arc walls and a "
                     "parking hall full of rectangular columns, with a rounded corner. Robot 1: channel "
                     "and the hall's north aisle; robot 2: the hall, sharing robot 1's cross aisle at x = 26."}
p2.update(parking())
p2["robots"] = [{"name": "robot1", "waypoints": channel + [(26, 1), (26, -7.5)]},
                {"name": "robot2", "waypoints": [(38, 1.5), (26.5, 1.5), (26.5, -19), (17.5, -19)]}]
p2["single"] = {"name": "single", "waypoints": channel + [(26, 1), (26.5, -8), (26.5, -19), (17.5, -19)]}
write("parking", p2)

p3 = {"name": "parking3",
      "description": "The parking hall with three robots (paper section E, Fig. 18): robot 1 channel and "
                     "north aisle, robot 2 the east cross aisle and the south aisle, robot 3 the south "
                     "and middle aisles; each robot overlaps the next."}
p3.update(parking())
p3["robots"] = [{"name": "robot1", "waypoints": channel + [(36, 1)]},
                {"name": "robot2", "waypoints": [(35.5, 1.5), (44, 1), (44, -19), (20, -19)]},
                {"name": "robot3", "waypoints": [(30, -19.5), (20, -19), (20, -9), (40, -9)]}]
p3["default_robots"] = 3
write("parking3", p3)

p4 = {"name": "parking4",
      "description": "The parking hall with four robots (paper section E, Fig. 18): as parking3, with "
                     "robot 4 in the east of the middle aisle and the rounded corner."}
p4.update(parking())
p4["robots"] = [{"name": "robot1", "waypoints": channel + [(36, 1)]},
                {"name": "robot2", "waypoints": [(35.5, 1.5), (44, 1), (44, -19), (30, -19)]},
                {"name": "robot3", "waypoints": [(31, -19.5), (20, -19), (20, -9), (32, -9)]},
                {"name": "robot4", "waypoints": [(31, -9.5), (44, -9), (50, -9), (50, -20), (44, -24.5)]}]
p4["default_robots"] = 4
write("parking4", p4)
