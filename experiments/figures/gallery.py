#!/usr/bin/python3
"""The shared meshes on which issue 6 asks a human to recognise limbs, heads and tails
(armadillo, horse, cow, dinosaur, hand), segmented with the defaults at 128³, two views each."""
import os

import figlib as fl

MESHES = [
    ("armadillo_15k", "armadillo_15k.obj", (0, 0, 1), (0, 1, 0)),
    ("horse_48k", "horse_48k.ply", (1, 0.2, 0.3), (0, 1, 0)),
    ("cow_2903", "cow_2903.obj", (0.3, 0.35, 1.0), (0, 1, 0)),
    ("dino_14k", "dino_14k.off", (0, 1, 0.15), (0, 0, 1)),
    ("hand_8k", "hand_8k.obj", (0, 0, 1), (0, 1, 0)),
]


def main():
    fl.ensure_display()
    inputs = [{"files": fl.data("meshes", f)} for _, f, _, _ in MESHES]
    out = fl.run_experiment("gallery", inputs, {"voxel.resolution": 128})
    rows = fl.summary_rows(out)
    panels, titles = [], []
    for name, _, view, up in MESHES:
        run = os.path.join(out, "runs", name)
        back = tuple(-c for c in view)
        panels.append(fl.segmentation_panel(run, os.path.join(fl.WORK, f"gallery_{name}_a.png"), view=view, up=up))
        titles.append(f"{name}: {rows[name]['parts']} parts")
        panels.append(fl.segmentation_panel(run, os.path.join(fl.WORK, f"gallery_{name}_b.png"), view=back, up=up,
                                            skeleton=True))
        titles.append(f"{name}: skeleton, cutting points (red: cut)")
    fl.montage(panels, titles, os.path.join(fl.OUT, "gallery.png"), cols=4, panel_size=3.4)


if __name__ == "__main__":
    main()
