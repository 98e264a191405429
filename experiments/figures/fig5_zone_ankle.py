#!/usr/bin/python3
"""Fig. 5 of the short-cut-rule paper: how a boundary is found — (a) the restricting zone, the
slab of half width d between two planes perpendicular to the cutting point's direction, (b)(c)
the concave feature contour (normalized κ_min below contour.threshold) inside the zone at the
armadillo's ankle and the boundary it gives, on a high- and a lower-resolution mesh (defaults,
96³, output.zones).

The ankle is chosen from the outputs, not by hand: on the leg at x < 0, the highest accepted cut
in the lowest fifth of the height whose boundary followed a feature contour. The paper's low
resolution mesh has about 1k faces; our armadillo_1k at 96³ cuts its legs at the hips only (no
ankle refinement), so (c) is armadillo_15k."""
import json
import os

import numpy as np

import figlib as fl

MESHES = ("armadillo_43k", "armadillo_15k")


def ankle_cut(run):
    V, F, C = fl.read_ply(os.path.join(run, "segmented.ply"))
    rows = fl.read_csv(os.path.join(run, "cutting_points.csv"))
    zones = {c["row"]: c for c in json.load(open(os.path.join(run, "zones.json")))["cuts"]}
    lo, hi = V[:, 1].min(), V[:, 1].max()
    best = None
    for i, r in enumerate(rows):
        p = np.array([float(r["x"]), float(r["y"]), float(r["z"])])
        z = zones.get(i)
        if r["accepted"] != "1" or z is None or p[0] >= 0 or p[1] > lo + 0.2 * (hi - lo):
            continue
        if not any(c["state"] == "used" for c in z["contours"]):
            continue
        if best is None or p[1] > best[0][1]:
            n = np.array([float(r["nx"]), float(r["ny"]), float(r["nz"])])
            best = (p, n, r, z)
    if best is None:
        raise SystemExit(f"figures: {run}: no accepted cut with a feature contour at the ankle")
    return V, F, best


def contour_edges(F, vertices):
    """Mesh edges whose two ends are both in the contour's vertex set, as 2-point polylines."""
    inside = set(vertices)
    edges = set()
    for f in F:
        for a, b in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0])):
            if a in inside and b in inside:
                edges.add((min(a, b), max(a, b)))
    return [list(e) for e in sorted(edges)]


def plane_quad(c, n, half):
    """A square of side 2·half centred at c, perpendicular to n: vertices and two triangles."""
    u = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    Q = np.array([c + half * (su * u + sv * v) for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
    return Q, np.array([[0, 1, 2], [0, 2, 3]])


def main():
    fl.ensure_display()
    inputs = [{"files": fl.data("meshes", f"{m}.obj")} for m in MESHES]
    out = fl.run_experiment("fig5_zone", inputs, {"voxel.resolution": 96, "output.zones": True})
    panels, titles = [], []
    for k, name in enumerate(MESHES):
        run = os.path.join(out, "runs", name)
        V, F, (c, n, row, zone) = ankle_cut(run)
        d = zone["half_width"]
        zone_faces = np.zeros(len(F), bool)
        zone_faces[zone["zone_faces"]] = True
        colours = np.where(zone_faces[:, None], [[240, 150, 190]], [[205, 205, 205]])
        # The view: the zone's box grown by half, seen across the cut's direction from the front.
        P = V[np.unique(F[zone_faces])]
        mid, half = (P.min(0) + P.max(0)) / 2, (P.max(0) - P.min(0)).max() * 0.75
        box = [mid - half, mid + half]
        view = np.cross(n, [0.0, 1.0, 0.0])
        view = view if view[2] >= 0 else -view
        if k == 0:
            # (a) the zone: its faces, the two planes at ±d along the direction, the point.
            s = fl.Scene()
            s.mesh(V, F, colours, opacity=0.55)
            for side in (-1.0, 1.0):
                Q, T = plane_quad(c + side * d * n, n, 0.06)
                s.mesh(Q, T, None, colour=(0.85, 0.2, 0.3), opacity=0.35)
            s.points([c], (0.85, 0.1, 0.1), 0.006)
            s.lines(np.array([c, c + 0.05 * n]), [[0, 1]], colour=(0.85, 0.1, 0.1), radius=0.0015)
            panels.append(os.path.join(fl.WORK, "fig5_a.png"))
            fl.render(s, panels[-1], size=(600, 600), view=view, bounds=box)
            titles.append(f"(a) zone of a level-{row['level']} {row['kind']} cut, d = {d:.3f}")
        s = fl.Scene()
        s.mesh(V, F, colours)
        used = kept = dropped = 0
        for cont in zone["contours"]:
            E = contour_edges(F, cont["vertices"])
            style = {"used": ((0.05, 0.15, 0.65), 0.0022), "kept": ((0.35, 0.6, 0.95), 0.0014),
                     "dropped": ((0.45, 0.45, 0.45), 0.0010)}[cont["state"]]
            used += cont["state"] == "used"
            kept += cont["state"] == "kept"
            dropped += cont["state"] == "dropped"
            s.lines(V, E, colour=style[0], radius=style[1])
        for loop in zone["loops"]:
            s.lines(V, [loop], colour=(0.9, 0.1, 0.1), radius=0.0012, closed=True)
        s.points([c], (0.85, 0.1, 0.1), 0.004)
        panels.append(os.path.join(fl.WORK, f"fig5_{'bc'[k]}.png"))
        fl.render(s, panels[-1], size=(600, 600), view=view, bounds=box)
        titles.append(f"({'bc'[k]}) {name}: {len(F)} faces, {used + kept + dropped} contours")
    fl.montage(panels, titles, os.path.join(fl.OUT, "fig5_zone_ankle.png"), cols=3,
               caption="pink: zone faces; planes at c ± d·n; dark blue: the feature contour the boundary follows; "
                       "light blue: others that pass the angle test; grey: dropped; red: the boundary")


if __name__ == "__main__":
    main()
