#!/usr/bin/python3
"""Duo-spheres paper: Table 2 (from the duo-spheres study, rendered as an image) and Fig. 5 (the
segmentation of the duo-spheres object by each of the six edge weights, wireframe and facets,
between one vertex on each sphere's far pole)."""
import os

import figlib as fl

WEIGHTS = ["M", "RM", "KL", "RKL", "LT", "RLT"]


def table2():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out = os.path.join(fl.WORK, "duo_spheres_study")
    fl.skelseg("duo-spheres-study", "--config", os.path.join(fl.ROOT, "experiments", "duo_spheres", "study.toml"), "-o", out)
    rows = fl.read_csv(os.path.join(out, "table2.csv"))
    variants = list(dict.fromkeys(r["variant"] for r in rows))
    cell = {(r["variant"], r["weight"]): r for r in rows}
    text = [[f"{cell[(v, w)]['mark']} ({cell[(v, w)]['paper_mark']})  {float(cell[(v, w)]['random_success_rate']):.2f}"
             for w in WEIGHTS] for v in variants]
    fig, ax = plt.subplots(figsize=(9, 0.45 * len(variants) + 1.2))
    ax.axis("off")
    t = ax.table(cellText=text, rowLabels=variants, colLabels=WEIGHTS, loc="center", cellLoc="center")
    t.auto_set_font_size(False)
    t.set_fontsize(8)
    t.scale(1, 1.4)
    ax.set_title("Table 2, measured: our mark (the paper's mark) and the success rate over 20 random seed pairs\n"
                 "✓ both spheres recovered (IoU ≥ 0.9) from the salient pair, × not", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(fl.OUT, "duo_table2.png"), dpi=110)
    plt.close(fig)


def fig5():
    mesh = os.path.join(fl.WORK, "duo_spheres.ply")
    fl.skelseg("shape", "duo-spheres", "-o", mesh)
    panels, titles = [], []
    for w in WEIGHTS:
        out = os.path.join(fl.WORK, f"duo_cut_{w}")
        # The far poles: the duo-spheres shape lies along x (first sphere at the origin).
        fl.skelseg("cut", mesh, "--source=-2,0,0", "--sink=3,0,0", "--weight", w, "-o", out)
        V, F, C = fl.read_ply(os.path.join(out, "segmented.ply"))
        s = fl.Scene()
        s.mesh(V, F, C, wireframe=True)
        panels.append(os.path.join(fl.WORK, f"fig5_{w}.png"))
        fl.render(s, panels[-1], size=(800, 800), view=(0.2, 0.5, 1.0))
        import json
        with open(os.path.join(out, "report.json")) as f:
            r = json.load(f)
        titles.append(f"{w}: sides of {r['sides'][0]['faces']} and {r['sides'][1]['faces']} faces")
    fl.montage(panels, titles, os.path.join(fl.OUT, "duo_fig5.png"), cols=3)


def main():
    fl.ensure_display()
    table2()
    fig5()


if __name__ == "__main__":
    main()
