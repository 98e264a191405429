#!/usr/bin/python3
"""Fig. 4 of the short-cut-rule paper: the L-shaped object — the object, its G(p) profile with
the candidate cutting points, the result without the exclusion rule, and the final result."""
import os

import figlib as fl


def main():
    fl.ensure_display()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    final = fl.run_experiment("fig4", [{"shape": "L"}], {})
    noexcl = fl.run_experiment("fig4_noexclusion", [{"shape": "L"}], {"sweep.exclusion": False})
    run = os.path.join(final, "runs", "shape-L")
    V, F, C = fl.read_ply(os.path.join(run, "segmented.ply"))
    panels = []

    s = fl.Scene()
    s.mesh(V, F, None, colour=(0.75, 0.78, 0.85), opacity=0.35)
    sv, sl = fl.read_obj_lines(os.path.join(run, "skeleton", "skeleton.obj"))
    s.lines(sv, sl, colour=(0.1, 0.1, 0.1), radius=0.015)
    panels.append(os.path.join(fl.WORK, "fig4_a.png"))
    view = dict(view=(0.4, 0.3, 1.0))
    fl.render(s, panels[-1], **view)

    # The profile of the swept branch with its candidates.
    rows = fl.read_csv(os.path.join(run, "profiles.csv"))
    prof = [r for r in rows if r["profile"] == "0" and r["level"] == "0"]
    g = [float(r["g"]) for r in prof]
    swept = [r["swept"] == "1" for r in prof]
    fig, ax = plt.subplots(figsize=(3.2, 3.2))
    xs = list(range(len(g)))
    ax.plot(xs, g, color="0.3", lw=1)
    ax.scatter([x for x, w in zip(xs, swept) if not w], [v for v, w in zip(g, swept) if not w], s=6, color="0.7",
               label="not swept (exclusion spheres)")
    cfg = fl.run_config(run)
    ax.axhline(cfg["sweep.trough"], color="tab:blue", lw=0.7, ls="--", label=f"trough {cfg['sweep.trough']}")
    ax.axhline(cfg["sweep.peak"], color="tab:red", lw=0.7, ls="--", label=f"peak {cfg['sweep.peak']}")
    for r, x in zip(prof, xs):
        if r["candidate"]:
            kept = r["kept"] == "1"
            ax.scatter([x], [float(r["g"])], s=40, color="tab:green" if kept else "tab:orange", zorder=3,
                       label=f"{r['candidate']} ({'kept' if kept else 'excluded'})")
    ax.set_xlabel("sample along the branch (voxels)")
    ax.set_ylabel("G(p)")
    ax.legend(fontsize=6, loc="upper left")
    fig.tight_layout()
    panels.append(os.path.join(fl.WORK, "fig4_b.png"))
    fig.savefig(panels[-1], dpi=100)
    plt.close(fig)

    for out, name in ((noexcl, "c"), (final, "d")):
        r = os.path.join(out, "runs", "shape-L")
        V, F, C = fl.read_ply(os.path.join(r, "segmented.ply"))
        s = fl.Scene()
        s.mesh(V, F, C)
        bv, bl = fl.read_obj_lines(os.path.join(r, "boundaries.obj"))
        s.lines(bv, bl, colour=(0.8, 0, 0), radius=0.02, closed=True)
        panels.append(os.path.join(fl.WORK, f"fig4_{name}.png"))
        fl.render(s, panels[-1], **view)
    parts = [fl.read_csv(os.path.join(o, "summary.csv"))[0]["parts"] for o in (noexcl, final)]
    fl.montage(panels, ["(a) the L-shape and its skeleton", "(b) G(p) along the branch",
                        f"(c) without the exclusion rule: {parts[0]} parts", f"(d) final: {parts[1]} parts"],
               os.path.join(fl.OUT, "fig4_lshape.png"))


if __name__ == "__main__":
    main()
