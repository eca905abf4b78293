"""Fixtures of the saw package's tests: the programs (SAW_BIN), the default table
(SAW_DEFAULT_TABLE), the repository's configs, and a small table made for the test run.
`make test-python` sets the variables; run by hand from tools/python with
    SAW_BIN=$PWD/../../build SAW_DEFAULT_TABLE=$PWD/../../tables/default.h5 python3 -m pytest tests
"""

import ctypes
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
sys.path.insert(0, os.path.join(REPO, "tools", "python"))

BIN = os.environ.get("SAW_BIN", os.path.join(REPO, "build"))
TABLE = os.environ.get("SAW_DEFAULT_TABLE", os.path.join(REPO, "tables", "default.h5"))
CONFIG = os.path.join(REPO, "tables", "default.ini")
SCENARIO = os.path.join(REPO, "tables", "paper.ini")


def cli(*args, stdin=None, check=True):
    """Run a saw program; returns the CompletedProcess (text)."""
    r = subprocess.run([os.path.join(BIN, args[0])] + [str(a) for a in args[1:]], input=stdin,
                       capture_output=True, text=True,
                       env=dict(os.environ, OPENBLAS_NUM_THREADS="1"))
    if check and r.returncode != 0:
        raise AssertionError("%s failed (%d): %s" % (" ".join(map(str, args)), r.returncode, r.stderr))
    return r


def with_keys(src, dst, section, **keys):
    """Copy the INI file src to dst with keys of one section replaced (or added)."""
    out, cur, done = [], None, set()
    for line in open(src).read().splitlines():
        s = line.strip()
        if s.startswith("["):
            if cur == section:
                out += ["%s = %s" % (k, v) for k, v in keys.items() if k not in done]
            cur = s.strip("[]")
        k = s.split("=")[0].strip() if "=" in s and not s.startswith(";") else None
        if cur == section and k in keys:
            out.append("%s = %s" % (k, keys[k]))
            done.add(k)
            continue
        out.append(line)
    if cur == section:
        out += ["%s = %s" % (k, v) for k, v in keys.items() if k not in done]
    open(dst, "w").write("\n".join(out) + "\n")
    return dst


@pytest.fixture(scope="session")
def small_table(tmp_path_factory):
    """The default wing on a 3 x 2 x 6 x 5 grid with a non-uniform alpha axis and cl_max =
    1.1 (stalled nodes, NaN): loads in about a millisecond."""
    d = tmp_path_factory.mktemp("small")
    cfg = with_keys(CONFIG, str(d / "grid.ini"), "grid", tef_deg="-10, 0, 10", lef_deg="-10, 10",
                    alpha_deg="-4, -1, 0, 0.5, 3, 10", speed_m_s="20:20:100")
    cfg = with_keys(cfg, str(d / "small.ini"), "solver", cl_max="1.1")
    path = str(d / "small.h5")
    cli("saw-gen", "sweep", "--config", cfg, "-o", path, "--quiet")
    return path


class _MallInfo2(ctypes.Structure):
    _fields_ = [(n, ctypes.c_size_t) for n in ("arena", "ordblks", "smblks", "hblks", "hblkhd",
                                               "usmblks", "fsmblks", "uordblks", "fordblks", "keepcost")]


def heap_bytes():
    """Bytes malloc has handed out and not taken back (glibc mallinfo2): heap + mmap'd."""
    libc = ctypes.CDLL(None)
    libc.mallinfo2.restype = _MallInfo2
    m = libc.mallinfo2()
    return m.uordblks + m.hblkhd
