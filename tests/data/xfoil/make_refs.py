#!/usr/bin/env python3
"""XFOIL 6.99 inviscid references for saw's section module (tests/test_section.c).

Run from the repository root:  python3 tests/data/xfoil/make_refs.py
Needs the Debian packages `xfoil` and `xvfb` (XFOIL opens an X display for its plots even
when driven from standard input; xvfb-run gives it a virtual one).

What it writes (into tests/data/xfoil/):
  naca<d>.dat         the NACA 4-digit contours of Abbott & von Doenhoff, "Theory of Wing
                      Sections" (1959) §6.4 -- thickness laid off normal to the mean line,
                      closed TE (a4 = -0.1036; with "-blunt": the standard -0.1015) -- 201
                      cosine-spaced points per surface, written by this script on its own
                      (not by saw), the geometry saw's built-in NACA<d> uses. XFOIL's own NACA
                      command is not used: it lays the thickness off vertically (yc +- yt),
                      a different section (NACA 2412: Cl(0) 0.2554 against 0.2591 here).
  refs.csv            airfoil,surface,delta_deg,alpha_deg,cl,cm_c4 from XFOIL's OPER (ALFA,
                      inviscid) on those contours re-panelled by XFOIL's PANE with 350 nodes:
                      clean; a hinged TE surface (GDES FLAP at x/c 0.75, hinge at y/t = 0.5,
                      + trailing edge down) of +-10 deg; a hinged LE surface (x/c 0.15, + leading
                      edge down) of +-10 deg. XFOIL's FLAP turns the part aft of the hinge, so
                      an LE surface down by d is XFOIL's aft part turned down by d about the LE
                      hinge H with the whole section turned nose down by d: alpha_XFOIL =
                      alpha - d, and Cm about the point of saw's frame (0.25, 0), which is
                      H + R(-d) ((0.25, 0) - H) in XFOIL's (XYCM). Cl, Cm are frame-free.
  naca0012_xfoil_pane.dat   XFOIL's PANE output of its NACA 0012 (160 nodes, not in an exact
                      chord frame: no node at (0, 0)).
  naca0012_flap_te-10.dat   XFOIL's FLAP geometry: naca0012.dat with the aft 25 % turned
                      -10 deg (trailing edge up) about (0.75, 0), re-panelled to 250 nodes.
"""
import math
import os
import re
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
NSIDE = 201
ALPHAS = [-4, -2, 0, 2, 4, 6, 8]
NODES = 350


def naca4(digits, blunt):
    m, p, t = int(digits[0]) / 100, int(digits[1]) / 10, int(digits[2:]) / 100
    a4 = -0.1015 if blunt else -0.1036
    up, lo = [], []
    for k in range(NSIDE):
        x = 0.5 * (1 - math.cos(math.pi * k / (NSIDE - 1))) if k < NSIDE - 1 else 1.0
        yt = 5 * t * (0.2969 * math.sqrt(x) + x * (-0.1260 + x * (-0.3516 + x * (0.2843 + x * a4))))
        if k == NSIDE - 1 and not blunt:
            yt = 0.0
        if m == 0:
            yc = dyc = 0.0
        elif x < p:
            yc, dyc = m / p**2 * (2 * p * x - x * x), 2 * m / p**2 * (p - x)
        else:
            yc = m / (1 - p)**2 * ((1 - 2 * p) + 2 * p * x - x * x)
            dyc = 2 * m / (1 - p)**2 * (p - x)
        th = math.atan(dyc)
        up.append((x - yt * math.sin(th), yc + yt * math.cos(th)))
        lo.append((x + yt * math.sin(th), yc - yt * math.cos(th)))
    return up[::-1] + lo[1:]


def write_dat(path, name, pts):
    with open(path, "w") as f:
        f.write(name + "\n")
        for x, y in pts:
            f.write("%.12f %.12f\n" % (x, y))


def xfoil(commands, cwd):
    r = subprocess.run(["xvfb-run", "-a", "xfoil"], input="\n".join(commands) + "\n\nQUIT\n",
                       text=True, capture_output=True, cwd=cwd, timeout=300)
    if r.returncode != 0:
        raise RuntimeError("xfoil failed: " + r.stdout[-2000:] + r.stderr[-2000:])
    return r.stdout


