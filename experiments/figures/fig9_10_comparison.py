#!/usr/bin/python3
"""Figs. 9 and 10 of the short-cut-rule paper, with peers that run here in place of the cited
methods: our segmentation beside CGAL 5.5's SDF segmentation and a CGAL skeleton-based
segmentation (experiments/baselines/cgal_segment) on the paper's models (dinosaur, hand, bunny,
horse, dinopet), each scored against nothing (no ground truth for these meshes): parts and time."""
import os
import subprocess
import time

import numpy as np

import figlib as fl

MODELS = [("dino_14k.off", (0.0, 0.2, 1.0)), ("hand_8k.obj", (0.0, 0.0, 1.0)), ("bunny_3.5k.off", (0.0, 0.0, 1.0)),
          ("horse_20k.off", (0.0, 0.0, 1.0)), ("dinopet_8k_open.off", (0.0, 0.0, 1.0))]
CGAL = os.path.join(fl.ROOT, "build", "release", "experiments", "baselines", "cgal_segment")


def main():
    fl.ensure_display()
    if not os.path.exists(CGAL):
        raise SystemExit(f"fig9_10: {CGAL} not built (scripts/setup installs libcgal-dev; rebuild)")
    out = fl.run_experiment("fig9", [{"files": fl.data("meshes", m)} for m, _ in MODELS], {})
    rows = fl.summary_rows(out)
    panels, titles, table = [], [], []
    for name, view in MODELS:
        stem = os.path.splitext(name)[0]
        run = os.path.join(out, "runs", stem)
        V, F, C = fl.read_ply(os.path.join(run, "segmented.ply"))
        s = fl.Scene()
        s.mesh(V, F, C)
        panels.append(os.path.join(fl.WORK, f"fig9_{stem}_ours.png"))
        fl.render(s, panels[-1], view=view)
        titles.append(f"{stem}: ours, {rows[stem]['parts']} parts, {float(rows[stem]['seconds']):.1f} s")
        entry = [stem, rows[stem]["parts"], f"{float(rows[stem]['seconds']):.2f}"]
        for method in ("sdf", "skeleton"):
            seg = os.path.join(fl.WORK, f"fig9_{stem}_{method}.seg")
            t0 = time.time()
            r = subprocess.run([CGAL, fl.data("meshes", name), seg, method], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            dt = time.time() - t0
            png = os.path.join(fl.WORK, f"fig9_{stem}_{method}.png")
            if r.returncode != 0 or not os.path.exists(seg):
                titles.append(f"CGAL {method}: failed ({r.stderr.strip()[:40]})")
                panels.append("")
                entry += ["failed", "–"]
                continue
            labels = fl.compact([int(x) for x in open(seg).read().split()])
            if len(labels) != len(F):
                titles.append(f"CGAL {method}: {len(labels)} labels for {len(F)} faces")
                panels.append("")
                entry += ["mismatch", "–"]
                continue
            s = fl.Scene()
            s.mesh(V, F, np.array([fl.label_colour(l) for l in labels]))
            fl.render(s, png, view=view)
            panels.append(png)
            parts = len(set(labels))
            titles.append(f"CGAL {'SDF' if method == 'sdf' else 'skeleton-based'}: {parts} parts, {dt:.1f} s")
            entry += [str(parts), f"{dt:.2f}"]
        table.append(entry)
    fl.montage(panels, titles, os.path.join(fl.OUT, "fig9_10_comparison.png"), cols=3, panel_size=3.0)
    with open(os.path.join(fl.OUT, "fig9_10_comparison.md"), "w") as f:
        f.write("# Ours beside CGAL (the paper's comparison models)\n\nParts found and seconds per model on this "
                "machine (ours: `skelseg segment` defaults at 96³; CGAL 5.5: SDF with 5 clusters and smoothing 0.26, "
                "and the skeleton-based diameter with the same clustering).\n\n")
        f.write("| model | ours parts | ours s | CGAL SDF parts | CGAL SDF s | CGAL skeleton parts | CGAL skeleton s |\n")
        f.write("|---|---|---|---|---|---|---|\n")
        for e in table:
            f.write("| " + " | ".join(e) + " |\n")


if __name__ == "__main__":
    main()
