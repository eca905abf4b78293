function bench_saw ()
  % BENCH_SAW  Benchmark of the MATLAB/Octave interface (make bench): saw_lookup of 10^6
  % random points (one call, all 18 outputs); the call overhead of a one-point batch,
  % through saw_lookup (the .m wrapper) and through the saw_table MEX file itself; and
  % aerobeamsaw per call at a repeated point (one cold-start solve each) against the same
  % solve's cost inside the library. CPU time, best of a few repeats.
  tab = getenv ('SAW_DEFAULT_TABLE');
  if (isempty (tab))
    tab = 'tables/default.h5';
  end
  t = saw_table (tab);
  n = 1e6;
  rand ('state', 1);
  names = fieldnames (t.axes);
  P = cell (1, 4);
  for a = 1:4
    v = t.axes.(names{a});
    P{a} = v(1) + (v(end) - v(1)) * rand (n, 1);
  end
  y = saw_lookup (t, P{:});
  best = inf;
  for r = 1:5
    c0 = cputime ();
    y = saw_lookup (t, P{:});
    best = min (best, cputime () - c0);
  end
  printf ('bench_saw.m: Octave %s, table %s, kernel %s\n', version (), tab, t.kernel);
  printf ('saw_lookup, 10^6 random points, all 18 outputs: %7.1f ns per point (%.3f s)\n', best / n * 1e9, best);
  reps = 20000;
  one = {P{1}(1), P{2}(1), P{3}(1), P{4}(1)};
  c0 = cputime ();
  for r = 1:reps
    y = saw_lookup (t, one{:});
  end
  w = (cputime () - c0) / reps;
  c0 = cputime ();
  for r = 1:reps
    y = saw_table (t, 'lookup', one{:});
  end
  m = (cputime () - c0) / reps;
  printf ('call overhead per batch (one point): saw_lookup %.1f us, saw_table MEX directly %.1f us\n', ...
          w * 1e6, m * 1e6);
  cfg = 'tables/default.ini';
  aerobeamsaw (5, 0, 2, 50, cfg); % model built and the (5, 0) sections factored: cached
  reps = 500;
  c0 = cputime ();
  for r = 1:reps
    L = aerobeamsaw (5, 0, 2, 50, cfg);
  end
  a1 = (cputime () - c0) / reps;
  V = 50 * ones (reps, 1);
  c0 = cputime ();
  L = aerobeamsaw (5, 0, 2, V, cfg);
  av = (cputime () - c0) / reps;
  printf ('aerobeamsaw at a repeated point: %.1f us per call, %.1f us per point in one vectorised call\n', ...
          a1 * 1e6, av * 1e6);
  saw_table (t, 'close');
end
