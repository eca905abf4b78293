function paper_fig6 (table, cfg, n)
  % PAPER_FIG6  The paper's Fig. 6 usage of the aeroelastic solver from MATLAB/Simulink, in
  % Octave: a loop over inputs u = (TEF, LEF, alpha, V) calling y = aerobeamsaw(u(1), u(2),
  % u(3), u(4)) once per point, as the Simulink MATLAB Function block does at every step,
  % and the same points through the table (saw_lookup), side by side, with the time per
  % call of each. Run from the repository root after `make octave`:
  %   octave --eval "addpath('build/octave', 'tools/octave'); paper_fig6"
  % table, cfg: the table and the wing config it was made from (defaults
  % tables/default.h5, tables/default.ini); n: the number of points (12).
  if (nargin < 1), table = 'tables/default.h5'; end
  if (nargin < 2), cfg = 'tables/default.ini'; end
  if (nargin < 3), n = 12; end
  % The inputs along a manoeuvre: the speed from 40 to 72 m/s (the paper's Fig. 7 range),
  % alpha falling as the speed grows (trim), both surfaces swinging through their range.
  k = (0:n-1)' / max (n - 1, 1);
  V = 40 + 32 * k;
  alpha = 6 * (40 ./ V) .^ 2 - 1;
  TEF = 8 * sin (2 * pi * k);
  LEF = -6 * cos (2 * pi * k);

  t = saw_table (table, 'config', cfg);   % refused if stale for cfg
  aerobeamsaw (0, 0, 2, 40, cfg);         % builds and caches the wing model (not timed)
  printf ('%6s %6s %6s %6s | %12s %12s %9s | %12s %12s\n', 'TEF', 'LEF', 'alpha', 'V', ...
          'aerobeamsaw', 'saw_lookup', 'diff %', 'M direct', 'M table');
  printf ('%6s %6s %6s %6s | %12s %12s %9s | %12s %12s\n', 'deg', 'deg', 'deg', 'm/s', ...
          'lift N', 'lift N', '', 'N m', 'N m');
  td = zeros (n, 1);
  tt = zeros (n, 1);
  for i = 1:n
    u = [TEF(i) LEF(i) alpha(i) V(i)];
    tic;
    [y, M] = aerobeamsaw (u(1), u(2), u(3), u(4), cfg);   % the paper's call
    td(i) = toc;
    tic;
    s = saw_lookup (t, u(1), u(2), u(3), u(4));            % the same through the table
    tt(i) = toc;
    printf ('%6.2f %6.2f %6.2f %6.2f | %12.4f %12.4f %9.4f | %12.4f %12.4f\n', u, y, s.lift, ...
            100 * (s.lift - y) / abs (y), M, s.rolling_moment);
  end
  tic;
  yv = aerobeamsaw (TEF, LEF, alpha, V, cfg);
  tdv = toc;
  tic;
  sv = saw_lookup (t, TEF, LEF, alpha, V);
  ttv = toc;
  saw_table (t, 'close');
  printf ('per call, median of %d: aerobeamsaw %.3g ms (a direct nonlinear solve), saw_lookup %.3g ms\n', ...
          n, 1e3 * median (td), 1e3 * median (tt));
  printf ('one vectorised call over the %d points: aerobeamsaw %.3g ms, saw_lookup %.3g ms\n', ...
          n, 1e3 * tdv, 1e3 * ttv);
  printf ('largest lift difference table - direct: %.4f %% of the direct value\n', ...
          100 * max (abs (sv.lift - yv) ./ abs (yv)));
end
