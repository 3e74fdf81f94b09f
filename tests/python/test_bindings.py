"""The Python bindings against the CLI's --json on the same seeds (bit for
bit where the seed fixes the result), shapes, dtypes, error paths and the
GIL. The CLI and the module share the library, so these tests check the
bindings' wiring (argument order, seeds, axes, units); the library's own
correctness is checked by the C++ suites against closed forms and
independent references."""
import csv
import io
import threading
import time

import numpy as np
import pytest

import strata
from conftest import MATERIALS, cli, cli_json_lines

PLASTIC = MATERIALS / "plastic.json"
SHEET = MATERIALS / "translucent-sheet.json"
# (theta_i, phi_i, theta_o, phi_o) in degrees: reflection, grazing, and
# transmission through the sheet from above and from below.
PAIRS = [(30, 0, 45, 180), (10, 20, 80, 200), (60, 90, 30, 0), (30, 0, 150, 180), (140, 0, 120, 90)]


def angles_to_dirs(pairs):
    a = np.array(pairs, dtype=float)
    return strata.direction(a[:, 0], a[:, 1]), strata.direction(a[:, 2], a[:, 3])


@pytest.mark.parametrize("path", [PLASTIC, SHEET])
@pytest.mark.parametrize("method", ["auto", "uni", "bdpt"])
def test_eval_matches_cli_batch(path, method):
    wi, wo = angles_to_dirs(PAIRS)
    value, err, used = strata.eval(str(path), wi, wo, samples=512, method=method, seed=7)
    lines = "".join(f"{a} {b} {c} {d}\n" for a, b, c, d in PAIRS)
    ref = cli_json_lines("eval", path, "--stdin", "--batch-samples", 512, "--seed", 7, "--method", method, "--json",
                         stdin=lines)
    assert len(ref) == len(PAIRS)
    for i, r in enumerate(ref):
        assert value[i].tolist() == r["value"], (i, value[i], r["value"])
        assert err[i].tolist() == r["stderr"]
        assert used == r["method"]


def test_albedo_matches_cli():
    w = strata.direction([30.0, 150.0], [10.0, 0.0])
    res = strata.albedo(str(SHEET), w, samples=2048, seed=3)
    for i, (theta, phi) in enumerate([(30, 10), (150, 0)]):
        (r,) = cli_json_lines("albedo", SHEET, "--theta", theta, "--phi", phi, "-n", 2048, "--seed",
                              strata.row_seed(3, i), "--json")
        assert res.R[i].tolist() == r["R"] and res.T[i].tolist() == r["T"]
        assert res.R_stderr[i].tolist() == r["R_stderr"] and res.T_stderr[i].tolist() == r["T_stderr"]
        assert np.all(res.R_delta[i] <= res.R[i]) and np.all(res.T_delta[i] <= res.T[i])


def test_sample_matches_cli():
    n = 5000  # more than one chunk of 4096 walks
    wo = np.tile(strata.direction(40.0, 30.0), (n, 1))
    s = strata.sample(str(SHEET), wo, seed=11)
    ref = cli_json_lines("sample", SHEET, "--wo", "40,30", "--count", n, "--seed", 11, "--json")
    assert s.valid.sum() == len(ref)
    for got_wi, got_w, got_p, got_d, r in zip(s.wi[s.valid], s.weight[s.valid], s.pdf[s.valid], s.delta[s.valid], ref):
        assert got_wi.tolist() == r["wi"] and got_w.tolist() == r["weight"]
        assert got_p == r["pdf"] and bool(got_d) == r["delta"]
    assert np.all(s.weight[~s.valid] == 0) and np.all(s.pdf[~s.valid] == 0)


def test_pdf_matches_cli():
    wi, wo = angles_to_dirs(PAIRS)
    p = strata.pdf(str(SHEET), wo, wi)
    lines = "".join(f"{a} {b} {c} {d}\n" for a, b, c, d in PAIRS)
    ref = cli_json_lines("pdf", SHEET, "--stdin", stdin=lines)
    assert p.tolist() == [r["pdf"] for r in ref]


