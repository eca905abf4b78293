#!/usr/bin/python3
"""check_run.py -- used by tests/test_run.c: after tools/run.sh wrote OUTDIR, check that
every figure is a valid PNG and that the report's numbers equal those the individual
commands print when rerun by hand.

    tests/check_run.py OUTDIR BINDIR TABLE SCENARIO CONFIG
"""
import json
import os
import struct
import subprocess
import sys
import zlib

out, bindir, table, scenario, config = sys.argv[1:6]
fail = []


def png_ok(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return False
    pos, seen_end = 8, False
    while pos + 8 <= len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        crc = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])[0]
        if zlib.crc32(kind + body) & 0xffffffff != crc:
            return False
        if kind == b"IHDR":
            w, h = struct.unpack(">II", body[:8])
            if w < 100 or h < 100:
                return False
        if kind == b"IEND":
            seen_end = True
            break
        pos += 12 + n
    return seen_end


def cmd_json(*args):
    r = subprocess.run([os.path.join(bindir, args[0])] + list(args[1:]), capture_output=True,
                       text=True, check=True)
    return json.loads(r.stdout)


rep = json.load(open(os.path.join(out, "report.json")))
expected = ["fig2.png", "fig3.png", "fig4.png", "fig7_te.png", "fig7_te-reversal.png",
            "fig7_allocate.png", "flutter.png", "mc/mc_hist.png", "mc/mc_envelope.png",
            "table_explorer.png"]
for f in expected:
    p = os.path.join(out, f)
    if p not in rep["figures"]:
        fail.append("report does not list %s" % p)
    if not os.path.exists(p) or not png_ok(p):
        fail.append("%s: missing or not a valid PNG" % p)

s2 = cmd_json("saw-gen", "speeds", "--config", config, "--alpha-deg", "2", "--json")
s04 = cmd_json("saw-gen", "speeds", "--config", config, "--alpha-deg", "0.4", "--json")
sp = rep["speeds"]
for key, got in (("te_reversal_alpha2_m_s", s2["te_reversal_m_s"]),
                 ("divergence_m_s", s2["divergence_m_s"]),
                 ("le_reversal_alpha2_m_s", s2["le_reversal_m_s"]),
                 ("critical_alpha04_m_s", s04["critical_m_s"])):
    if sp[key] != got:
        fail.append("speeds.%s: report %r, saw-gen speeds %r" % (key, sp[key], got))

# the flutter point: the report's copy equals a fresh `saw-gen flutter`, and `saw-gen speeds`
# prints the same speed (to its 0.01 m/s) and mode
fl = cmd_json("saw-gen", "flutter", "--config", config, "--json")
ff = fl["flutter"] or {}
fr = rep["flutter"]
for key, got in (("speed_m_s", ff.get("speed_m_s")), ("freq_hz", ff.get("freq_hz")),
                 ("branch", ff.get("branch")), ("branch_mode_hz", ff.get("branch_mode_hz")),
                 ("modes", fl["modes"]), ("method", fl["method"]),
                 ("converged", fl["mode_convergence"]["converged"]),
                 ("divergence_m_s", fl["divergence_m_s"])):
    if fr[key] != got:
        fail.append("flutter.%s: report %r, saw-gen flutter %r" % (key, fr[key], got))
if fr["speed_m_s"] is None:
    if s2["flutter_m_s"] is not None:
        fail.append("flutter: report none, saw-gen speeds %r" % s2["flutter_m_s"])
elif s2["flutter_m_s"] is None or abs(s2["flutter_m_s"] - fr["speed_m_s"]) > 0.005 or \
        s2["flutter_mode"] != fr["branch"]:
    fail.append("flutter: report %r m/s (branch %r), saw-gen speeds %r m/s (mode %r)" %
                (fr["speed_m_s"], fr["branch"], s2["flutter_m_s"], s2["flutter_mode"]))

for s, r in rep["strategies"].items():
    fresh = cmd_json("saw-sim", "run", "--tables", table, "--scenario", scenario, "--strategy", s,
                     "-o", os.path.join(out, "check_%s.csv" % s), "--json")
    for k, v in r.items():
        if fresh[k] != v:
            fail.append("strategy %s %s: report %r, saw-sim run %r" % (s, k, v, fresh[k]))

if fail:
    print("\n".join(fail))
    sys.exit(1)
print("check_run: %d figures valid, report (speeds, flutter, runs) equals the commands" %
      len(expected))
