#!/usr/bin/python3
"""Plots of one rov-sim run, like the report's figures: positions, orientations, thruster commands.
Usage: plot_run.py DIR   (reads DIR/log.csv, writes DIR/positions.png, orientations.png, thrusters.png)"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(d):
    with open(f"{d}/log.csv") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print(f"plot_run.py: {d}/log.csv has no rows", file=sys.stderr)
        return 1
    t = [float(r["t"]) for r in rows]

    def col(name):
        return [float(r[name]) for r in rows]

    for fname, names, unit in (("positions", ("x", "y", "z"), "m"), ("orientations", ("phi", "theta", "psi"), "rad")):
        fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
        for ax, n in zip(axes, names):
            ax.plot(t, col(n), label=n)
            ax.plot(t, col(n + "_d"), "--", label=n + " desired")
            ax.set_ylabel(f"{n} ({unit})")
            ax.grid(True)
            ax.legend(loc="best")
        axes[-1].set_xlabel("t (s)")
        fig.suptitle(f"{d}: {fname}")
        fig.tight_layout()
        fig.savefig(f"{d}/{fname}.png", dpi=90)
        plt.close(fig)
    fig, axes = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for i in range(1, 5):
        axes[0].plot(t, col(f"u_{i}"), label=f"u_{i}")
    for i in range(5, 9):
        axes[1].plot(t, col(f"u_{i}"), label=f"u_{i}")
    for ax, title in zip(axes, ("horizontal thrusters 1-4", "vertical thrusters 5-8")):
        ax.set_ylabel("command (-1..1)")
        ax.set_title(title)
        ax.grid(True)
        ax.legend(loc="best", ncol=4)
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(f"{d}/thrusters.png", dpi=90)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
