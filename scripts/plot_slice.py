#!/usr/bin/python3
"""Plot one or more `strata slice` CSV files: f |cos theta_o| against the
signed outgoing angle, reflection and transmission halves side by side, one
line per (file, method) with a +-2 standard error band.

    scripts/plot_slice.py a.csv [b.csv ...] -o plot.png [--log] [--title T]

The drawing functions are also the Python module's strata.plot_slice (the
build copies this file into the package as strata/_plot_slice.py).
"""
import argparse
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    """{(method, side): (theta_o, value, stderr)} from a slice CSV."""
    series = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            key = (row["method"], row["side"])
            s = series.setdefault(key, ([], [], []))
            s[0].append(float(row["theta_o"]))
            s[1].append(float(row["value"]))
            s[2].append(float(row["stderr"]))
    return series


def new_figure():
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4), sharey=True)
    return fig, axes


def draw(axes, series, label_prefix=None):
    """One line per (method, side) of `series` with its +-2 s.e. band."""
    for (method, side), (t, v, e) in sorted(series.items()):
        ax = axes[0 if side == "R" else 1]
        label = f"{label_prefix} {method}" if label_prefix else method
        line, = ax.plot(t, v, lw=1.2, label=label)
        lo = [x - 2 * s for x, s in zip(v, e)]
        hi = [x + 2 * s for x, s in zip(v, e)]
        ax.fill_between(t, lo, hi, color=line.get_color(), alpha=0.25, lw=0)


def mark_delta(axes, reflection, transmission, at_reflection, at_transmission):
    """The delta lobes a slice cannot show: a dashed line where each points,
    labelled with the share of the light it carries (0..1)."""
    for ax, energy, at in ((axes[0], reflection, at_reflection), (axes[1], transmission, at_transmission)):
        if energy > 0 and at == at:  # at is NaN when nothing passes
            ax.axvline(at, color="0.35", ls="--", lw=1)
            ax.annotate(f"specular {100 * energy:.1f}%\n(delta lobe, not shown)", xy=(at, 0.97),
                        xycoords=("data", "axes fraction"), ha="center", va="top", fontsize=7, color="0.25",
                        bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="0.7", lw=0.5))


def finish(fig, axes, log=False, title=None):
    for ax, name in zip(axes, ["reflection", "transmission"]):
        ax.set_title(name, fontsize=10)
        ax.set_xlabel("signed theta_o (deg); + = away from wi")
        ax.set_xlim(-90, 90)
        ax.grid(alpha=0.3)
        if log:
            ax.set_yscale("log")
    axes[0].set_ylabel("f |cos theta_o|  (band: +-2 s.e.)")
    axes[0].legend(fontsize=8)
    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout()


def save(fig, output):
    """Write atomically: a reader never sees half a PNG."""
    tmp = output + ".tmp.png"
    fig.savefig(tmp, dpi=90)
    os.replace(tmp, output)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", nargs="+")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--log", action="store_true", help="logarithmic value axis")
    ap.add_argument("--title", default=None)
    ap.add_argument("--delta", nargs=4, type=float, metavar=("R", "T", "THETA_R", "THETA_T"),
                    help="mark the delta lobes: their energies (0..1) and signed angles (NaN: none)")
    a = ap.parse_args()
    fig, axes = new_figure()
    for path in a.csv:
        draw(axes, read(path), os.path.splitext(os.path.basename(path))[0] if len(a.csv) > 1 else None)
    if a.delta:
        mark_delta(axes, *a.delta)
    finish(fig, axes, a.log, a.title)
    save(fig, a.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
