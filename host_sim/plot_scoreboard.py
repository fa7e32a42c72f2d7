#!/usr/bin/env python3
"""Step responses of every scoreboard controller: x, y, z against time (rov-scoreboard calls this)."""
import csv
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(traces: str, png: str) -> None:
    runs = OrderedDict()
    with open(traces, newline="") as f:
        for row in csv.DictReader(f):
            r = runs.setdefault(row["controller"], {"t": [], "x": [], "y": [], "z": []})
            for k in ("t", "x", "y", "z"):
                r[k].append(float(row[k]))
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    for ax, key, target in zip(axes, ("x", "y", "z"), (1.0, 2.0, 1.0)):
        for name, r in runs.items():
            style = "-" if "tuned" in name else "--"
            ax.plot(r["t"], r[key], style, label=name, linewidth=1.2)
        ax.axhline(target, color="k", linewidth=0.6)
        ax.set_ylabel(f"{key} (m)")
        ax.grid(True, alpha=0.3)
    axes[0].set_title("Step [1, 2, 1, 0, 0, 0]: every controller (plant truth)")
    axes[-1].set_xlabel("t (s)")
    axes[0].legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(png, dpi=90)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
