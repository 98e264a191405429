#!/usr/bin/python3
"""Segments a dev-split model from Python, prints its benchmark metrics against the human
references and plots the G(p) profile of the branch whose cut was accepted first.

    PYTHONPATH=build/release/python /usr/bin/python3 experiments/python_example.py [MODEL] [-o PNG]

MODEL is a psb-dev model number (default 1, a human); the data folder is SKELSEG_DATA or
../shared/data. Writes the plot to build/python_example_MODEL.png unless -o names another file.
"""
import argparse
import os
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import skelseg  # noqa: E402

root = pathlib.Path(__file__).resolve().parent.parent
ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("model", nargs="?", default="1")
ap.add_argument("-o", "--output", type=pathlib.Path)
ap.add_argument("--resolution", type=int, default=96)
args = ap.parse_args()

data = pathlib.Path(os.environ.get("SKELSEG_DATA", root.parent / "shared" / "data"))
psb = data / "psb-dev"
V, F = skelseg.load_mesh(psb / "off" / f"{args.model}.off")
refs = [np.loadtxt(p, dtype=int) for p in sorted((psb / "seg" / args.model).glob("*.seg"))]

result = skelseg.segment(V, F, **{"voxel.resolution": args.resolution})
scores = skelseg.evaluate(V, F, result["labels"], refs)
m = scores["mean"]
seconds = result["report"]["seconds"]["total"]
print(f"model {args.model}: {len(F)} faces, {result['parts']} parts in {seconds:.2f} s, {len(refs)} references")
cd = m["cut_discrepancy"]
print(f"  1-RI {m['one_minus_rand_index']:.4f}  HD {m['hamming']:.4f}  GCE {m['gce']:.4f}  LCE {m['lce']:.4f}  "
      f"CD {'n/a' if cd is None else f'{cd:.4f}'}")

# The profile of the first accepted cut (level 0 when there is one), with its cutting points.
# Sheet cuts (flat appendages) lie on no profile: their profile is None.
swept = [c for c in result["cuts"] if c["profile"] is not None]
accepted = [c for c in swept if c["accepted"]]
cut = accepted[0] if accepted else (swept[0] if swept else None)
level = result["levels"][cut["run"] if cut is not None else 0]
if not level["profiles"]:
    raise SystemExit("no branch was swept: nothing to plot")
index = cut["profile"] if cut is not None else 0
profile = level["profiles"][index]
fig, ax = plt.subplots(figsize=(7, 3.2), dpi=120)
ax.plot(profile["g"], color="#335", lw=1.2, label="G(p)")
ax.axhline(0, color="#999", lw=0.6)
for c in result["cuts"]:
    if cut is not None and (c["run"], c["profile"]) == (cut["run"], index):
        ax.axvline(c["sample"], color="#2a2" if c["accepted"] else "#c33", lw=0.8, ls="-" if c["accepted"] else ":")
ax.set_xlabel("sample along the branch")
ax.set_ylabel("G(p)")
ax.set_title(f"psb {args.model}: level {level['level']}, branch {profile['branch']} (green: accepted cut)")
fig.tight_layout()
out = args.output or root / "build" / f"python_example_{args.model}.png"
out.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(out)
print(f"G(p) profile in {out}")
