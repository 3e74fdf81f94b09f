#!/usr/bin/python3
"""A layerlab-style study with strata's Python module: a coated diffuse
material (a dielectric coat over a thin clear slab over a diffuse base)
swept over the coat's roughness.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/roughness_sweep.py -o out/

Writes out/roughness_sweep.png (left: in-plane slices of f |cos theta_o| at
30 degrees incidence, one line per roughness; right: the directional albedo
R against the angle of incidence) and out/roughness_sweep.csv (the albedo
table). STRATA_TUTORIAL_QUICK=1 uses fewer samples (CI runs it so).
"""
import argparse
import os
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import strata  # noqa: E402

ROUGHNESS = [0.02, 0.1, 0.2, 0.35, 0.5]


def coated_diffuse(alpha):
    """The material as a dict, the JSON of docs/material-format.md."""
    return {
        "name": f"coated diffuse, alpha {alpha}",
        "layers": [
            {"type": "dielectric", "roughness": alpha},
            {"type": "medium", "ior": 1.5, "thickness": 0.05, "sigma_t": 0.0, "albedo": 1.0},
            {"type": "diffuse", "reflectance": [0.6, 0.25, 0.1]},
        ],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-o", "--output", default=".", help="output folder")
    a = ap.parse_args()
    quick = os.environ.get("STRATA_TUTORIAL_QUICK") == "1"
    slice_samples = 1 << 9 if quick else 1 << 14
    albedo_samples = 1 << 11 if quick else 1 << 16
    out = pathlib.Path(a.output)
    out.mkdir(parents=True, exist_ok=True)

    theta = np.linspace(0, 85, 18)
    wi = strata.direction(theta, 0.0)
    fig, (ax_slice, ax_albedo) = plt.subplots(1, 2, figsize=(10, 3.8))
    rows = []
    for alpha in ROUGHNESS:
        m = strata.load_material(coated_diffuse(alpha))
        # One slice per roughness: the reflection half only (it is opaque).
        s = strata.slice(m, 30.0, step=1.0, samples=slice_samples, method="uni")
        refl = ~s["transmission"]
        ax_slice.semilogy(s["theta_o"][refl], s["value"][refl].mean(axis=1), lw=1.2, label=f"alpha {alpha}")
        # Directional albedo from each angle of incidence, with its error bars.
        R = strata.albedo(m, wi, samples=albedo_samples, seed=7)
        ax_albedo.errorbar(theta, R.R.mean(axis=1), yerr=2 * R.R_stderr.mean(axis=1), lw=1.2, capsize=2,
                           label=f"alpha {alpha}")
        rows += [(alpha, t, *r, *e) for t, r, e in zip(theta, R.R, R.R_stderr)]
    ax_slice.set(title="f |cos theta_o|, theta_i = 30 deg (mean of RGB)", xlabel="signed theta_o (deg)",
                 xlim=(-90, 90))
    ax_albedo.set(title="directional albedo R (band: 2 s.e.)", xlabel="theta_i (deg)", ylim=(0, None))
    for ax in (ax_slice, ax_albedo):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "roughness_sweep.png", dpi=90)
    with open(out / "roughness_sweep.csv", "w") as f:
        f.write("roughness,theta_i,R_r,R_g,R_b,R_r_stderr,R_g_stderr,R_b_stderr\n")
        for r in rows:
            f.write(",".join(f"{x:.6g}" for x in r) + "\n")
    print(f"wrote {out / 'roughness_sweep.png'} and {out / 'roughness_sweep.csv'}")


if __name__ == "__main__":
    main()
