#!/usr/bin/env python3
"""What a learned policy attends to, measured from `mnav saliency` outputs.

usage: attention.py DIR [DIR ...]   (each DIR holds saliency.json,
map_saliency.csv and laser_saliency.csv). Prints markdown tables:

* map: the share of the mask centres (the area) and of the action's (and the value's) saliency mass -- the
  sum of S over the mask centres -- by what the centre is nearest to: the
  robot's own disc (code 1), its goal (code 3), each other robot (code 2
  cells, each given to the robot whose centre is nearest), the obstacles
  (code 4); centres farther than the mask's sigma from every one of these
  count as free space. Ties go in the map's own order (own, other, goal,
  obstacle). Also the share on the cells of each code themselves.
* by the mask centre's distance from the robot (within the laser's 4 m or
  beyond).
* each other robot within the map: its share, where it is (ahead / left of
  the robot, m) and whether the laser sees it (in the 180 degree field and
  the range, and the beam toward it not stopped short of it).
* laser: the share of the action's saliency (all frames perturbed
  together) on beams that hit another robot, an obstacle, or nothing.

attention.py --summary DIR [DIR ...] prints one row per DIR instead: the
largest change of the mean action one perturbation of the map and of the
laser makes, and the summed value saliency over each.
"""
import csv
import json
import math
import os
import sys


def nearest(cells, r, c):
    best = math.inf
    for a, b in cells:
        d = (a - r) ** 2 + (b - c) ** 2
        if d < best:
            best = d
    return math.sqrt(best)


def analyse(d):
    j = json.load(open(os.path.join(d, "saliency.json")))
    st, m = j["state"], j["map"]
    n, ext, sigma = m["cells"], m["extent"], m["sigma"]
    cell = ext / n
    rows = list(csv.DictReader(open(os.path.join(d, "map_saliency.csv"))))
    code = {(int(r["row"]), int(r["col"])): int(float(r["code"])) for r in rows}
    others = [o for o in j["others"] if abs(o["ahead"]) <= ext / 2 + 1 and abs(o["left"]) <= ext / 2 + 1]

    def robot_of(r):  # the other robot whose centre is nearest this cell's centre
        x, y = float(r["world_x"]), float(r["world_y"])
        return min(others, key=lambda o: (o["x"] - x) ** 2 + (o["y"] - y) ** 2)["agent"]

    by_code = {k: [rc for rc, v in code.items() if v == k] for k in (1, 2, 3, 4)}
    owner = {(int(r["row"]), int(r["col"])): robot_of(r) for r in rows if int(float(r["code"])) == 2}
    cells_of = {o["agent"]: [rc for rc, a in owner.items() if a == o["agent"]] for o in others}

    def kind(r, c):
        # (distance, order, label); the nearest object within sigma wins.
        cands = [(nearest(by_code[1], r, c), 0, "own disc")]
        for a, cs in cells_of.items():
            if cs:
                cands.append((nearest(cs, r, c), 1, "robot %d" % a))
        cands.append((nearest(by_code[3], r, c), 2, "own goal"))
        cands.append((nearest(by_code[4], r, c), 3, "obstacles"))
        dist, _, label = min(cands)
        return label if dist <= sigma else "free space"

    mass = {}
    area = {}
    on_code = {}
    tot = {"action": 0.0, "value": 0.0}
    for r in rows:
        rc = (int(r["row"]), int(r["col"]))
        k = kind(*rc)
        area[k] = area.get(k, 0) + 1
        for out in ("action", "value"):
            v = float(r[out])
            tot[out] += v
            mass.setdefault(k, {"action": 0.0, "value": 0.0})[out] += v
            on_code.setdefault(code[rc], {"action": 0.0, "value": 0.0})[out] += v

    # Laser: what each beam of the newest frame hits.
    lrows = list(csv.DictReader(open(os.path.join(d, "laser_saliency.csv"))))
    frames, rng, th = j["laser"]["frames"], j["laser"]["range"], st["theta"]
    newest = "range_%d" % (frames - 1)
    hit = {"another robot": 0.0, "an obstacle": 0.0, "nothing (max range)": 0.0}
    ltot = 0.0
    for r in lrows:
        a, dist, s = float(r["angle"]), float(r[newest]), float(r["action_all"])
        ltot += s
        if dist >= rng - 1e-6:
            hit["nothing (max range)"] += s
            continue
        ex, ey = st["x"] + dist * math.cos(th + a), st["y"] + dist * math.sin(th + a)
        near = any(math.hypot(o["x"] - ex, o["y"] - ey) <= o["radius"] + 0.02 for o in j["others"])
        hit["another robot" if near else "an obstacle"] += s

    def seen(o):
        dist, bearing = math.hypot(o["ahead"], o["left"]), math.atan2(o["left"], o["ahead"])
        if abs(bearing) > math.pi / 2:
            return "no: behind (outside the 180 degree laser)"
        if dist - o["radius"] > rng:
            return "no: beyond the laser's range"
        k = min(range(len(lrows)), key=lambda i: abs(float(lrows[i]["angle"]) - bearing))
        if float(lrows[k][newest]) < dist - o["radius"] - 0.05:
            return "no: occluded (the beam stops %.2f m short)" % (dist - o["radius"] - float(lrows[k][newest]))
        return "yes"

    name = "%s, agent %d, t = %g s" % (j["scenario"], j["agent"], j["time"])
    out = ["### %s" % name, ""]
    out.append("Network output: mean v = %.4f, mean w = %.4f, value = %.4f. Map saliency (sum over %d mask centres): "
               "action %.3g, value %.3g; laser, all frames (sum over %d beams): action %.3g, value %.3g." % (
                   j["outputs"]["mean_v"], j["outputs"]["mean_w"], j["outputs"]["value"], len(rows), tot["action"],
                   tot["value"], len(lrows), ltot, j["laser"]["total_value_all"]))
    mx = max(float(r["action"]) for r in rows)
    lmx = max(float(r["action_all"]) for r in lrows)
    out.append("The largest change of the mean action one perturbation makes, ||a - a'|| = sqrt(2 max S): "
               "%.4f on the map, %.4f on the laser." % (math.sqrt(2 * mx), math.sqrt(2 * lmx)))
    out.append("")
    out.append("| map: nearest object (within sigma = %.2f cells) | mask centres | action share | value share |" % sigma)
    out.append("|---|---|---|---|")
    order = ["own disc", "own goal"] + ["robot %d" % o["agent"] for o in sorted(others, key=lambda o: o["agent"])] + [
        "obstacles", "free space"]
    for k in order:
        if k in mass:
            out.append("| %s | %.3f | %.3f | %.3f |" % (k, area[k] / len(rows), mass[k]["action"] / tot["action"],
                                                      mass[k]["value"] / tot["value"]))
    robots = sum(v["action"] for k, v in mass.items() if k.startswith("robot"))
    robots_v = sum(v["value"] for k, v in mass.items() if k.startswith("robot"))
    robots_a = sum(v for k, v in area.items() if k.startswith("robot"))
    out.append("| all other robots | %.3f | %.3f | %.3f |" % (robots_a / len(rows), robots / tot["action"],
                                                          robots_v / tot["value"]))
    out.append("")
    # By distance from the robot: within the laser's range or beyond it.
    bands = [(0, 1), (1, 2), (2, 4), (4, math.inf)]
    out.append("| map: distance of the mask centre from the robot | mask centres | action share | value share |")
    out.append("|---|---|---|---|")
    for lo, hi in bands:
        sel = [r for r in rows
               if lo <= math.hypot(float(r["world_x"]) - st["x"], float(r["world_y"]) - st["y"]) < hi]
        out.append("| %s | %.3f | %.3f | %.3f |" % (
            "%g-%g m" % (lo, hi) if hi < math.inf else "> %g m (beyond the laser)" % lo, len(sel) / len(rows),
            sum(float(r["action"]) for r in sel) / tot["action"], sum(float(r["value"]) for r in sel) / tot["value"]))
    out.append("")
    names = {0: "free", 1: "own disc", 2: "other robots", 3: "own goal", 4: "obstacles"}
    out.append("| map: on the cells themselves | action share | value share |")
    out.append("|---|---|---|")
    for k in sorted(on_code):
        out.append("| %s (code %d, %d cells) | %.3f | %.3f |" % (
            names.get(k, str(k)), k, sum(1 for v in code.values() if v == k), on_code[k]["action"] / tot["action"],
            on_code[k]["value"] / tot["value"]))
    out.append("")
    out.append("| other robot | ahead (m) | left (m) | seen by the laser | map action share | map value share |")
    out.append("|---|---|---|---|---|---|")
    for o in sorted(others, key=lambda o: math.hypot(o["ahead"], o["left"])):
        k = "robot %d" % o["agent"]
        s = mass.get(k, {"action": 0.0, "value": 0.0})
        out.append("| %d (%s) | %.2f | %.2f | %s | %.3f | %.3f |" % (
            o["agent"], o["status"], o["ahead"], o["left"], seen(o), s["action"] / tot["action"],
            s["value"] / tot["value"]))
    out.append("")
    out.append("| laser beams (newest frame) hitting | action share |")
    out.append("|---|---|")
    for k, v in hit.items():
        out.append("| %s | %.3f |" % (k, v / ltot if ltot > 0 else 0.0))
    out.append("")
    return "\n".join(out)


