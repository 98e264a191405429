#!/usr/bin/python3
"""Fig. 6 of the short-cut-rule paper: the cow (cow_2903, 128³) — the core skeleton, the level-1
skeleton with 30% divergence seeds, and the segmentation from each."""
import os

import figlib as fl


def main():
    fl.ensure_display()
    cow = [{"files": fl.data("meshes", "cow_2903.obj")}]
    core = fl.run_experiment("fig6_core", cow, {"voxel.resolution": 128, "skeleton.divergence_percent": 0.0})
    level1 = fl.run_experiment("fig6_level1", cow, {"voxel.resolution": 128, "skeleton.divergence_percent": 30.0})
    view = dict(view=(0.3, 0.35, 1.0), up=(0, 1, 0))
    panels, titles = [], []
    for out, tag, label in ((core, "core", "core skeleton"), (level1, "level1", "level-1 skeleton (30% divergence seeds)")):
        run = os.path.join(out, "runs", "cow_2903")
        rows = fl.summary_rows(out)["cow_2903"]
        fl.add_skeleton_and_parts(panels, titles, run, f"fig6_{tag}", f"{label}: {rows['cutting_points']} cutting points",
                                  f"segmentation from the {label.split(' (')[0]}: {rows['parts']} parts", **view)
    fl.montage(panels, titles, os.path.join(fl.OUT, "fig6_cow.png"), cols=2, panel_size=4.0)


if __name__ == "__main__":
    main()