def test_lobe_matches_cli(tmp_path):
    res, spp = 16, 8
    d = strata.lobe(str(SHEET), strata.direction(30.0, 0.0), resolution=res, spp=spp, seed=5)
    (j,) = cli_json_lines("lobe", SHEET, "--wi", "30", "-o", tmp_path / "l.png", "--res", res, "--spp", spp,
                          "--seed", 5, "--csv", tmp_path / "l.csv", "--json")
    assert d["max"] == j["max"] and d["method"] == j["method"]
    assert d["delta_reflection"] == j["delta_reflection"] and d["delta_transmission"] == j["delta_transmission"]
    rows = list(csv.DictReader(open(tmp_path / "l.csv")))
    assert len(rows) == np.isfinite(d["value"]).sum() > 0
    for r in rows:
        h = 0 if (r["hemisphere"] == "R") else 1  # wi is above: R is the +z disk
        px, py = int(r["px"]), int(r["py"])
        # The CSV prints 9 significant digits.
        assert d["value"][h, py, px] == pytest.approx(float(r["value"]), rel=1e-8, abs=1e-300)
        assert d["stderr"][h, py, px] == pytest.approx(float(r["stderr"]), rel=1e-8, abs=1e-300)
        assert d["rgb"][h, py, px, 1] == pytest.approx(float(r["g"]), rel=1e-8, abs=1e-300)


def test_slice_matches_cli(tmp_path):
    d = strata.slice(str(SHEET), 30, plane=20, step=15, samples=256, method=["uni", "bdpt"], seed=9)
    cli("slice", SHEET, "--wi", 30, "--plane", 20, "--step", 15, "-n", 256, "--method", "uni,bdpt", "--seed", 9,
        "--csv", tmp_path / "s.csv")
    rows = list(csv.DictReader(open(tmp_path / "s.csv")))
    assert len(rows) == len(d["theta_o"])
    for i, r in enumerate(rows):
        assert d["method"][i] == r["method"] and bool(d["transmission"][i]) == (r["side"] == "T")
        assert d["theta_o"][i] == pytest.approx(float(r["theta_o"]), abs=1e-4)
        for c, name in enumerate("rgb"):
            assert d["value"][i, c] == pytest.approx(float(r[name]), rel=1e-8, abs=1e-300)
            assert d["stderr"][i, c] == pytest.approx(float(r[name + "_stderr"]), rel=1e-8, abs=1e-300)


def test_shapes_and_dtypes():
    m = strata.load_material(PLASTIC)
    wi, wo = angles_to_dirs(PAIRS)
    v, e, _ = strata.eval(m, wi, wo, samples=64)
    assert v.shape == e.shape == (len(PAIRS), 3) and v.dtype == np.float64
    v1, e1, _ = strata.eval(m, wi[0], wo[0], samples=64)  # single directions drop the row axis
    assert v1.shape == (3,)
    vb, _, _ = strata.eval(m, wi, wo[0], samples=64)  # one wo against N wi
    assert vb.shape == (len(PAIRS), 3)
    s = strata.sample(m, wo)
    assert s.wi.shape == (len(PAIRS), 3) and s.pdf.shape == (len(PAIRS),)
    assert s.delta.dtype == np.bool_ and s.valid.dtype == np.bool_
    assert strata.pdf(m, wo, wi).shape == (len(PAIRS),)
    a = strata.albedo(m, wo, samples=64)
    assert a.R.shape == a.T.shape == (len(PAIRS), 3)
    assert strata.direction([10, 20], [0, 0]).shape == (2, 3)
    t, p = strata.angles(strata.direction([10.0, 120.0], [30.0, -45.0]))
    np.testing.assert_allclose(t, [10, 120])
    np.testing.assert_allclose(p, [30, -45])
    # Integer and float32 arrays are converted.
    assert strata.pdf(m, np.array([[0, 0, 1]]), np.array([[0, 0, 1]], dtype=np.float32)).shape == (1,)


@pytest.mark.parametrize("bad", [np.zeros((4, 2)), np.zeros((2, 3, 3)), np.zeros(4), np.zeros((0, 2))])
def test_wrong_shapes_raise_value_error(bad):
    m = strata.load_material(PLASTIC)
    with pytest.raises(ValueError, match="shape"):
        strata.eval(m, bad, np.array([0.0, 0.0, 1.0]), samples=8)
    with pytest.raises(ValueError, match="shape"):
        strata.sample(m, bad)