def polar(path):
    rows, body = [], False
    for line in open(path):
        if line.strip().startswith("------"):
            body = True
            continue
        if body and line.strip():
            v = line.split()
            rows.append((float(v[0]), float(v[1]), float(v[4])))
    return rows


def run_case(dat, surface, delta, tmp):
    cmds = ["LOAD " + dat]
    if surface != "clean":
        xh = 0.75 if surface == "te" else 0.15
        cmds += ["GDES", "FLAP", str(xh), "999", "0.5", str(delta), "EXEC", ""]
    cmds += ["PPAR", "N %d" % NODES, "", ""]
    shift, xycm = 0.0, None
    if surface == "le":
        # first pass: the hinge XFOIL put on y/t = 0.5
        out = xfoil(cmds, tmp)
        yh = float(re.search(r"Flap hinge: x,y =\s*(\S+)\s+(\S+)", out).group(2))
        d = math.radians(delta)
        vx, vy = 0.25 - 0.15, 0.0 - yh
        xycm = (0.15 + vx * math.cos(d) + vy * math.sin(d), yh - vx * math.sin(d) + vy * math.cos(d))
        shift = -delta
    pol = os.path.join(tmp, "polar.txt")
    if os.path.exists(pol):
        os.remove(pol)
    if xycm:  # a top-level command (OPER does not know it)
        cmds += ["XYCM", "%.10f" % xycm[0], "%.10f" % xycm[1]]
    cmds += ["OPER", "PACC", "polar.txt", ""]
    cmds += ["ALFA %g" % (a + shift) for a in ALPHAS]
    cmds += [""]
    xfoil(cmds, tmp)
    rows = polar(pol)
    if len(rows) != len(ALPHAS):
        raise RuntimeError("%s %s %g: %d polar rows" % (dat, surface, delta, len(rows)))
    return [(a, cl, cm) for a, (_, cl, cm) in zip(ALPHAS, rows)]


def main():
    with tempfile.TemporaryDirectory() as tmp:
        cases = []
        for digits in ("0012", "2412", "4415"):
            for blunt in (0, 1):
                name = "naca%s%s.dat" % (digits, "_blunt" if blunt else "")
                write_dat(os.path.join(HERE, name), "NACA %s%s (Abbott & von Doenhoff, %d per side)"
                          % (digits, " blunt TE" if blunt else "", NSIDE), naca4(digits, blunt))
                write_dat(os.path.join(tmp, name), "NACA " + digits, naca4(digits, blunt))
                spec = "NACA%s%s" % (digits, "-blunt" if blunt else "")
                cases.append((spec, name, "clean", 0))
                if not blunt:
                    for surf in ("te", "le"):
                        for d in (-10, 10):
                            cases.append((spec, name, surf, d))
        with open(os.path.join(HERE, "refs.csv"), "w") as f:
            f.write("# XFOIL 6.99 inviscid, %d nodes (PANE); written by make_refs.py\n" % NODES)
            f.write("airfoil,surface,delta_deg,alpha_deg,cl,cm_c4\n")
            for spec, name, surf, d in cases:
                for a, cl, cm in run_case(name, surf, d, tmp):
                    f.write("%s,%s,%g,%g,%.4f,%.4f\n" % (spec, surf, d, a, cl, cm))
        xfoil(["NACA 0012", "PSAV xfoil_pane.dat"], tmp)
        xfoil(["LOAD naca0012.dat", "GDES", "FLAP", "0.75", "999", "0.5", "-10", "EXEC", "",
               "PPAR", "N 250", "", "", "PSAV flap.dat"], tmp)
        for src, dst, title in (("xfoil_pane.dat", "naca0012_xfoil_pane.dat",
                                 "NACA 0012, XFOIL 6.99 NACA + PANE (160 nodes)"),
                                ("flap.dat", "naca0012_flap_te-10.dat",
                                 "NACA 0012 with XFOIL 6.99 FLAP 0.75 (y/t 0.5) -10 deg, PANE 250")):
            with open(os.path.join(tmp, src)) as i, open(os.path.join(HERE, dst), "w") as o:
                o.write(title + "\n")
                o.write(i.read())


if __name__ == "__main__":
    main()
