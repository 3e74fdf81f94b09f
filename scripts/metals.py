#!/usr/bin/python3
"""Integrate measured metal spectra to the RGB eta, k of strata's named metals.

Run with Debian's python3 and numpy from the repository root:

    /usr/bin/python3 scripts/metals.py

It reads scripts/metals_data/*.nk (measured n + i k, each file names its
publication) and scripts/metals_data/cie1931_2deg_d65.txt (CIE 1931 2-degree
colour matching functions and illuminant D65), and writes

    src/metals_table.inc             the table the material loader compiles in
    tests/data/metals_reflectance.txt  the integrated RGB reflectance, for the test

Method (docs/material-format.md, "Named metals"):
1. n(lambda), k(lambda) are interpolated linearly in wavelength onto the 5 nm
   grid of the CIE tables, 380-780 nm (every data set covers 310-820 nm).
2. The spectral normal-incidence reflectance against air (n = 1) is
   R(lambda) = ((n-1)^2 + k^2) / ((n+1)^2 + k^2).
3. A spectrum S(lambda) becomes linear Rec.709 RGB as a reflectance under D65:
   XYZ = sum S * D65 * {xbar, ybar, zbar} / sum D65 * ybar, then the Rec.709
   XYZ -> RGB matrix built from the Rec.709 primaries and the white point of
   these very tables, so that S = 1 gives RGB = (1, 1, 1) exactly.
4. The RGB reflectance R_c of each channel is that of R(lambda); k_c is k(lambda)
   integrated the same way (step 3, applied to k as if it were a spectrum);
   n_c is then solved so that the normal-incidence reflectance of (n_c, k_c) is
   exactly R_c: n^2 - 2 (1+R)/(1-R) n + (1 + k^2) = 0, the root nearer the
   integrated n (metals: the small one). A channel whose integrated
   reflectance leaves the spectrum's own range (gold's red: 1.04, out of the
   Rec.709 gamut) is first clamped to [min R(lambda), max R(lambda)]. Why: averaging n and k separately does
   not preserve the reflectance (R is non-linear in n, k), and the reflectance at
   normal incidence is what an artist sees most; k, the larger term for a metal,
   is kept so that the curve's shape toward grazing stays that of the data.
"""

import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "scripts", "metals_data")

# Order of the table (and of the error message listing the names).
METALS = ["aluminium", "brass", "chromium", "copper", "gold", "iron", "nickel", "platinum", "silver", "titanium"]

# Rec.709 / sRGB primaries (ITU-R BT.709-6), chromaticities x, y.
PRIMARIES = np.array([[0.64, 0.33], [0.30, 0.60], [0.15, 0.06]])


def read_table(path):
    rows, header = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                header.append(line[1:].strip())
            elif line.strip():
                rows.append([float(x) for x in line.split()])
    return np.array(rows), header


def rgb_operator():
    """(lambda grid, 3 x N weights): RGB = W @ S for a spectrum S sampled on the grid."""
    cie, _ = read_table(os.path.join(DATA, "cie1931_2deg_d65.txt"))
    sel = (cie[:, 0] >= 380) & (cie[:, 0] <= 780)
    lam, xyz, d65 = cie[sel, 0], cie[sel, 1:4].T, cie[sel, 4]
    to_xyz = xyz * d65 / np.sum(xyz[1] * d65)  # 3 x N: XYZ of a reflectance, white Y = 1
    white = to_xyz.sum(axis=1)
    # RGB -> XYZ: columns are the primaries' XYZ scaled so that RGB (1,1,1) is the white.
    prim = np.array([[x / y, 1.0, (1 - x - y) / y] for x, y in PRIMARIES]).T
    scale = np.linalg.solve(prim, white)
    m = prim * scale
    return lam, np.linalg.solve(m, to_xyz)


def reflectance(n, k):
    return ((n - 1) ** 2 + k**2) / ((n + 1) ** 2 + k**2)


