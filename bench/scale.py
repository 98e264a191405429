#!/usr/bin/python3
"""How `skelseg segment` scales with the faces and with the grid, as markdown tables.

    bench/scale.py [--reps 1] [--subdivisions 3] [--resolutions 96,128,192,256] [--mesh MESH]

Faces: the mesh (default armadillo_15k from the shared data folder) and its midpoint
subdivisions (each triangle into four, the surface unchanged), written by this script into a
temporary folder, segmented at the default grid. Grid: the mesh itself at each resolution. Each
run is a fresh process; its wall time is measured here, its seconds per stage and peak memory
come from its report.json. Medians of --reps runs; each ratio is to the table's first row. A
second table per sweep gives report.json's wall phases (seconds.wall: start, read, grid, level 0, parts,
crease, hierarchy, write), their sum (seconds.run) and its share of the process's wall time.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
STAGES = ["voxelize", "field", "skeleton", "sweep", "boundary", "sheet", "prepare"]


def read_mesh(path):
    """Vertices and triangles of an OBJ or OFF file (what the shared meshes use)."""
    V, F = [], []
    with open(path) as f:
        if path.endswith(".off"):
            tokens = [t for line in f for t in line.split("#")[0].split()]
            nv, nf = int(tokens[1]), int(tokens[2])
            V = [tuple(map(float, tokens[4 + 3 * i:7 + 3 * i])) for i in range(nv)]
            i = 4 + 3 * nv
            for _ in range(nf):
                n = int(tokens[i])
                F.append(tuple(int(x) for x in tokens[i + 1:i + 1 + n]))
                i += 1 + n
        else:
            for line in f:
                t = line.split()
                if t and t[0] == "v":
                    V.append(tuple(map(float, t[1:4])))
                elif t and t[0] == "f":
                    F.append(tuple(int(x.split("/")[0]) - 1 for x in t[1:4]))
    return V, F


def subdivide(V, F):
    """Midpoint subdivision: each triangle into four."""
    V = list(V)
    mid = {}

    def m(a, b):
        key = (a, b) if a < b else (b, a)
        if key not in mid:
            mid[key] = len(V)
            V.append(tuple((x + y) / 2 for x, y in zip(V[a], V[b])))
        return mid[key]

    out = []
    for a, b, c in F:
        ab, bc, ca = m(a, b), m(b, c), m(c, a)
        out += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
    return V, out


def write_off(path, V, F):
    with open(path, "w") as f:
        f.write(f"OFF\n{len(V)} {len(F)} 0\n")
        f.writelines(f"{x!r} {y!r} {z!r}\n" for x, y, z in V)
        f.writelines(f"3 {a} {b} {c}\n" for a, b, c in F)


def write_subdivisions(mesh, times, folder):
    """sub1.off .. sub{times}.off in folder: the mesh subdivided once, twice, ... Run in a process
    of its own, so that the benchmark's own memory stays small (a forked child starts with it)."""
    V, F = read_mesh(mesh)
    for n in range(1, times + 1):
        V, F = subdivide(V, F)
        write_off(os.path.join(folder, f"sub{n}.off"), V, F)


def run(skelseg, mesh, out, sets):
    """One segmentation: report.json's seconds and parts, the process's wall seconds, and its peak
    resident memory in MB (report.json's peak_rss_kb)."""
    cmd = [skelseg, "--quiet", "segment", mesh, "-o", out, "--set", "cache.enable=false"]
    for s in sets:
        cmd += ["--set", s]
    t = time.monotonic()
    p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.monotonic() - t
    if p.returncode != 0:
        sys.exit(f"scale: {' '.join(cmd)} failed: {p.stderr.strip()}")
    with open(os.path.join(out, "report.json")) as f:
        r = json.load(f)
    return r, wall, r["peak_rss_kb"] / 1024


