#!/usr/bin/python3
"""Fig. 2 of the short-cut-rule paper: the Armadillo through the pipeline — the low- and high-res
meshes (armadillo_1k, armadillo_43k), the 96³ voxelization, the repulsive force field (a slice),
the skeleton (core and 10% level-1 seeds, the defaults) with the critical cutting points, and both segmentations."""
import os

import figlib as fl


def main():
    fl.ensure_display()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    inputs = [{"files": fl.data("meshes", "armadillo_1k.off")}, {"files": fl.data("meshes", "armadillo_43k.obj")}]
    out = fl.run_experiment("fig2", inputs, {"voxel.resolution": 96, "output.grids": True})
    lo_run, hi_run = (os.path.join(out, "runs", n) for n in ("armadillo_1k", "armadillo_43k"))
    # The two files face opposite ways (the 1k looks along -z, the 43k along +z): one camera each,
    # both from the front.
    views = {"armadillo_1k": (0.0, 0.0, -1.0), "armadillo_43k": (0.0, 0.0, 1.0)}
    panels, titles = [], []

    def panel(name, scene, title, mesh="armadillo_43k"):
        panels.append(os.path.join(fl.WORK, f"fig2_{name}.png"))
        fl.render(scene, panels[-1], size=(600, 600), view=views[mesh], up=(0, 1, 0))
        titles.append(title)

    for run, name, label in ((lo_run, "a", "armadillo_1k"), (hi_run, "b", "armadillo_43k")):
        V, F, C = fl.read_ply(os.path.join(run, "segmented.ply"))
        s = fl.Scene()
        s.mesh(V, F, None, colour=(0.8, 0.8, 0.8), wireframe=len(F) < 5000)
        panel(name, s, f"({name}) {label}: {len(F)} faces", label)

    s = fl.Scene()
    act, bounds, n = fl.voxel_actor(os.path.join(hi_run, "interior.vdb"))
    s.actor(act, bounds)
    panel("c", s, f"(c) 96³ voxelization: {n} interior voxels")

    U, Vv, Fu, Fv, M = fl.field_slice(os.path.join(hi_run, "field.vdb"), axis=2)
    fig, ax = plt.subplots(figsize=(6, 6))
    step = 2
    sel = (slice(None, None, step), slice(None, None, step))
    ax.imshow(M.T, origin="lower", extent=(U.min(), U.max(), Vv.min(), Vv.max()), cmap="Greys", alpha=0.25)
    ax.quiver(U[sel][M[sel]], Vv[sel][M[sel]], Fu[sel][M[sel]], Fv[sel][M[sel]], color="tab:blue", scale=40, width=0.003)
    ax.set_aspect("equal")
    ax.invert_xaxis()  # seen from +z, like the mesh panels
    ax.axis("off")
    panels.append(os.path.join(fl.WORK, "fig2_d.png"))
    fig.savefig(panels[-1], dpi=100, bbox_inches="tight")
    plt.close(fig)
    titles.append("(d) repulsive force, middle z slice")

    def run_panel(name, run, title, mesh="armadillo_43k", **kw):
        panels.append(fl.segmentation_panel(run, os.path.join(fl.WORK, f"fig2_{name}.png"), view=views[mesh], **kw))
        titles.append(title)

    run_panel("e", hi_run, "(e) skeleton (core + 10% level-1); cutting points (red: cut)", skeleton=True, transparent=True)
    rows = fl.summary_rows(out)
    for run, name, label in ((lo_run, "f", "armadillo_1k"), (hi_run, "g", "armadillo_43k")):
        run_panel(name, run, f"({name}) {label}: {rows[label]['parts']} parts", label)
    fl.montage(panels, titles, os.path.join(fl.OUT, "fig2_armadillo.png"), cols=4)


if __name__ == "__main__":
    main()