def summary(dirs):
    """One row per DIR: the largest action change one perturbation makes on
    the map and on the laser, the summed value saliency of each, and the
    map's action shares near obstacles and near other robots."""
    out = ["| scene, agent, t | where | mean v, w | max ‖Δa‖ map | max ‖Δa‖ laser | ΣS value map | ΣS value laser |",
           "|---|---|---|---|---|---|---|"]
    for d in dirs:
        j = json.load(open(os.path.join(d, "saliency.json")))
        rows = list(csv.DictReader(open(os.path.join(d, "map_saliency.csv"))))
        lrows = list(csv.DictReader(open(os.path.join(d, "laser_saliency.csv"))))
        st = j["state"]
        inside = -1 <= st["x"] <= 1 and 1.15 <= abs(st["y"]) <= 1.85
        where = "inside" if inside else "at a mouth" if -1.4 <= st["x"] <= 1.4 and 1.0 <= abs(st["y"]) <= 2.0 \
            else "in a room"
        out.append("| %s, %d, %g s | %s (x = %.2f) | %.2f, %.2f | %.4f | %.4f | %.3g | %.3g |" % (
            j["scenario"], j["agent"], j["time"], where, st["x"], j["outputs"]["mean_v"], j["outputs"]["mean_w"],
            math.sqrt(2 * max(float(r["action"]) for r in rows)),
            math.sqrt(2 * max(float(r["action_all"]) for r in lrows)), j["map"]["total_value"],
            j["laser"]["total_value_all"]))
    return "\n".join(out)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    if sys.argv[1] == "--summary":
        print(summary(sys.argv[2:]))
    else:
        print("\n".join(analyse(d) for d in sys.argv[1:]))
