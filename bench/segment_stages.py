#!/usr/bin/python3
"""Per-stage time of `skelseg segment` (medians of --reps runs), as a markdown table.

    bench/segment_stages.py [--reps 3] [--resolutions 96,128] [MESH ...]

Defaults: armadillo_15k, horse_48k and buddha_25k from the shared data folder. Each run is a
fresh process; the stage times are the ones segment writes into report.json.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
STAGES = ["voxelize", "field", "skeleton", "sweep", "boundary", "graph", "prepare", "total"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("meshes", nargs="*")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--resolutions", default="96,128")
    ap.add_argument("--skelseg", default=os.path.join(ROOT, "build", "release", "skelseg"))
    args = ap.parse_args()
    data = os.environ.get("SKELSEG_DATA", os.path.join(ROOT, "..", "shared", "data"))
    meshes = args.meshes or [os.path.join(data, "meshes", m) for m in ("armadillo_15k.obj", "horse_48k.ply", "buddha_25k.off")]
    for m in meshes:
        if not os.path.exists(m):
            sys.exit(f"segment_stages: mesh '{m}' not found (set SKELSEG_DATA)")
    print("| mesh | grid | parts | " + " | ".join(STAGES) + " | sweep+boundary share |")
    print("|---" * (len(STAGES) + 4) + "|")
    with tempfile.TemporaryDirectory() as tmp:
        for m in meshes:
            for res in args.resolutions.split(","):
                times = {s: [] for s in STAGES}
                parts = None
                for _ in range(args.reps):
                    out = os.path.join(tmp, "run")
                    subprocess.run([args.skelseg, "--quiet", "segment", m, "-o", out, "--set", f"voxel.resolution={res}"],
                                   check=True, stdout=subprocess.DEVNULL)
                    with open(os.path.join(out, "report.json")) as f:
                        r = json.load(f)
                    for s in STAGES:
                        times[s].append(r["seconds"][s])
                    parts = r["parts"]
                med = {s: statistics.median(v) for s, v in times.items()}
                share = (med["sweep"] + med["boundary"]) / med["total"]
                print(f"| {os.path.basename(m)} | {res}³ | {parts} | " + " | ".join(f"{med[s]:.3f}" for s in STAGES) +
                      f" | {100 * share:.0f}% |")


if __name__ == "__main__":
    main()