def solve_n(r, k, n_hint):
    """The n whose normal-incidence reflectance with this k is r (the root nearer n_hint)."""
    b = (1 + r) / (1 - r)
    disc = b * b - (1 + k * k)
    if disc < 0:
        sys.exit(f"no n gives reflectance {r} with k = {k}")
    roots = [b - np.sqrt(disc), b + np.sqrt(disc)]
    return min(roots, key=lambda x: abs(x - n_hint))


def main():
    lam, w = rgb_operator()
    assert np.allclose(w @ np.ones_like(lam), 1.0, atol=1e-12)
    table, refl = [], []
    for name in METALS:
        nk, header = read_table(os.path.join(DATA, name + ".nk"))
        if nk[0, 0] > lam[0] or nk[-1, 0] < lam[-1]:
            sys.exit(f"{name}: data do not cover {lam[0]}-{lam[-1]} nm")
        n = np.interp(lam, nk[:, 0], nk[:, 1])
        k = np.interp(lam, nk[:, 0], nk[:, 2])
        r_spectral = reflectance(n, k)
        r_integrated = w @ r_spectral
        # Out of gamut: a channel of a saturated spectrum can leave [0, 1] (the
        # Rec.709 matching functions have negative lobes; gold's red is 1.04).
        # No physical eta, k reaches R >= 1, and no colour of a reflectance
        # should be brighter than its brightest wavelength: clamp each channel
        # to the spectrum's own range [min R(lambda), max R(lambda)].
        r_rgb = np.clip(r_integrated, r_spectral.min(), r_spectral.max())
        n_rgb, k_rgb = w @ n, w @ k
        eta = np.array([solve_n(r_rgb[c], k_rgb[c], n_rgb[c]) for c in range(3)])
        assert np.allclose(reflectance(eta, k_rgb), r_rgb, rtol=0, atol=1e-12)
        source = next(h for h in header if h.startswith("Source:"))[len("Source: "):]
        table.append((name, eta, k_rgb, source))
        refl.append((name, r_rgb, r_integrated))

    with open(os.path.join(ROOT, "src", "metals_table.inc"), "w") as f:
        f.write("// Generated by scripts/metals.py from scripts/metals_data/ -- do not edit; rerun the script.\n")
        f.write("// RGB (linear Rec.709, D65, CIE 1931 2-degree) absolute eta and k of measured metals:\n")
        f.write("// k integrated per channel, eta fitted so that the normal-incidence reflectance equals\n")
        f.write("// the integrated RGB reflectance of the spectral data (docs/material-format.md).\n")
        f.write("// {name, {eta r, g, b}, {k r, g, b}},  // source\n")
        for name, eta, k, source in table:
            f.write(f'{{"{name}", {{{eta[0]:.9g}, {eta[1]:.9g}, {eta[2]:.9g}}}, '
                    f"{{{k[0]:.9g}, {k[1]:.9g}, {k[2]:.9g}}}}},\n")
            f.write(f"    // {source}\n")

    with open(os.path.join(ROOT, "tests", "data", "metals_reflectance.txt"), "w") as f:
        f.write("# Generated by scripts/metals.py: each metal's normal-incidence reflectance against air,\n")
        f.write("# computed spectrally from its measured n, k and integrated to linear Rec.709 RGB under D65.\n")
        f.write("# A channel outside the spectrum's own range [min R(lambda), max R(lambda)] (out of the\n")
        f.write("# Rec.709 gamut) is clamped to it; the unclamped value follows as a comment.\n")
        f.write("# name R G B\n")
        for name, r, raw in refl:
            note = "" if np.array_equal(r, raw) else f"  # unclamped {raw[0]:.6f} {raw[1]:.6f} {raw[2]:.6f}"
            f.write(f"{name} {r[0]:.9f} {r[1]:.9f} {r[2]:.9f}{note}\n")
    for (name, eta, k, _), (_, r, raw) in zip(table, refl):
        print(f"{name:10s} R = {r.round(4)} (integrated {raw.round(4)})  eta = {eta.round(4)}  k = {k.round(4)}")


if __name__ == "__main__":
    main()
