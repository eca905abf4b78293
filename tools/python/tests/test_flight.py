"""saw.run / saw.Flight / saw.mc: the trace equals `saw-sim run`'s CSV to the last bit
(--digits 17) and the metrics its JSON; tables by object or path; linear aerodynamics
without a table; overrides and names checked with saw's messages; Monte Carlo statistics
equal `saw-sim mc --json` and do not depend on the thread count."""

import json
import os

import numpy as np
import pytest

import saw
from conftest import SCENARIO, TABLE, cli, with_keys


@pytest.fixture(scope="module")
def table():
    t = saw.Table(TABLE)
    yield t
    t.close()


@pytest.fixture(scope="module")
def short(tmp_path_factory):
    """The paper scenario cut to 12 s (stage 1 and the first acceleration)."""
    return with_keys(SCENARIO, str(tmp_path_factory.mktemp("scn") / "short.ini"), "sim", duration_s="12")


def test_run_equals_saw_sim_run_to_the_last_bit(table, short, tmp_path):
    tr, m = saw.run(table, short, strategy="te-reversal", metrics=True)
    assert tr.dtype == saw.TRACE_DTYPE and tr.dtype.names[:3] == ("t_s", "V_m_s", "q_Pa")
    csv = str(tmp_path / "run.csv")
    r = cli("saw-sim", "run", "--tables", TABLE, "--scenario", short, "--strategy", "te-reversal",
            "--digits", "17", "-o", csv, "--json")
    lines = open(csv).read().splitlines()
    assert lines[0].split(",") == list(tr.dtype.names)
    ref = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    assert ref.shape == (len(tr), len(tr.dtype.names))
    for j, name in enumerate(tr.dtype.names):
        assert np.array_equal(tr[name], ref[:, j]), name
    js = json.loads(r.stdout)
    for key in ("rms_err_deg_s", "max_err_deg_s", "max_err_settled_deg_s", "saturated_s", "max_tef_deg"):
        assert float("%.9g" % m[key]) == js[key], key
    for key in ("windows_tracked", "windows", "lookups", "steps"):
        assert m[key] == js[key], key
    assert m["strategy"] == js["strategy"] == "te-reversal" and m["diverged"] == js["diverged"]
    assert len(m["step_windows"]) == len(js["step_windows"])
    for mine, theirs in zip(m["step_windows"], js["step_windows"]):
        assert float("%.9g" % mine["jump_deg_s"]) == theirs["jump_deg_s"]
        assert bool(mine["tracked"]) == theirs["tracked"]


def test_flight_reruns_and_table_paths(table, short):
    with saw.Flight(table, short, overrides={"sim.duration_s": 3, "turbulence.intensity": "light"}) as f:
        a = f.run(seed=7)
        b = f.run(seed=8)
        c = f.run(seed=7)
        assert len(a) == 3001 and not np.array_equal(a["p_deg_s"], b["p_deg_s"])
        assert np.array_equal(a, c)
    by_path = saw.run(TABLE, short, overrides=["sim.duration_s=3", "turbulence.intensity=light"], seed=7)
    assert np.array_equal(by_path, a)


def test_linear_aerodynamics_need_no_table(short):
    tr = saw.run(None, short, aero="linear", strategy="te",
                 overrides={"linear.L_p_per_s": -8, "linear.L_dte_per_s2": 60, "aircraft.mass_kg": 12,
                            "aircraft.Ixx_kgm2": 3.4, "aircraft.rho_kg_m3": 1.225, "sim.duration_s": 2})
    assert len(tr) == 2001 and abs(tr["p_deg_s"][-1]) > 0.5


def test_errors_carry_saws_message(table, short, tmp_path):
    with pytest.raises(saw.InvalidError, match="strategy: must be te, le, te-reversal or allocate, got 'x'"):
        saw.run(table, short, strategy="x")
    with pytest.raises(saw.InvalidError, match="expected section.key=value"):
        saw.run(table, short, overrides=["dt_s=1"])
    bad = with_keys(SCENARIO, str(tmp_path / "bad.ini"), "sim", dt_s="-1")
    with pytest.raises(saw.InvalidError) as e:
        saw.run(table, bad)
    r = cli("saw-sim", "run", "--tables", TABLE, "--scenario", bad, "-o", str(tmp_path / "x.csv"), check=False)
    assert r.returncode == 2 and r.stderr.strip() == "saw-sim run: " + str(e.value)
    with pytest.raises(saw.FileError, match="nope.ini"):
        saw.run(table, str(tmp_path / "nope.ini"))
    with pytest.raises(saw.InvalidError, match="sim.aero = direct"):
        saw.run(table, short, aero="direct")
    with pytest.raises(saw.InvalidError, match="needs a table"):
        saw.run(None, short)


def test_mc_equals_saw_sim_mc_whatever_the_threads(table, tmp_path):
    scn = with_keys(SCENARIO, str(tmp_path / "mc.ini"), "sim", duration_s="6", dt_s="0.002")
    args = dict(runs=12, seed=5, strategy="allocate", turbulence="light", envelope=50,
                cv={"act_tau_scale": 0.1, "ixx_scale": 0.05, "damp_scale": 0.02})
    one = saw.mc(table, scn, threads=1, **args)
    two = saw.mc(table, scn, threads=2, **args)
    for name in one["metrics"]:
        assert np.array_equal(one["metrics"][name], two["metrics"][name], equal_nan=True), name
    r = cli("saw-sim", "mc", "--tables", TABLE, "--scenario", scn, "--runs", 12, "--seed", 5,
            "--strategy", "allocate", "--turbulence", "light", "--envelope", 50, "--cv-act-tau", 0.1,
            "--cv-ixx", 0.05, "--cv-damp", 0.02, "-o", str(tmp_path / "mc.h5"), "--json", "--quiet")
    js = json.loads(r.stdout)
    assert one["runs"] == js["runs"] == 12 and one["n_ok"] == js["n_ok"]
    for name, st in js["metrics"].items():
        for s in ("mean", "std", "p50", "p90", "p99"):
            v = one["stats"][name][s]
            assert (st[s] is None and not np.isfinite(v)) or float("%.10g" % v) == st[s], (name, s)
        assert one["stats"][name]["worst_run"] == st["worst_run"]
    assert one["units"]["rms_err_deg_s"] == "deg/s"
    assert len(one["envelope"]["t_s"]) > 10 and one["first_error"] == ""
    with pytest.raises(KeyError, match="unknown factors"):
        saw.mc(table, scn, runs=2, cv={"gain": 0.1})
    with pytest.raises(saw.InvalidError):
        saw.mc(table, scn, runs=2, turbulence="stormy")
