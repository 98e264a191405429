#!/usr/bin/python3
"""The same shape, the same parts? Segments each model as given and after changes no person
would see, and scores each against the unchanged mesh's own labels (1 - RI over face pairs):

  shift-N      moved by a random fraction of a voxel (at voxel.resolution) along x, y and z
  jitter-E     every vertex moved by E of the bounding box's diagonal in a random direction (a
               file re-saved with fewer digits)
  rotate-N     a random rotation about the bounding box's centre
  quarter-A    a quarter turn about the axis A through the centre
  reorder      vertices and faces written in another order, each face's corners turned (the labels
               mapped back face by face before scoring)
  scale-1000   every coordinate times 1000
  phase-N      the mesh as it is, the lattice moved instead: voxel.phase at random (with
               voxel.anchor = box, where a shift moves the lattice with the mesh, this is the
               re-sampling a shift makes with the world's lattice)

Writes a Markdown table (mean, median, p90 and max of 1 - RI per change; the share of models
with the same part count, with the same level-0 branch count, with the same partition and with
identical labels) stamped with the commit, and a CSV of every model and change.

  experiments/stability.py --shapes                 # the built-in shapes
  experiments/stability.py --dev [--every K]        # the PSB dev split (every K-th model)
  experiments/stability.py --dev --shapes -o experiments/results/stability
  experiments/stability.py --shapes --set voxel.anchor=box --changes shift-1,phase-1,phase-2

Runs build/release/skelseg (SKELSEG_BIN overrides) at the defaults with the stage cache off;
the data folder is SKELSEG_DATA (default ../shared/data beside the project). Without it, --dev
says so and stops.
"""

import argparse
import concurrent.futures
import csv
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
BIN = Path(os.environ.get("SKELSEG_BIN", ROOT / "build/release/skelseg"))
DATA = Path(os.environ.get("SKELSEG_DATA", ROOT.parent / "shared/data"))
SHAPES = ["duo-spheres", "dumbbell", "torus", "double-torus", "cup", "bowl", "star", "quadruped"]
CHANGES = ["shift-1", "shift-2", "shift-3", "jitter-1e-5", "jitter-1e-4", "rotate-1", "rotate-2", "quarter-z",
           "quarter-x", "reorder", "scale-1000", "phase-1", "phase-2", "phase-3"]
DEFAULT_CHANGES = CHANGES[:11]


def read_off(path):
    tokens = []
    for line in Path(path).read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            tokens.extend(line.split())
    if tokens[0] != "OFF":
        raise ValueError(f"{path}: not an OFF file")
    nv, nf = int(tokens[1]), int(tokens[2])
    v = np.array(tokens[4:4 + 3 * nv], dtype=float).reshape(nv, 3)
    faces, at = [], 4 + 3 * nv
    for _ in range(nf):
        k = int(tokens[at])
        if k != 3:
            raise ValueError(f"{path}: a face of {k} corners")
        faces.append([int(t) for t in tokens[at + 1:at + 4]])
        at += 4
    return v, np.array(faces, dtype=np.int64)


def write_off(path, v, f):
    with open(path, "w") as out:
        out.write(f"OFF\n{len(v)} {len(f)} 0\n")
        np.savetxt(out, v, fmt="%.17g")
        np.savetxt(out, np.hstack([np.full((len(f), 1), 3), f]), fmt="%d")


def random_rotation(rng):
    q = rng.normal(size=4)
    a, b, c, d = q / np.linalg.norm(q)
    return np.array([[a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)],
                     [2 * (b * c + a * d), a * a - b * b + c * c - d * d, 2 * (c * d - a * b)],
                     [2 * (b * d - a * c), 2 * (c * d + a * b), a * a - b * b - c * c + d * d]])


