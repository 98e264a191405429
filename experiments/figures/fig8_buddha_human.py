#!/usr/bin/python3
"""Fig. 8 of the short-cut-rule paper: the Buddha and a human figure (human_7k in place of David)
at 256³ — skeleton with cutting points and the segmentation."""
import os

import figlib as fl

MODELS = [("buddha_25k.off", dict(view=(0.0, 0.0, 1.0))), ("human_7k.obj", dict(view=(0.0, 0.0, 1.0)))]


def main():
    fl.ensure_display()
    out = fl.run_experiment("fig8", [{"files": fl.data("meshes", m)} for m, _ in MODELS], {"voxel.resolution": 256})
    rows = fl.summary_rows(out)
    panels, titles = [], []
    for name, view in MODELS:
        stem = os.path.splitext(name)[0]
        run = os.path.join(out, "runs", stem)
        fl.add_skeleton_and_parts(panels, titles, run, f"fig8_{stem}", f"{stem}: skeleton at 256³, cutting points",
                                  f"{stem}: {rows[stem]['parts']} parts, {float(rows[stem]['seconds']):.1f} s", **view)
    fl.montage(panels, titles, os.path.join(fl.OUT, "fig8_buddha_human.png"), cols=4)


if __name__ == "__main__":
    main()
