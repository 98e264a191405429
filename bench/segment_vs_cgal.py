#!/usr/bin/python3
"""`skelseg segment` end to end against CGAL's SDF segmentation, as a markdown table.

    bench/segment_vs_cgal.py [--reps 3] [--resolutions 96,128] [MESH ...]

Defaults: armadillo_15k and horse_48k from the shared data folder, and the dev split's smallest,
median and largest model by face count (one of each size class). Each run is a fresh process
timed whole (loading and writing included); skelseg with the stage cache off. The runs of one mesh
are interleaved (CGAL, then skelseg at each resolution, repeated), so that the ratios compare
runs of one sitting; medians of --reps.
"""
import argparse
import csv
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def timed(cmd):
    t = time.perf_counter()
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    seconds = time.perf_counter() - t
    if r.returncode != 0:
        sys.exit(f"segment_vs_cgal: {' '.join(cmd)} failed: {r.stderr.strip()}")
    return seconds


def dev_models(data):
    """The dev split's smallest, median and largest model by faces."""
    path = os.path.join(data, "psb-dev", "CATEGORIES.tsv")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        rows = sorted(csv.DictReader(f, delimiter="\t"), key=lambda r: int(r["faces"]))
    picks = [rows[0], rows[len(rows) // 2], rows[-1]]
    return [os.path.join(data, "psb-dev", "off", f"{r['model_id']}.off") for r in picks]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("meshes", nargs="*")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--resolutions", default="96,128")
    ap.add_argument("--skelseg", default=os.path.join(ROOT, "build", "release", "skelseg"))
    ap.add_argument("--cgal", default=os.path.join(ROOT, "build", "release", "experiments", "baselines", "cgal_segment"))
    args = ap.parse_args()
    data = os.environ.get("SKELSEG_DATA", os.path.join(ROOT, "..", "shared", "data"))
    meshes = args.meshes or [os.path.join(data, "meshes", m) for m in ("armadillo_15k.obj", "horse_48k.ply")] + dev_models(data)
    for m in meshes:
        if not os.path.exists(m):
            sys.exit(f"segment_vs_cgal: mesh '{m}' not found (set SKELSEG_DATA)")
    for b in (args.skelseg, args.cgal):
        if not os.access(b, os.X_OK):
            sys.exit(f"segment_vs_cgal: '{b}' is not built (scripts/setup)")
    resolutions = [int(r) for r in args.resolutions.split(",")]
    header = "| mesh | faces | CGAL SDF (k = 5) |" + "".join(f" skelseg {r}³ | ratio |" for r in resolutions)
    print(header)
    print("|---" * (3 + 2 * len(resolutions)) + "|")
    with tempfile.TemporaryDirectory() as tmp:
        for m in meshes:
            cgal, ours = [], {r: [] for r in resolutions}
            for _ in range(args.reps):
                cgal.append(timed([args.cgal, m, os.path.join(tmp, "cgal.seg")]))
                for r in resolutions:
                    ours[r].append(timed([args.skelseg, "--quiet", "segment", m, "-o", os.path.join(tmp, "seg"),
                                          "--set", "cache.enable=false", "--set", f"voxel.resolution={r}"]))
            faces = sum(1 for line in open(os.path.join(tmp, "seg", "labels.seg")) if line.strip())
            c = statistics.median(cgal)
            row = f"| {os.path.basename(m)} | {faces} | {c:.2f} s |"
            for r in resolutions:
                s = statistics.median(ours[r])
                row += f" {s:.2f} s | {s / c:.2f} |"
            print(row, flush=True)


if __name__ == "__main__":
    main()