def test_mismatched_rows_and_bad_arguments():
    m = strata.load_material(PLASTIC)
    with pytest.raises(ValueError, match="rows"):
        strata.pdf(m, np.zeros((3, 3)) + [0, 0, 1], np.zeros((2, 3)) + [0, 0, 1])
    with pytest.raises(ValueError, match="method"):
        strata.eval(m, [0, 0, 1], [0, 0, 1], method="bogus")
    with pytest.raises(ValueError, match="samples"):
        strata.eval(m, [0, 0, 1], [0, 0, 1], samples=0)
    with pytest.raises(ValueError, match="step"):
        strata.slice(m, 30, step=0)
    with pytest.raises(TypeError):
        strata.load_material(42)


def test_material_errors_name_the_key_path(tmp_path):
    with pytest.raises(strata.MaterialError, match=r"layers\[2\]\.roughness"):
        strata.load_material({"layers": [{"type": "dielectric", "roughness": 0.1},
                                         {"type": "medium", "ior": 1.5, "thickness": 1},
                                         {"type": "diffuse", "roughness": "high"}]})
    assert issubclass(strata.MaterialError, ValueError)
    with pytest.raises(strata.MaterialError, match="missing.json"):
        strata.load_material(str(tmp_path / "missing.json"))
    with pytest.raises(strata.MaterialError):
        strata.load_material("{not json")
    with pytest.raises(strata.MaterialError, match="dict"):
        strata.load_material({"layers": [{"type": "diffuse", "reflectance": float("nan")}]})


def test_material_forms_and_round_trip():
    text = PLASTIC.read_text()
    from_path = strata.load_material(PLASTIC)
    from_str_path = strata.load_material(str(PLASTIC))
    from_text = strata.load_material(text)
    d = from_path.to_dict()
    from_dict = strata.load_material(d)
    assert from_str_path.to_dict() == from_text.to_dict() == d == from_dict.to_dict()
    assert from_path.name == "plastic" and not from_path.transmissive and from_path.num_interfaces == 2
    # The dict is the CLI's material JSON: the same material evaluates alike.
    wi, wo = angles_to_dirs(PAIRS[:2])
    assert np.array_equal(strata.eval(from_dict, wi, wo, samples=256).value,
                          strata.eval(from_path, wi, wo, samples=256).value)


def test_deterministic_for_a_seed():
    m = strata.load_material(SHEET)
    wi, wo = angles_to_dirs(PAIRS)
    a = strata.eval(m, wi, wo, samples=512, seed=2).value
    b = strata.eval(m, wi, wo, samples=512, seed=2).value
    c = strata.eval(m, wi, wo, samples=512, seed=3).value
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    s1, s2 = strata.sample(m, wo, seed=4), strata.sample(m, wo, seed=4)
    assert np.array_equal(s1.wi, s2.wi) and np.array_equal(s1.weight, s2.weight)


def test_sample_weights_average_to_the_albedo():
    # Two estimators of the same integral that share no code path in the
    # bindings: mean sample weight (f |cos| / p over the sphere, delta lobes
    # included) against the albedo walks. 4 sigma of both.
    m = strata.load_material(SHEET)
    wo = strata.direction(35.0, 60.0)
    n = 1 << 15
    s = strata.sample(m, np.tile(wo, (n, 1)), seed=21)
    mean = s.weight.mean(axis=0)
    se = s.weight.std(axis=0, ddof=1) / np.sqrt(n)
    a = strata.albedo(m, wo, samples=1 << 15, seed=22)
    total, total_se = a.R + a.T, np.hypot(a.R_stderr, a.T_stderr)
    assert np.all(np.abs(mean - total) < 4 * np.hypot(se, total_se) + 1e-9), (mean, total)


