#!/usr/bin/python3
"""Fig. 3 of the short-cut-rule paper: the three kinds of AreaCS(p) / G(p) profiles, from real
sweeps of built-in shapes — a salient concavity (the duo-spheres' join), a thin part joining a
thick part (a star arm entering the body), and a thick part joining a thin one (a dumbbell end
sphere narrowing into the bar)."""
import os

import figlib as fl

CASES = [
    ("duo-spheres", "trough", "(a) salient concavity: duo-spheres join"),
    ("star", "peak", "(b) thin joins thick: star arm into the body"),
    ("dumbbell", "trough", "(c) thick joins thin: dumbbell sphere into the bar"),
]


def main():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out = fl.run_experiment("fig3", [{"shape": s} for s, _, _ in CASES], {})
    fig, axes = plt.subplots(2, 3, figsize=(11, 5.5), sharex="col")
    for col, (shape, kind, title) in enumerate(CASES):
        rows = fl.read_csv(os.path.join(out, "runs", f"shape-{shape}", "profiles.csv"))
        # The first swept branch whose profile has a kept candidate of this kind.
        profiles = {}
        for r in rows:
            if r["level"] == "0":  # the whole shape, not its parts' refinements
                profiles.setdefault(r["profile"], []).append(r)
        prof = next((p for p in profiles.values() if any(r["candidate"] == kind and r["kept"] == "1" for r in p)),
                    next(iter(profiles.values())))
        x = [float(r["sample"]) for r in prof]
        area = [float(r["area"]) for r in prof]
        g = [float(r["g"]) for r in prof]
        swept = [r["swept"] == "1" for r in prof]
        axes[0, col].plot(x, area, color="0.2")
        axes[0, col].set_title(title, fontsize=9)
        axes[0, col].set_ylabel("AreaCS (voxels²)" if col == 0 else "")
        axes[1, col].plot(x, g, color="0.2")
        axes[1, col].scatter([a for a, s in zip(x, swept) if not s], [b for b, s in zip(g, swept) if not s], s=5, color="0.7",
                             label="not swept")
        cfg = fl.run_config(os.path.join(out, "runs", f"shape-{shape}"))
        axes[1, col].axhline(cfg["sweep.trough"], color="tab:blue", ls="--", lw=0.7)
        axes[1, col].axhline(cfg["sweep.peak"], color="tab:red", ls="--", lw=0.7)
        for r in prof:
            if r["candidate"]:
                for ax, y in ((axes[0, col], float(r["area"])), (axes[1, col], float(r["g"]))):
                    ax.scatter([float(r["sample"])], [y], s=35, zorder=3,
                               color="tab:green" if r["kept"] == "1" else "tab:orange")
        axes[1, col].set_xlabel("sample along the branch (voxels)")
        axes[1, col].set_ylabel("G(p)" if col == 0 else "")
    axes[1, 0].legend(fontsize=7)
    fig.suptitle("Sweeping profiles (green: kept cutting point, orange: excluded; dashed: sweep.trough and sweep.peak)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(fl.OUT, "fig3_profiles.png"), dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    main()
