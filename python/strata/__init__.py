"""strata: layered BSDFs by position-free Monte Carlo (Guo, Hasan, Zhao 2018).

Conventions (docs/conventions.md, docs/python.md):

* Directions are unit vectors in the material's local frame, +z up out of
  the top of the stack, both pointing *away* from the surface: ``wi`` toward
  the light, ``wo`` toward the viewer. Arrays of directions have shape
  (N, 3); a single direction of shape (3,) is accepted too, and the results
  then drop their leading axis. Two direction arguments broadcast against
  each other (one row against N).
* ``f`` is the BSDF per steradian, without the cosine, delta (specular)
  lobes excluded; radiance transport. Spectra are RGB, shape (..., 3).
* Angles are in degrees: theta from +z (over 90 is below the surface), phi
  the azimuth from +x toward +y. ``direction(theta, phi)`` and
  ``angles(w)`` convert.
* Randomness: every call takes a ``seed``; row i of a call uses the seed
  ``row_seed(seed, i)``, the rule of the CLI's ``--stdin`` batch mode, so a
  result depends on the seed and the row only, not on the thread count, and
  equals the CLI's answer for the same line bit for bit.
* Every call releases the GIL and runs on all cores (oneTBB).

Errors: a bad material raises ``MaterialError`` (a ``ValueError``) naming the
JSON key path; a bad array shape or argument raises ``ValueError``.
"""

import json as _json
import os as _os
from typing import NamedTuple

import numpy as _np

from . import _strata
from ._strata import Material, MaterialError

__all__ = [
    "Material", "MaterialError", "load_material", "eval", "albedo", "sample", "pdf",
    "delta_probability", "lobe", "slice", "direction", "angles", "row_seed", "plot_slice",
]
__version__ = "0.1.0"


def row_seed(seed, i):
    """The seed of row ``i`` of a call made with ``seed`` (the CLI's batch rule)."""
    return _strata.row_seed(int(seed), int(i))


def _material_to_dict(self):
    """The material as the dict of its JSON file (docs/material-format.md)."""
    return _json.loads(self.to_json())


def _material_repr(self):
    name = f" {self.name!r}" if self.name else ""
    return f"<strata.Material{name}: {self.num_interfaces} interfaces{', transmissive' if self.transmissive else ''}>"


Material.to_dict = _material_to_dict
Material.__repr__ = _material_repr