def changed(change, v, f, resolution, seed):
    """The mesh after `change`, and for each of its faces the original face (None: the same)."""
    rng = np.random.default_rng(seed)
    lo, hi = v.min(axis=0), v.max(axis=0)
    centre, diag, voxel = (lo + hi) / 2, np.linalg.norm(hi - lo), (hi - lo).max() / resolution
    kind, _, arg = change.partition("-")
    if kind == "shift":
        return v + rng.uniform(0, 1, size=3) * voxel, f, None
    if kind == "jitter":
        d = rng.normal(size=v.shape)
        return v + float(arg) * diag * d / np.linalg.norm(d, axis=1, keepdims=True), f, None
    if kind == "rotate":
        return (v - centre) @ random_rotation(rng).T + centre, f, None
    if kind == "quarter":
        axis = "xyz".index(arg)
        r = np.eye(3)
        i, j = [k for k in range(3) if k != axis]
        r[[i, i, j, j], [i, j, i, j]] = [0, -1, 1, 0]
        return (v - centre) @ r.T + centre, f, None
    if kind == "reorder":
        vp = rng.permutation(len(v))  # new vertex k is old vertex vp[k]
        inverse = np.empty_like(vp)
        inverse[vp] = np.arange(len(vp))
        fp = rng.permutation(len(f))  # new face k is old face fp[k]
        g = inverse[f[fp]]
        turn = rng.integers(0, 3, size=len(g))
        g = np.stack([np.roll(row, -t) for row, t in zip(g, turn)]) if len(g) else g
        return v[vp], g, fp
    if kind == "scale":
        return v * float(arg), f, None
    if kind == "phase":
        return v, f, None
    raise ValueError(f"unknown change {change}")