def median_row(skelseg, mesh, out, sets, reps):
    rows = [run(skelseg, mesh, out, sets) for _ in range(reps)]
    r = rows[-1][0]
    seconds = {s: statistics.median(x[0]["seconds"][s] for x in rows) for s in STAGES + ["total", "run"]}
    phases = {}
    for x in rows:
        for p in x[0]["seconds"]["wall"]:
            phases.setdefault(p["phase"], []).append(p["seconds"])
    return {"faces": r["faces"], "parts": r["parts"], "seconds": seconds,
            "phases": {k: statistics.median(v) for k, v in phases.items()},
            "wall": statistics.median(x[1] for x in rows), "mb": statistics.median(x[2] for x in rows),
            "grid": "x".join(str(d) for d in r["levels"][0]["grid"])}


def table(rows, first_column):
    head = f"| {first_column} | grid | parts | " + " | ".join(STAGES) + " | total | wall s | × first | peak MB | × first |"
    print(head)
    print("|---" * (len(STAGES) + 8) + "|")
    base = rows[0]
    for label, r in rows:
        s = r["seconds"]
        print(f"| {label} | {r['grid']} | {r['parts']} | " + " | ".join(f"{s[k]:.2f}" for k in STAGES) +
              f" | {s['total']:.2f} | {r['wall']:.2f} | {r['wall'] / base[1]['wall']:.1f} | {r['mb']:.0f} |"
              f" {r['mb'] / base[1]['mb']:.1f} |")
    print()


def phase_table(rows, first_column):
    """Where each row's wall time goes: report.json's seconds.wall phases (consecutive, on the
    main thread), their sum (seconds.run) and the process's wall time around them."""
    names = []
    for _, r in rows:
        names += [k for k in r["phases"] if k not in names]
    print(f"| {first_column} | " + " | ".join(names) + " | run | process wall s | run / wall |")
    print("|---" * (len(names) + 4) + "|")
    for label, r in rows:
        cells = [f"{r['phases'][k]:.2f}" if k in r["phases"] else "–" for k in names]
        run = r["seconds"]["run"]
        print(f"| {label} | " + " | ".join(cells) + f" | {run:.2f} | {r['wall']:.2f} | {run / r['wall']:.3f} |")
    print()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mesh")
    ap.add_argument("--reps", type=int, default=1)
    ap.add_argument("--subdivisions", type=int, default=3)
    ap.add_argument("--resolutions", default="96,128,192,256")
    ap.add_argument("--skelseg", default=os.path.join(ROOT, "build", "release", "skelseg"))
    ap.add_argument("--write-subdivisions", metavar="FOLDER", help=argparse.SUPPRESS)
    args = ap.parse_args()
    data = os.environ.get("SKELSEG_DATA", os.path.join(ROOT, "..", "shared", "data"))
    mesh = args.mesh or os.path.join(data, "meshes", "armadillo_15k.obj")
    if not os.path.exists(mesh):
        sys.exit(f"scale: mesh '{mesh}' not found (set SKELSEG_DATA or pass --mesh)")
    if args.write_subdivisions:
        write_subdivisions(mesh, args.subdivisions, args.write_subdivisions)
        return
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "run")
        subprocess.run([sys.executable, __file__, "--write-subdivisions", tmp, "--mesh", mesh, "--subdivisions",
                        str(args.subdivisions)], check=True)
        faces = [("the mesh", mesh)] + [(f"{4 ** n}×", os.path.join(tmp, f"sub{n}.off"))
                                         for n in range(1, args.subdivisions + 1)]
        rows = [(label, median_row(args.skelseg, path, out, [], args.reps)) for label, path in faces]
        rows = [(f"{r['faces']} ({label})", r) for label, r in rows]
        print(f"Faces: {os.path.basename(mesh)} and its midpoint subdivisions at the default grid.\n")
        table(rows, "faces")
        for (label, r), (_, prev) in zip(rows[1:], rows[:-1]):
            per_face = (r["wall"] / r["faces"]) / (prev["wall"] / prev["faces"])
            print(f"- {label}: time per face {per_face:.2f}× the row above's")
        print()
        phase_table(rows, "faces")
        grid_rows = [(f"{res}³", median_row(args.skelseg, mesh, out, [f"voxel.resolution={res}"], args.reps))
                     for res in args.resolutions.split(",")]
        print(f"Grid: {os.path.basename(mesh)} at each voxel.resolution.\n")
        table(grid_rows, "resolution")
        phase_table(grid_rows, "resolution")


if __name__ == "__main__":
    main()
