"""saw.Wing: direct solves equal `saw-gen solve --json --digits 17` to the last bit,
broadcasting and dtypes, status instead of errors for non-convergence, errors with saw's
messages; speeds and modes equal `saw-gen speeds` / `saw-gen modes`; the BLAS thread
count is the caller's again after each call."""

import json

import numpy as np
import pytest

import saw
from saw import _lib
from conftest import CONFIG, cli, with_keys


@pytest.fixture(scope="module")
def wing():
    w = saw.Wing(CONFIG)
    yield w
    w.close()


POINTS = [(5, 0, 2, 50, 0, 0), (-7.5, 3, 6.25, 83, 0.4, -1.5), (0, -10, -4, 20, 0, 0),
          (9.75, 10, 10, 100, -0.3, 2.0)]


def cli_solve(p, config=CONFIG):
    r = cli("saw-gen", "solve", "--config", config, "--tef-deg", repr(p[0]), "--lef-deg", repr(p[1]),
            "--alpha-deg", repr(p[2]), "--speed-m-s", repr(p[3]), "--p-rad-s", repr(p[4]),
            "--wg-m-s", repr(p[5]), "--json", "--digits", "17")
    return json.loads(r.stdout)


def test_solve_equals_saw_gen_solve_to_the_last_bit(wing):
    cols = [np.array([p[a] for p in POINTS], dtype=float) for a in range(6)]
    r = wing.solve(*cols)
    for i, p in enumerate(POINTS):
        ref = cli_solve(p)
        assert ref["status"] == "converged" and r["status"][i] == 0
        assert r["iterations"][i] == ref["iterations"]
        for name in _lib.WM_OUTPUTS:
            assert r[name][i] == ref[name], (i, name)
    assert wing.config["planform.semi_span_m"] and len(wing.sha256) == 64


def test_solve_broadcasts_and_converts(wing):
    alpha = np.array([[1.0], [3.0]])
    r = wing.solve(5, np.int32(0), alpha, np.array([40.0, 60.0], dtype=np.float32))
    assert r["lift_N"].shape == (2, 2) and r["status"].dtype == np.int32
    one = wing.solve(5.0, 0.0, 3.0, 60.0)
    assert one["lift_N"].shape == () and r["lift_N"][1, 1] == one["lift_N"]
    with pytest.raises(TypeError, match="alpha_deg"):
        wing.solve(0, 0, "two", 40)


def test_bad_point_raises_with_saws_message(wing):
    with pytest.raises(saw.DomainError) as e:
        wing.solve([0, 20, 0], 0, 2, 40)
    ref = cli("saw-gen", "solve", "--config", CONFIG, "--tef-deg", "20", "--lef-deg", "0",
              "--alpha-deg", "2", "--speed-m-s", "40", check=False)
    assert ref.returncode == 2
    assert str(e.value) == "index 1: " + ref.stderr.strip()[len("saw-gen solve: "):]
    with pytest.raises(saw.DomainError, match="^aero solve: speed_m_s must be > 0, got -5$"):
        wing.solve(0, 0, 2, -5)


def test_non_convergence_is_a_status(tmp_path):
    cfg = with_keys(CONFIG, str(tmp_path / "one.ini"), "solver", max_iter="1")
    with saw.Wing(cfg) as w:
        r = w.solve(5, 0, 2, 90)
        assert r["status"] == 1 and saw.STATUS_NAMES[int(r["status"])] == "not converged"
        assert r["iterations"] == 1 and r["residual"] > 1e-10
    with pytest.raises(saw.InvalidError, match="wing is closed"):
        w.solve(5, 0, 2, 90)


def test_config_errors_carry_saws_message(tmp_path):
    bad = with_keys(CONFIG, str(tmp_path / "bad.ini"), "structure", GJ_Nm2="-3")
    for path in (bad, str(tmp_path / "nope.ini")):
        with pytest.raises(saw.SawError) as e:
            saw.Wing(path)
        r = cli("saw-gen", "modes", "--config", path, check=False)
        assert r.returncode == 2 and r.stderr.strip() == "saw-gen modes: " + str(e.value)


def test_speeds_equal_saw_gen_speeds(wing):
    s = wing.speeds([2.0, 0.4])
    assert s["te_reversal_m_s"].shape == (2,)
    for i, a in enumerate((2.0, 0.4)):
        ref = json.loads(cli("saw-gen", "speeds", "--config", CONFIG, "--alpha-deg", repr(a), "--json").stdout)
        for name in ("divergence_m_s", "te_reversal_m_s", "le_reversal_m_s", "critical_m_s"):
            v = s[name][i]
            assert (ref[name] is None and np.isnan(v)) or ref[name] == float("%.2f" % v), name


def test_modes_equal_saw_gen_modes(wing):
    m = wing.modes(6)
    ref = json.loads(cli("saw-gen", "modes", "--config", CONFIG, "--count", "6", "--json").stdout)
    assert m["shapes"].shape == (ref["ndof"], 6)
    for k, mode in enumerate(ref["modes"]):
        assert m["freq_hz"][k] == mode["freq_hz"]
        assert float("%.6f" % m["ke_bending"][k]) == mode["ke_bending"]
        assert float("%.10g" % m["shapes"][-3, k]) == mode["tip_w"]
        assert float("%.10g" % m["shapes"][-1, k]) == mode["tip_theta"]
    with pytest.raises(saw.InvalidError, match=r"count must be in 1\.\.45"):
        wing.modes(0)


def test_blas_threads_restored(wing):
    if _lib._blas_get is None:
        pytest.skip("BLAS is not OpenBLAS")
    _lib._blas_set(2)
    wing.solve(1, 1, 1, 45)
    assert _lib._blas_get() == 2
