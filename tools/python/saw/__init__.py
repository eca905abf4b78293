"""saw from Python: the tables' fast interpolation, direct aeroelastic solves, closed-loop
runs and Monte Carlo batches, over saw's shared libraries (ctypes; numpy in and out).

    import saw
    t = saw.Table("tables/default.h5")
    y = t.lookup(tef_deg, lef_deg, alpha_deg, speed_m_s)     # dict of arrays + 'flags'
    w = saw.Wing("tables/default.ini")
    r = w.solve(5, 0, 2, 50)                                 # as `saw-gen solve`
    s = w.speeds(2.0); m = w.modes()
    tr = saw.run(t, "tables/paper.ini", strategy="allocate") # structured array
    st = saw.mc(t, "tables/paper.ini", runs=200, turbulence="moderate")

Every saw error is raised as a saw.SawError subclass (InvalidError, DomainError, FileError,
HDF5Error, NoConvergenceError, ...) carrying saw's one-line message. docs/bindings.md has
the whole interface.
"""

from ._lib import (DomainError, FileError, HDF5Error, InvalidError, Interrupted,
                   NoConvergenceError, NoMemoryError, SawError, SingularError)
from ._table import FLAG_BADCELL, FLAG_CLAMPED, Table
from ._wing import STATUS_NAMES, Wing
from ._flight import TRACE_DTYPE, Flight, mc, run

__all__ = ["Table", "Wing", "Flight", "run", "mc", "SawError", "InvalidError", "DomainError",
           "FileError", "HDF5Error", "NoConvergenceError", "NoMemoryError", "SingularError",
           "Interrupted", "FLAG_CLAMPED", "FLAG_BADCELL", "STATUS_NAMES", "TRACE_DTYPE"]
