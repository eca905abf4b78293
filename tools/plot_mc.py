#!/usr/bin/python3
"""plot_mc.py -- plots of a `saw-sim mc` result file (schema "saw-mc 1", see include/saw/mc.h).

    saw-sim mc --tables tables/default.h5 --scenario tables/paper.ini --runs 1000 \\
               --turbulence moderate -o out/mc.h5
    tools/plot_mc.py out/mc.h5 -o out/

Writes
  <stem>_hist.png      one histogram per per-run metric (/metrics/*), with the mean, p50, p90
                       and p99 of /stats/* marked; infinite values (a reference step that never
                       settled) are counted in the title instead of plotted;
  <stem>_envelope.png  roll rate p(t) over the runs (/envelope/*): min-max and p05-p95 bands,
                       the median and mean, and the reference p_ref(t).
"""
import argparse
import os
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def attr_text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def plot_hist(f, path, title):
    names = list(f["metrics"].keys())
    order = [n for n in METRIC_ORDER if n in names] + [n for n in names if n not in METRIC_ORDER]
    ncol = 4
    nrow = (len(order) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.0 * nrow), squeeze=False)
    status = f["status"][()]
    ok = status == 0
    for ax, name in zip(axes.flat, order):
        d = f["metrics"][name]
        x = d[()][ok]
        units = attr_text(d.attrs.get("units", ""))
        finite = x[np.isfinite(x)]
        n_inf = int(np.sum(np.isinf(x)))
        if finite.size and np.ptp(finite) > 0:
            ax.hist(finite, bins=min(50, max(10, finite.size // 20)), color="#4477aa", alpha=0.85)
        elif finite.size:
            ax.axvline(finite[0], color="#4477aa", lw=3)
        st = f["stats"][name][()]
        for val, lab, ls in ((st[0], "mean", "-"), (st[2], "p50", "--"), (st[3], "p90", "-."),
                             (st[4], "p99", ":")):
            if np.isfinite(val):
                ax.axvline(val, color="k", ls=ls, lw=1, label=lab)
        extra = f", {n_inf} inf" if n_inf else ""
        ax.set_title(f"{name}{extra}", fontsize=9)
        ax.set_xlabel(f"[{units}]", fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(order):]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="upper right", fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_envelope(f, path, title):
    e = f["envelope"]
    t = e["t_s"][()]
    if t.size == 0:
        return False
    fig, ax = plt.subplots(figsize=(10, 4.5))
    ax.fill_between(t, e["p_min_deg_s"][()], e["p_max_deg_s"][()], color="#bbccee",
                    label="min-max over runs", step=None)
    ax.fill_between(t, e["p_p05_deg_s"][()], e["p_p95_deg_s"][()], color="#6699cc",
                    label="p05-p95")
    ax.plot(t, e["p_p50_deg_s"][()], color="#004488", lw=1.2, label="median")
    ax.plot(t, e["p_mean_deg_s"][()], color="#ddaa33", lw=1.0, ls="--", label="mean")
    ax.plot(t, e["p_ref_deg_s"][()], color="k", lw=1.0, label="p_ref")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("p [deg/s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=3)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return True


METRIC_ORDER = ["rms_err_deg_s", "max_err_deg_s", "max_err_settled_deg_s", "settle_worst_s",
                "untracked_windows", "saturated_s", "max_tef_deg", "max_lef_deg", "max_p_deg_s",
                "clamped_lookups", "bad_cell_lookups", "diverged"]


def main():
    ap = argparse.ArgumentParser(description="Histograms of the per-run metrics and the p(t) "
                                 "envelope of a saw-sim mc HDF5 file.")
    ap.add_argument("file", help="saw-sim mc output (HDF5)")
    ap.add_argument("-o", "--outdir", default=".", help="folder for the PNG files [default .]")
    a = ap.parse_args()
    try:
        f = h5py.File(a.file, "r")
    except OSError as exc:
        print(f"plot_mc.py: {a.file}: cannot open: {exc}", file=sys.stderr)
        return 2
    with f:
        schema = attr_text(f.attrs.get("schema", ""))
        if schema != "saw-mc 1":
            print(f"plot_mc.py: {a.file}: not a saw-sim mc file (schema '{schema}')",
                  file=sys.stderr)
            return 2
        os.makedirs(a.outdir, exist_ok=True)
        stem = os.path.splitext(os.path.basename(a.file))[0]
        title = (f"{attr_text(f.attrs['scenario_path'])}: {int(f.attrs['n_ok'])}/"
                 f"{int(f.attrs['runs'])} runs, strategy {attr_text(f.attrs['strategy'])}, "
                 f"W20 {float(f.attrs['w20_m_s']):.3g} m/s, seed {int(f.attrs['seed'])}")
        hist = os.path.join(a.outdir, stem + "_hist.png")
        plot_hist(f, hist, title)
        print(hist)
        env = os.path.join(a.outdir, stem + "_envelope.png")
        if plot_envelope(f, env, title):
            print(env)
    return 0


if __name__ == "__main__":
    sys.exit(main())
