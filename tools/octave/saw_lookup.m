function y = saw_lookup (t, tef_deg, lef_deg, alpha_deg, speed_m_s, varargin)
  % SAW_LOOKUP  Multilinear interpolation of every output of a saw table.
  %   y = saw_lookup(t, tef_deg, lef_deg, alpha_deg, speed_m_s)
  %   y = saw_lookup(t, tef_deg, lef_deg, alpha_deg, speed_m_s, 'refuse')
  % t is a handle from saw_table(path). The four inputs [deg, deg, deg, m/s] are arrays of
  % one size (or scalars, repeated). y is a struct with one field per output (lift,
  % rolling_moment, ..., Cl_p; t.outputs, t.units), each an array of that size, and flags
  % (int32: bits 0-3 clamped on tef/lef/alpha/speed, bit 8 a non-converged corner whose
  % outputs are NaN). Off the grid a point is clamped and flagged, or with 'refuse' an
  % error. The numbers are those of `saw-sim lookup`, bit for bit.
  try
    y = saw_table (t, 'lookup', tef_deg, lef_deg, alpha_deg, speed_m_s, varargin{:});
  catch e
    error (e.identifier, '%s', regexprep (e.message, '^saw_table: ', 'saw_lookup: '));
  end
end
