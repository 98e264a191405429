#!/usr/bin/python3
"""Smoke test of the figure pipeline: segments the built-in star, renders it offscreen and checks
the PNG has the requested size and more than one colour where the mesh is. Exit 0 on success.
    smoke.py OUT_DIR"""
import os
import sys

import figlib as fl


def main():
    fl.ensure_display()
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    mesh = os.path.join(out, "star.ply")
    fl.skelseg("shape", "star", "--set", "resolution=32", "-o", mesh)
    seg = os.path.join(out, "seg")
    fl.skelseg("segment", mesh, "--set", "voxel.resolution=48", "-o", seg)
    V, F, C = fl.read_ply(os.path.join(seg, "segmented.ply"))
    s = fl.Scene()
    s.mesh(V, F, C)
    png = os.path.join(out, "star.png")
    fl.render(s, png, size=(320, 240))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import numpy as np
    img = mpimg.imread(png)
    if img.shape[0] != 240 or img.shape[1] != 320:
        sys.exit(f"smoke: {png} is {img.shape[1]}x{img.shape[0]}, not 320x240")
    rgb = (img[..., :3] * 255).astype(int)
    mesh_px = rgb[(rgb != 255).any(axis=2)]
    if len(mesh_px) < 0.05 * 320 * 240:
        sys.exit(f"smoke: {png} is blank ({len(mesh_px)} non-background pixels)")
    # Part colours: at least two hues (30° bins holding 2% of the mesh pixels each) among the
    # saturated mesh pixels; shading changes brightness, not hue, so a one-colour mesh fails.
    from matplotlib.colors import rgb_to_hsv
    hsv = rgb_to_hsv(mesh_px / 255.0)
    hue = hsv[hsv[:, 1] > 0.2, 0]
    counts = np.bincount((hue * 12).astype(int) % 12, minlength=12)
    hues = int((counts >= 0.02 * len(mesh_px)).sum())
    if hues < 2:
        sys.exit(f"smoke: {png} shows {hues} hue in the mesh region; the parts are not coloured")
    print(f"smoke: ok ({len(mesh_px)} mesh pixels, {hues} hues)")


if __name__ == "__main__":
    main()
