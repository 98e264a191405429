#!/usr/bin/python3
"""Resolution independence, measured: each mesh segmented at two or three levels of detail
(96³), the coarser labels transferred to the finest level by nearest face centroid, and 1 − Rand
Index between levels (table: resolution_independence.md; figure: resolution_independence.png)."""
import os

import numpy as np

import figlib as fl

FAMILIES = {
    "armadillo": ["armadillo_1k.off", "armadillo_15k.obj", "armadillo_43k.obj"],
    "bunny": ["bunny_3.5k.off", "bunny_35k.off"],
    "horse": ["horse_20k.off", "horse_48k.ply"],
    "hand": ["hand_810_open.obj", "hand_8k.obj"],
}


def centroids(run):
    V, F, _ = fl.read_ply(os.path.join(run, "segmented.ply"))
    return V[F].mean(axis=1)


def rotations():
    """The 24 rotations that map coordinate axes to coordinate axes."""
    import itertools
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1, -1), repeat=3):
            R = np.zeros((3, 3))
            for i, (j, sg) in enumerate(zip(perm, signs)):
                R[i, j] = sg
            if np.linalg.det(R) > 0:
                out.append(R)
    return out


def align(points, reference, tree):
    """The files of one model need not share a frame (the Armadillo LODs face opposite ways):
    centre both, match the bounding-box diagonals, and take the axis rotation with the smallest
    mean nearest distance to the reference."""
    c, cr = (points.min(0) + points.max(0)) / 2, (reference.min(0) + reference.max(0)) / 2
    scale = np.linalg.norm(np.ptp(reference, 0)) / np.linalg.norm(np.ptp(points, 0))
    identity = (points - c) * scale + cr
    best = (tree.query(identity)[0].mean(), identity)
    for R in rotations():
        q = (points - c) @ R.T * scale + cr
        d = tree.query(q)[0].mean()
        if d < 0.5 * best[0]:  # only a clearly better frame replaces the file's own
            best = (d, q)
    return best[1]


def main():
    fl.ensure_display()
    from scipy.spatial import cKDTree
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    inputs = [{"files": fl.data("meshes", m)} for ms in FAMILIES.values() for m in ms]
    out = fl.run_experiment("resolution", inputs, {"voxel.resolution": 96})
    rows = fl.summary_rows(out)
    lines = ["| model | level | faces | parts | 1 − RI vs finest | seconds |", "|---|---|---|---|---|---|"]
    bars = []
    for fam, meshes in FAMILIES.items():
        stems = [os.path.splitext(m)[0] for m in meshes]
        finest = os.path.join(out, "runs", stems[-1])
        tree = cKDTree(centroids(finest))
        for stem in stems:
            run = os.path.join(out, "runs", stem)
            labels = np.loadtxt(os.path.join(run, "labels.seg"), dtype=int, ndmin=1)
            # Transfer: every finest face takes the label of the nearest coarse face (after alignment).
            back = cKDTree(align(centroids(run), centroids(finest), tree))
            _, src = back.query(centroids(finest))
            moved = os.path.join(fl.WORK, f"transfer_{stem}.seg")
            np.savetxt(moved, labels[src], fmt="%d")
            if stem == stems[-1]:
                score = "–"
            else:
                import json
                r = json.loads(fl.skelseg("eval", fl.data("meshes", meshes[-1]), moved, os.path.join(finest, "labels.seg"), "--json"))
                ri = r["mean"]["one_minus_rand_index"]
                score = f"{ri:.3f}"
                bars.append((f"{stem}\nvs {stems[-1]}", ri))
            lines.append(f"| {fam} | {stem} | {rows[stem]['faces']} | {rows[stem]['parts']} | {score} | "
                         f"{float(rows[stem]['seconds']):.2f} |")
    with open(os.path.join(fl.OUT, "resolution_independence.md"), "w") as f:
        f.write("# Resolution independence (96³, defaults)\n\nLabels of each level transferred to the finest level "
                "by nearest face centroid (after centring, scaling and, where it fits clearly better, an axis rotation: the files of one model "
                "need not share a frame); 1 − RI against the finest level's own segmentation (0: the same parts).\n\n")
        f.write("\n".join(lines) + "\n")
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.bar(range(len(bars)), [b[1] for b in bars], color="tab:blue")
    ax.set_xticks(range(len(bars)), [b[0] for b in bars], fontsize=7)
    ax.set_ylabel("1 − Rand Index between levels")
    ax.set_title("Segmentations at different levels of detail, compared on the finest mesh", fontsize=9)
    fig.tight_layout()
    bar_png = os.path.join(fl.WORK, "res_bars.png")
    fig.savefig(bar_png, dpi=100)
    plt.close(fig)
    # armadillo_1k's file faces -z, the other two +z: each seen from the front.
    front = {"armadillo_1k.off": (0, 0, -1)}
    panels = [fl.segmentation_panel(os.path.join(out, "runs", os.path.splitext(m)[0]),
                                    os.path.join(fl.WORK, f"res_{os.path.splitext(m)[0]}.png"), view=front.get(m, (0, 0, 1)))
              for m in FAMILIES["armadillo"]]
    titles = [f"{os.path.splitext(m)[0]}: {rows[os.path.splitext(m)[0]]['parts']} parts" for m in FAMILIES["armadillo"]]
    fl.montage(panels + [bar_png], titles + ["1 − RI between levels"], os.path.join(fl.OUT, "resolution_independence.png"),
               cols=4)


if __name__ == "__main__":
    main()
