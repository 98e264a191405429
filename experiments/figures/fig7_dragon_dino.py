#!/usr/bin/python3
"""Fig. 7 of the short-cut-rule paper: the dragon and the dinosaur at 96³ — the skeleton with its
cutting points and the segmentation at two levels of detail (the second level made with
OpenMesh's quadric decimater, `skelseg decimate`, from the file we have)."""
import os

import figlib as fl

MODELS = [("dragon_2.5k.off", 1000, dict(view=(0.0, 0.3, 1.0))), ("dino_14k.off", 6000, dict(view=(0.0, 0.2, 1.0)))]


def main():
    fl.ensure_display()
    os.makedirs(fl.WORK, exist_ok=True)
    inputs = []
    for name, faces, _ in MODELS:
        src = fl.data("meshes", name)
        coarse = os.path.join(fl.WORK, f"{os.path.splitext(name)[0]}_dec{faces}.off")
        fl.skelseg("decimate", src, "--faces", faces, "-o", coarse)
        inputs += [{"files": src}, {"files": coarse}]
    out = fl.run_experiment("fig7", inputs, {"voxel.resolution": 96})
    rows = fl.summary_rows(out)
    panels, titles = [], []
    for name, faces, view in MODELS:
        stem = os.path.splitext(name)[0]
        parts = lambda run_name, label: f"{label} ({rows[run_name]['faces']} faces): {rows[run_name]['parts']} parts"
        fl.add_skeleton_and_parts(panels, titles, os.path.join(out, "runs", stem), f"fig7_{stem}",
                                  f"{stem}: skeleton, cutting points", parts(stem, stem), **view)
        coarse = f"{stem}_dec{faces}"
        panels.append(fl.segmentation_panel(os.path.join(out, "runs", coarse), os.path.join(fl.WORK, f"fig7_{coarse}_p.png"), **view))
        titles.append(parts(coarse, f"{stem} decimated"))
    fl.montage(panels, titles, os.path.join(fl.OUT, "fig7_dragon_dino.png"), cols=3)


if __name__ == "__main__":
    main()