def one_minus_ri(a, b):
    """1 - RI of two labellings of the same faces (face pairs, unweighted)."""
    a, b = np.unique(a, return_inverse=True)[1], np.unique(b, return_inverse=True)[1]
    n = len(a)
    table = np.zeros((a.max() + 1, b.max() + 1), dtype=np.int64)
    np.add.at(table, (a, b), 1)
    pairs = lambda x: (x * (x - 1) // 2).sum()
    agree = pairs(table) * 2 - pairs(table.sum(axis=1)) - pairs(table.sum(axis=0)) + n * (n - 1) // 2
    return 1.0 - agree / (n * (n - 1) // 2)


def segment(mesh, out, threads, sets):
    extra = [a for s in sets for a in ("--set", s)]
    r = subprocess.run([str(BIN), "--quiet", "--threads", str(threads), "segment", str(mesh), "-o", str(out),
                        "--set", "cache.enable=false", *extra], capture_output=True, text=True)
    if r.returncode != 0:
        return None, None, None, r.stderr.strip().splitlines()[-1] if r.stderr.strip() else "failed"
    labels = np.loadtxt(out / "labels.seg", dtype=np.int64, ndmin=1)
    report = json.loads((out / "report.json").read_text())
    level0 = report["levels"][0]
    return labels, level0["branches"], level0.get("rings"), None


def study(name, mesh, work, resolution, threads, changes, sets):
    """Rows of one model: the unchanged run, then each change against it."""
    work.mkdir(parents=True, exist_ok=True)
    v, f = read_off(mesh)
    base, branches, rings, err = segment(mesh, work / "base", threads, sets)
    if err:
        return [{"model": name, "change": "base", "error": err}]
    rows = []
    for k, change in enumerate(changes):
        cv, cf, origin = changed(change, v, f, resolution, seed=1000 + k)
        path = work / f"{change}.off"
        write_off(path, cv, cf)
        more = []
        if change.startswith("phase-"):
            more = [f"voxel.phase={np.random.default_rng(2000 + k).uniform(0, 1):.6f}"]
        labels, b, r, err = segment(path, work / change, threads, sets + more)
        path.unlink()
        if err:
            rows.append({"model": name, "change": change, "error": err})
            continue
        if origin is not None:  # back in the original face order
            back = np.empty_like(labels)
            back[origin] = labels
            labels = back
        rows.append({"model": name, "change": change, "one_minus_ri": one_minus_ri(base, labels),
                     "parts": len(np.unique(labels)), "base_parts": len(np.unique(base)),
                     "branches": b, "base_branches": branches, "identical": bool(np.array_equal(base, labels)),
                     "same_partition": bool(one_minus_ri(base, labels) == 0.0),
                     "error": ""})
    return rows


def summary(rows, title):
    out = [f"### {title}", "",
           "| change | models | mean 1 − RI | median | p90 | max | same part count | same level-0 branches | same partition "
           "| identical labels |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for change in CHANGES:
        rs = [r for r in rows if r["change"] == change and not r.get("error") and "one_minus_ri" in r]
        if not rs:
            continue
        x = np.array([r["one_minus_ri"] for r in rs])
        share = lambda ok: f"{sum(ok)} of {len(rs)}"
        out.append(f"| {change} | {len(rs)} | {x.mean():.4f} | {np.median(x):.4f} | {np.percentile(x, 90):.4f} | "
                   f"{x.max():.4f} | {share(r['parts'] == r['base_parts'] for r in rs)} | "
                   f"{share(r['branches'] == r['base_branches'] for r in rs)} | "
                   f"{share(r['same_partition'] for r in rs)} | {share(r['identical'] for r in rs)} |")
    failed = [r for r in rows if r.get("error")]
    if failed:
        out += ["", f"Failed runs ({len(failed)}): " + "; ".join(f"{r['model']} {r['change']}: {r['error']}"
                                                             for r in failed)]
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--shapes", action="store_true", help="the built-in shapes")
    ap.add_argument("--dev", action="store_true", help="the PSB dev split")
    ap.add_argument("--every", type=int, default=1, help="every K-th dev model (by id)")
    ap.add_argument("--changes", default=",".join(DEFAULT_CHANGES),
                    help=f"comma-separated, of {', '.join(CHANGES)} (default: all but phase-N)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a parameter for every run (repeatable)")
    ap.add_argument("--commit", help="the commit the binary was built from (default: HEAD, marked when the tree "
                                     "differs)")
    ap.add_argument("--jobs", type=int, default=2, help="models at once (each run on one thread)")
    ap.add_argument("-o", "--output", default="build/experiments/stability",
                    help="OUTPUT.md and OUTPUT.csv (default build/experiments/stability)")
    args = ap.parse_args()
    changes = [c for c in args.changes.split(",") if c]
    if not args.shapes and not args.dev:
        ap.error("--shapes, --dev or both")
    resolution = 96  # voxel.resolution's default: a shift is a fraction of its voxel
    with tempfile.TemporaryDirectory(prefix="skelseg-stability-") as tmp:
        tmp = Path(tmp)
        models = []
        if args.shapes:
            for shape in SHAPES:
                mesh = tmp / f"{shape}.off"
                subprocess.run([str(BIN), "--quiet", "shape", shape, "-o", str(mesh)], check=True)
                models.append(("shapes", f"shape/{shape}", mesh))
        if args.dev:
            off = DATA / "psb-dev" / "off"
            if not off.is_dir():
                sys.exit(f"stability: no dev split under {off} (SKELSEG_DATA): nothing measured")
            ids = sorted(int(p.stem) for p in off.glob("*.off"))[::args.every]
            models += [("dev", f"psb/{i}", off / f"{i}.off") for i in ids]
        rows = []
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            futures = [(group, pool.submit(study, name, mesh, tmp / name.replace("/", "_"), resolution, 1, changes,
                                           args.set))
                       for group, name, mesh in models]
            for group, fut in futures:
                for r in fut.result():
                    r["group"] = group
                    rows.append(r)
    commit = args.commit or subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                                           capture_output=True, text=True).stdout.strip() or "unknown"
    dirty = "" if args.commit else subprocess.run(
        ["git", "-C", str(ROOT), "status", "--porcelain", "--", ".", ":!experiments/results"], capture_output=True,
        text=True).stdout.strip()
    lines = [f"<!-- generated by experiments/stability.py from commit {commit}"
             f"{' (with uncommitted changes)' if dirty else ''}: {' '.join(sys.argv[1:])} -->", "",
             "# The same shape, the same parts", "",
             "Each model segmented at the defaults as given and after each change, scored as 1 − RI against "
             "its own unchanged labels (face pairs); shifts are fractions of a voxel at voxel.resolution = 96. "
             "`experiments/stability.py` says what each change is."
             + (f" Parameters besides the defaults: `{'`, `'.join(args.set)}`." if args.set else ""), ""]
    if args.shapes:
        lines += summary([r for r in rows if r["group"] == "shapes"], "The built-in shapes") + [""]
        lines += ["| shape | " + " | ".join(changes) + " |", "|---|" + "---|" * len(changes)]
        for shape in SHAPES:
            cells = []
            for change in changes:
                r = next((r for r in rows if r["model"] == f"shape/{shape}" and r["change"] == change), None)
                cells.append("–" if r is None or r.get("error") else
                             f"{r['one_minus_ri']:.3f} ({r['parts']}/{r['base_parts']})")
            lines.append(f"| {shape} | " + " | ".join(cells) + " |")
        lines += ["", "Cells: 1 − RI (parts after the change / parts as given).", ""]
    if args.dev:
        every = f", every {args.every}th model" if args.every > 1 else ""
        lines += summary([r for r in rows if r["group"] == "dev"], f"The PSB dev split{every}") + [""]
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    keys = ["group", "model", "change", "one_minus_ri", "parts", "base_parts", "branches", "base_branches",
            "same_partition", "identical", "error"]
    with open(out.with_suffix(".csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{r[k]:.6f}" if k == "one_minus_ri" and k in r else r.get(k, "")) for k in keys})
    print(out.with_suffix(".md").read_text())


if __name__ == "__main__":
    main()