def load_material(x):
    """A material from a JSON file path, a JSON string or a dict.

    A string is read as JSON when it starts with ``{`` (after blanks), as a
    path otherwise; ``os.PathLike`` values are paths. Raises MaterialError
    (a ValueError) naming the key path of a bad parameter, or the file.
    """
    if isinstance(x, Material):
        return x
    if isinstance(x, dict):
        try:
            text = _json.dumps(x, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise MaterialError(f"<dict>: not representable as JSON: {e}") from None
        return _strata.load_text(text, "<dict>")
    if isinstance(x, _os.PathLike):
        return _strata.load_file(_os.fspath(x))
    if isinstance(x, str):
        if x.lstrip().startswith("{"):
            return _strata.load_text(x, "<string>")
        return _strata.load_file(x)
    raise TypeError(f"load_material: expected a path, a JSON string or a dict, got {type(x).__name__}")


def _dirs(*arrays):
    """(N, 3) float64 arrays, broadcast against each other, and whether the
    caller gave single (3,) directions only."""
    out = []
    single = True
    for a in arrays:
        a = _np.asarray(a, dtype=_np.float64)
        if a.ndim == 1:
            a = a[None, :]
        else:
            single = False
        out.append(a)
    if len(out) == 2 and out[0].ndim == 2 and out[1].ndim == 2 and out[0].shape[0] != out[1].shape[0]:
        n0, n1 = out[0].shape[0], out[1].shape[0]
        if n0 == 1:
            out[0] = _np.broadcast_to(out[0], (n1,) + out[0].shape[1:])
        elif n1 == 1:
            out[1] = _np.broadcast_to(out[1], (n0,) + out[1].shape[1:])
    return [_np.ascontiguousarray(a) for a in out], single


def _material(m):
    return m if isinstance(m, Material) else load_material(m)


class EvalResult(NamedTuple):
    value: _np.ndarray   #: f(wi, wo), shape (N, 3)
    stderr: _np.ndarray  #: its standard error, shape (N, 3)
    method: str          #: the estimator used ("uni" or "bdpt"; auto's choice)


def eval(material, wi, wo, samples=1 << 16, method="auto", seed=1):
    """Estimate f(wi, wo) for each row: ``(value[N, 3], stderr[N, 3], method)``.

    ``samples`` walks per row; ``method`` is "auto" (the more efficient
    estimator for this material, chosen once per material), "uni", "bdpt" or
    "bdpt-naive". Row i equals ``strata eval --stdin --batch-samples SAMPLES
    --seed SEED`` on line i, bit for bit.
    """
    m = _material(material)
    (wi, wo), single = _dirs(wi, wo)
    value, err, used = _strata.eval(m, wi, wo, int(samples), str(method), int(seed))
    if single:
        value, err = value[0], err[0]
    return EvalResult(value, err, used)


class AlbedoResult(NamedTuple):
    R: _np.ndarray         #: reflected fraction, shape (N, 3)
    T: _np.ndarray         #: transmitted fraction, shape (N, 3)
    R_stderr: _np.ndarray
    T_stderr: _np.ndarray
    R_delta: _np.ndarray   #: the part of R in delta (specular) lobes, which f leaves out
    T_delta: _np.ndarray   #: the part of T in delta lobes


def albedo(material, w, samples=1 << 18, seed=1):
    """Fractions of light arriving from ``w`` (pointing toward the light,
    away from the surface; below the surface for light from below) that are
    reflected (R, back to w's side) and transmitted (T), delta parts
    included, with standard errors. By reciprocity R is also the directional
    albedo seen from a viewer at w. Row i equals ``strata albedo`` at w's
    angles with ``--seed row_seed(seed, i)``.
    """
    m = _material(material)
    (w,), single = _dirs(w)
    d = _strata.albedo(m, w, int(samples), int(seed))
    if single:
        d = {k: v[0] for k, v in d.items()}
    return AlbedoResult(d["R"], d["T"], d["R_stderr"], d["T_stderr"], d["R_delta"], d["T_delta"])


class SampleResult(NamedTuple):
    wi: _np.ndarray      #: sampled directions toward the light, (N, 3); 0 where absorbed
    weight: _np.ndarray  #: f |cos wi| / pdf, unbiased, (N, 3); 0 where absorbed
    pdf: _np.ndarray     #: the deterministic model density pdf(wo, wi), (N,); 0 for delta samples
    delta: _np.ndarray   #: bool (N,): the walk was specular throughout
    valid: _np.ndarray   #: bool (N,): False where the walk was absorbed


def sample(material, wo, seed=1):
    """BSDF sampling: one walk per row of ``wo``, each giving wi, weight
    (f |cos wi| / pdf), pdf and delta. Absorbed walks have valid False and
    weight 0; estimators divide by N, not by the valid count. With every row
    the same wo, the valid rows equal ``strata sample --count N --seed SEED``.
    """
    m = _material(material)
    (wo,), single = _dirs(wo)
    d = _strata.sample(m, wo, int(seed))
    if single:
        d = {k: v[0] for k, v in d.items()}
    return SampleResult(d["wi"], d["weight"], d["pdf"], d["delta"], d["valid"])


def pdf(material, wo, wi):
    """The deterministic sampling density pdf(wo, wi) per steradian, (N,),
    for MIS: it integrates to 1 - delta_probability(wo). Note the order: wo
    first, as in pbrt's PDF(wo, wi)."""
    m = _material(material)
    (wo, wi), single = _dirs(wo, wi)
    p = _strata.pdf(m, wo, wi)
    return p[0] if single else p


def delta_probability(material, wo):
    """Share of sample() walks from wo that are delta (fully specular), (N,)."""
    m = _material(material)
    (wo,), single = _dirs(wo)
    p = _strata.delta_probability(m, wo)
    return p[0] if single else p


def lobe(material, wi, resolution=128, spp=64, method="auto", seed=1):
    """f(wi, wo) |cos theta_o| over the outgoing sphere, as ``strata lobe``
    computes it: Lambert equal-area disks of ``resolution`` pixels, index 0
    the +z hemisphere and 1 the -z one (seen from above). Returns a dict:
    value and stderr (2, res, res) channel means (NaN outside the disks), rgb
    (2, res, res, 3), max, method, and delta_reflection / delta_transmission:
    the energy in the delta lobes the disks leave out (RGB lists)."""
    m = _material(material)
    (wi,), _ = _dirs(wi)
    return _strata.lobe(m, wi, int(resolution), int(spp), str(method), int(seed))


def slice(material, theta_i, plane=0.0, step=2.0, samples=1 << 14, method="auto", seed=1):
    """f |cos theta_o| along the plane of incidence, as ``strata slice``
    computes it (the same seeds, so the same values). ``theta_i`` is wi's
    polar angle in degrees, ``plane`` its azimuth; ``method`` one name or a
    list. Returns a dict of arrays over the points: method (list of names),
    transmission (bool), theta_o (signed degrees; positive away from wi),
    value and stderr (N, 3); and the delta lobes the slice cannot show:
    delta_reflection, delta_transmission (their energy, RGB) and delta_theta
    (their signed angles; NaN where nothing is transmitted)."""
    m = _material(material)
    methods = [method] if isinstance(method, str) else list(method)
    return _strata.slice(m, float(theta_i), float(plane), float(step), int(samples), methods, int(seed))


def direction(theta, phi=0.0):
    """Unit direction(s) from polar angle theta and azimuth phi in degrees:
    (sin t cos p, sin t sin p, cos t), shape (3,) or (N, 3)."""
    t = _np.asarray(theta, dtype=_np.float64)
    p = _np.broadcast_to(_np.asarray(phi, dtype=_np.float64), t.shape)
    out = _strata.directions_from_degrees(_np.ascontiguousarray(t.reshape(-1)), _np.ascontiguousarray(p.reshape(-1)))
    return out.reshape(t.shape + (3,))


def angles(w):
    """(theta, phi) in degrees of direction(s) w (any length); phi in (-180, 180]."""
    w = _np.asarray(w, dtype=_np.float64)
    n = _np.linalg.norm(w, axis=-1)
    theta = _np.degrees(_np.arccos(_np.clip(w[..., 2] / n, -1.0, 1.0)))
    phi = _np.degrees(_np.arctan2(w[..., 1], w[..., 0]))
    return theta, phi


def plot_slice(data, output=None, log=False, title=None, label=None, axes=None):
    """Draw a slice() result as ``strata slice --plot`` does (reflection and
    transmission halves, a +-2 standard error band, the delta lobes marked
    with their energy). Draws into ``axes`` (two
    matplotlib Axes) when given, else a new figure; saves to ``output`` when
    given. Returns the figure."""
    from ._plot_slice import draw, finish, mark_delta, new_figure, save

    series = {}
    for name, trans, t, v, e in zip(data["method"], data["transmission"], data["theta_o"],
                                   _np.asarray(data["value"]).mean(axis=-1), _np.asarray(data["stderr"]).mean(axis=-1)):
        s = series.setdefault((name, "T" if trans else "R"), ([], [], []))
        s[0].append(float(t))
        s[1].append(float(v))
        s[2].append(float(e))
    fig, axes = new_figure() if axes is None else (axes[0].figure, axes)
    draw(axes, series, label)
    if "delta_theta" in data:
        mark_delta(axes, float(_np.mean(data["delta_reflection"])), float(_np.mean(data["delta_transmission"])),
                   *data["delta_theta"])
    finish(fig, axes, log, title)
    if output is not None:
        save(fig, output)
    return fig