def test_gil_is_released():
    # While one thread is inside a long eval, the main thread must get to run
    # Python code: with the GIL held it could not, until the call returned.
    m = strata.load_material(SHEET)
    wi, wo = angles_to_dirs(PAIRS)
    strata.eval(m, wi, wo, samples=64)  # auto's choice is made once, outside the timing
    span = {}

    def work():
        span["start"] = time.perf_counter()
        strata.eval(m, wi, wo, samples=1 << 17)
        span["end"] = time.perf_counter()

    t = threading.Thread(target=work)
    ticks = []
    t.start()
    while t.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.002)
    t.join()
    start, end = span["start"], span["end"]
    assert end - start > 0.1, "the call was too short to tell"
    inside = [x for x in ticks if start + 0.1 * (end - start) < x < end - 0.1 * (end - start)]
    assert len(inside) >= 10, f"main thread ran {len(inside)} times during a {end - start:.2f} s call"


def test_help_tells_the_conventions():
    doc = strata.eval.__doc__
    assert "wi" in doc and "stderr" in doc
    text = " ".join(strata.__doc__.split())
    assert "toward the light" in text and "per steradian" in text


def test_bad_directions_give_zeros_not_nan():
    # Zero, NaN and in-plane directions: f = 0, pdf = 0, no sample, as the
    # library promises; a non-unit direction is normalised.
    m = strata.load_material(SHEET)
    bad = np.array([[0, 0, 0], [np.nan, 0, 1], [1, 0, 0]], dtype=float)
    good = np.tile(strata.direction(30.0), (3, 1))
    for v in (strata.eval(m, bad, good, samples=64).value, strata.eval(m, good, bad, samples=64).value,
              strata.albedo(m, bad, samples=64).R):
        assert np.array_equal(v, np.zeros((3, 3)))
    assert np.array_equal(strata.pdf(m, bad, good), np.zeros(3))
    assert not strata.sample(m, bad).valid.any()
    scaled = strata.eval(m, strata.direction(30.0) * 5, strata.direction(40.0, 180.0), samples=256).value
    unit = strata.eval(m, strata.direction(30.0), strata.direction(40.0, 180.0), samples=256).value
    np.testing.assert_allclose(scaled, unit, rtol=1e-12)


def test_plot_slice_draws_the_cli_plot(tmp_path):
    d = strata.slice(str(PLASTIC), 30, step=10, samples=64, method="uni")
    fig = strata.plot_slice(d, str(tmp_path / "s.png"), log=True, title="plastic")
    assert (tmp_path / "s.png").stat().st_size > 5000
    left, right = fig.axes[:2]
    assert left.get_title() == "reflection" and right.get_title() == "transmission"
    assert left.get_yscale() == "log" and fig._suptitle.get_text() == "plastic"
    line, mark = left.get_lines()  # the slice, and the dashed line at the smooth coat's mirror direction
    np.testing.assert_allclose(line.get_ydata(), d["value"][~d["transmission"]].mean(axis=1))
    assert mark.get_xdata()[0] == 30 and mark.get_linestyle() == "--"
    assert d["delta_theta"][0] == 30 and 0.03 < d["delta_reflection"][0] < 0.05


def test_multiple_scattering_microsurface_from_a_dict():
    # The microsurface key reaches the library through the dict form, and
    # round-trips: a white furnace under a rough "multiple" coat keeps all the
    # light (R = 1 within 4 sigma), the same stack with "single" loses ~30%.
    def furnace(microsurface):
        return {"layers": [{"type": "dielectric", "ior": 1.5, "roughness": 0.5, "microsurface": microsurface},
                           {"type": "medium", "sigma_t": 0, "thickness": 1},
                           {"type": "diffuse", "reflectance": 1}]}
    multiple = strata.load_material(furnace("multiple"))
    assert multiple.to_dict()["layers"][0]["microsurface"] == "multiple"
    assert "microsurface" not in strata.load_material(furnace("single")).to_dict()["layers"][0]
    wo = strata.direction(30.0, 0.0)
    a = strata.albedo(multiple, wo, samples=1 << 14, seed=5)
    assert abs(a.R[0] - 1) < 4 * a.R_stderr[0] + 1e-9, a.R
    s = strata.albedo(strata.load_material(furnace("single")), wo, samples=1 << 14, seed=5)
    assert s.R[0] < 0.8, s.R
    with pytest.raises(strata.MaterialError, match=r"layers\[0\]\.microsurface"):
        strata.load_material({"layers": [{"type": "dielectric", "roughness": 0.3, "microsurface": "many"}]})
