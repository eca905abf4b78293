"""Benchmark (make bench): saw.Table.lookup of 10^6 random points, all 18 outputs, against
scipy.interpolate.RegularGridInterpolator on the same table with the 18 outputs stacked in
one call (its fastest use: one interpolator, one call, a (n, 18) result), in one run; and
the Python call overhead of a one-point lookup. Process CPU time, best of a few repeats
(the machine is shared); each repeat allocates its outputs as a user's call does."""

import os
import time

import numpy as np

import saw

N = 10 ** 6


def best(f, repeats):
    t = []
    for _ in range(repeats):
        t0 = time.process_time()
        r = f()
        t.append(time.process_time() - t0)
        del r
    return min(t)


def main():
    path = os.environ.get("SAW_DEFAULT_TABLE", "tables/default.h5")
    t = saw.Table(path)
    rng = np.random.default_rng(1)
    pts = [rng.uniform(v[0], v[-1], N) for v in t.axes.values()]
    print("bench_lookup.py: %d cores online, load average %.2f; table %s (%d nodes), kernel %s"
          % (os.cpu_count(), os.getloadavg()[0], path, t.nodes, t.kernel))
    t.lookup(*pts)  # first touch of the table and of output-sized memory
    ts = best(lambda: t.lookup(*pts), 5)
    try:
        import h5py
        from scipy.interpolate import RegularGridInterpolator
    except ImportError as e:
        print("scipy comparison SKIPPED (%s)" % e)
        ts_sp = None
    else:
        with h5py.File(path, "r") as f:
            axes = [f[a][:] for a in t.axes]
            values = np.stack([f[k][:] for k in t.outputs], axis=-1)
        rgi = RegularGridInterpolator(axes, values)
        X = np.stack(pts, axis=-1)
        ts_sp = best(lambda: rgi(X), 2)
        y, z = t.lookup(*pts), rgi(X)
        scale = np.abs(values).reshape(-1, len(t.outputs)).max(axis=0)
        dev = max(np.max(np.abs(z[:, k] - y[name])) / scale[k] for k, name in enumerate(t.outputs))
    one = [np.array([p[0]]) for p in pts]
    reps = 20000
    t0 = time.process_time()
    for _ in range(reps):
        t.lookup(*one)
    t1 = (time.process_time() - t0) / reps
    print("saw.Table.lookup, 10^6 random points, all 18 outputs:  %7.1f ns per point (%.3f s)" % (ts / N * 1e9, ts))
    if ts_sp is not None:
        print("scipy RegularGridInterpolator, 18 outputs stacked:     %7.1f ns per point (%.3f s)"
              % (ts_sp / N * 1e9, ts_sp))
        print("ratio scipy / saw: %.1fx faster (target >= 20); largest difference %.1e of an output's range"
              % (ts_sp / ts, dev))
    print("Python call overhead, one-point lookup (dict of 19 arrays): %.1f us per call" % (t1 * 1e6))
    t.close()


if __name__ == "__main__":
    main()
