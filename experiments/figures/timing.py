#!/usr/bin/python3
"""Timing: per-stage seconds of every model the figures segment (read from the figure
experiments' summary.csv files, so run the figure scripts first), beside the paper's statement
that skeletonization took from ten minutes to hours per model. Writes timing.md."""
import glob
import os

import figlib as fl


def main():
    rows = []
    for summary in sorted(glob.glob(os.path.join(fl.WORK, "*", "summary.csv"))):
        exp = os.path.basename(os.path.dirname(summary))
        for r in fl.read_csv(summary):
            if r["status"] in ("ok", "cached") and not r["name"].startswith("shape-"):
                rows.append((exp, r))
    if not rows:
        raise SystemExit("timing: no figure experiments found in build/figures (run the figure scripts first)")
    lines = ["# Timing of the figures' models", "",
             "Seconds per stage of `skelseg segment` on this project's 2-core machine, as each figure's experiment "
             "recorded them (skeleton = critical points, tracing, graph and smoothing; field = the repulsive field "
             "by FFT). The short-cut-rule paper reports that its skeletonization alone took from ten minutes to "
             "hours per model.", "",
             "| figure run | model | faces | grid | voxelize | field | skeleton | sweep | boundary | graph | total | parts |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    import json
    for exp, r in rows:
        with open(os.path.join(fl.WORK, exp, "runs", r["name"], "report.json")) as f:
            rep = json.load(f)
        grid = "x".join(str(x) for x in rep["levels"][0]["grid"])
        lines.append(f"| {exp} | {r['name']} | {r['faces']} | {grid} | " +
                     " | ".join(f"{float(r[k]):.2f}" for k in ("s_voxelize", "s_field", "s_skeleton", "s_sweep", "s_boundary", "s_graph", "seconds")) +
                     f" | {r['parts']} |")
    with open(os.path.join(fl.OUT, "timing.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
