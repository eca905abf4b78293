"""numpy arrays in and out of saw's batch functions: real inputs broadcast against each
other (numpy's rules), passed to C as contiguous float64 with a stride per input (0 for a
single value, which is then never copied); outputs allocated here, one row per output."""

import ctypes

import numpy as np


def real_array(name, x):
    """x as a float64 array; integers, booleans and floats of any width are accepted,
    complex, strings and objects refused with TypeError."""
    a = np.asarray(x)
    if a.dtype.kind not in "biuf":
        raise TypeError("%s: expected real numbers, got an array of dtype %s" % (name, a.dtype))
    return a.astype(np.float64, copy=False)


def broadcast_inputs(names, values):
    """(shape, arrays, strides): the broadcast shape, one contiguous float64 array per input
    (length 1 for an input of one element), and the strides (in elements) that C steps
    each by (0 or 1)."""
    arrs = [real_array(n, v) for n, v in zip(names, values)]
    try:
        shape = np.broadcast_shapes(*(a.shape for a in arrs))
    except ValueError:
        raise ValueError("%s: shapes %s do not broadcast together"
                         % (", ".join(names), ", ".join(str(a.shape) for a in arrs))) from None
    flat, strides = [], []
    for a in arrs:
        if a.size == 1:
            flat.append(np.ascontiguousarray(a.reshape(1)))
            strides.append(0)
        else:
            flat.append(np.ascontiguousarray(np.broadcast_to(a, shape)).reshape(-1))
            strides.append(1)
    return shape, flat, strides


def pointers(arrays):
    """A C array of void pointers to the arrays' data (None stays NULL)."""
    return (ctypes.c_void_p * len(arrays))(*[None if a is None else a.ctypes.data for a in arrays])


def sizes(values):
    return (ctypes.c_size_t * len(values))(*values)


def index_text(shape, i):
    """The index of flat element i of an array of this shape, for messages (None for a
    single point given as scalars: the message names its values already)."""
    if len(shape) == 0:
        return None
    if len(shape) == 1:
        return "index %d" % i
    return "index %s" % (tuple(int(k) for k in np.unravel_index(i, shape)),)
