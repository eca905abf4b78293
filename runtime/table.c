/*
 * table.c -- the aeroelastic table (DESIGN.md §6-§7, issue 6): the validating HDF5 loader
 * and multilinear interpolation over TEF x LEF x alpha x V.
 *
 * Load: every check runs before the table is handed out (schema version, axes strictly
 * increasing and made dimension scales, every dataset present with the axes' lengths and
 * its scales attached, values finite wherever the status says converged, optional config
 * hash). The file's per-output 4-D arrays are repacked node-major, SAW_TABLE_NOUT doubles
 * per node, so the 16 corners of a cell are 16 records (8 contiguous pairs along speed).
 *
 * Interpolation: tensor-product linear interpolation (multilinear) in the cell that
 * brackets the query; with t_a in [0,1] the position in the cell along axis a,
 *   f(x) = sum over the 16 corners c of  prod_a (c_a ? t_a : 1 - t_a) * f(corner c).
 * The corner offsets are the same for every cell, so they are computed once per table;
 * the 16 weights once per query; the inner loop (all outputs of one corner) vectorises.
 * Every output of a non-converged node is NaN, and 0 * NaN = NaN, so a query whose cell has
 * such a corner yields NaN in every output whatever its weights: one isnan() reports it.
 */
#include "saw/table.h"

#include "saw/config.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>

#include <hdf5.h>
#include <hdf5_hl.h>

/* ---------------------------------------------------------------------------------------
 * Schema: the output columns, in node-record order (see the enum in saw/table.h).
 * ------------------------------------------------------------------------------------- */
static const saw_table_column columns[SAW_TABLE_NOUT] = {
    {"lift", "N", "semi-wing lift (total upward aerodynamic force of the right wing)"},
    {"rolling_moment", "N m",
     "semi-wing rolling moment M about the body x axis through the root, + for upward lift"},
    {"pitching_moment", "N m", "semi-wing pitching moment about the root EA point, + nose up"},
    {"tip_deflection", "m", "tip bending deflection of the elastic axis, + up"},
    {"tip_twist", "deg", "tip streamwise twist theta cos(sweep) - w' sin(sweep), + nose up"},
    {"dM_dtef", "N m/rad", "dM/d(delta_TE) of the semi-wing, elastic (converged tangent)"},
    {"dM_dlef", "N m/rad", "dM/d(delta_LE) of the semi-wing, elastic (converged tangent)"},
    {"dM_dp", "N m s/rad", "dM/dp of the semi-wing (p > 0 adds p y / V on the right wing)"},
    {"dlift_dalpha", "N/rad", "dlift/dalpha of the semi-wing, elastic"},
    {"dM_dalpha", "N m/rad", "dM/dalpha of the semi-wing, elastic"},
    {"dlift_dtef", "N/rad", "dlift/d(delta_TE) of the semi-wing, elastic"},
    {"dlift_dlef", "N/rad", "dlift/d(delta_LE) of the semi-wing, elastic"},
    {"L_dtef", "1/s^2",
     "Table I L_delta_TE = (dL/d delta_TE)/Ixx per rad, antisymmetric TE deflection "
     "(left +delta, right -delta): 2 dM_dtef / Ixx"},
    {"L_dlef", "1/s^2",
     "Table I L_delta_LE = (dL/d delta_LE)/Ixx per rad, antisymmetric LE deflection: "
     "2 dM_dlef / Ixx"},
    {"L_p", "1/s", "Table I roll damping L_p = (dL/dp)/Ixx = -2 dM_dp / Ixx"},
    {"Cl_dtef", "1/rad", "rolling-moment coefficient derivative 2 dM_dtef / (q S b)"},
    {"Cl_dlef", "1/rad", "rolling-moment coefficient derivative 2 dM_dlef / (q S b)"},
    {"Cl_p", "1/rad",
     "roll damping coefficient per p b/(2V): -2 dM_dp (2V/b) / (q S b) (the paper's Table I "
     "uses p b / V: its Clp is half of this)"},
};

const saw_table_column *saw_table_columns(void) { return columns; }

const char *const saw_table_axis_names[SAW_TABLE_NAXES] = {"tef_deg", "lef_deg", "alpha_deg",
                                                           "speed_m_s"};

/* ---------------------------------------------------------------------------------------
 * The loaded table
 * ------------------------------------------------------------------------------------- */
typedef struct attr {
    char *name;
    char *str;  /* string value, or NULL for a numeric attribute */
    double num; /* numeric value (NaN for a string) */
} attr;

/* What the interpolation needs of one axis, packed together (one cache line per axis). */
typedef struct axis_info {
    const double *v; /* breakpoints (= the table's ax[a]) */
    double lo, hi;   /* first and last breakpoint */
    double inv_h;    /* 1 / step if uniform */
    int n;           /* breakpoints */
    int ncell;       /* cells: max(n - 1, 1) */
    int uniform;     /* 1 if equally spaced (to 1e-9 of the step) */
} axis_info;

struct saw_table {
    axis_info ai[SAW_TABLE_NAXES];   /* per-axis interpolation data */
    int n[SAW_TABLE_NAXES];          /* breakpoints per axis */
    double *ax[SAW_TABLE_NAXES];     /* breakpoints */
    int uniform[SAW_TABLE_NAXES];    /* 1 if equally spaced (to round-off) */
    double x0[SAW_TABLE_NAXES];      /* first breakpoint */
    double inv_h[SAW_TABLE_NAXES];   /* 1 / uniform step */
    int ncell[SAW_TABLE_NAXES];      /* cells per axis: max(n - 1, 1) */
    long off[16];                    /* [doubles] offset of corner c from the cell's first;
                                        bit 3 tef, bit 2 lef, bit 1 alpha, bit 0 speed */
    size_t nodes;                    /* product of n */
    double *data;                    /* node-major records: data[node*NOUT + k] */
    size_t data_bytes;               /* allocation size of data */
    int32_t *status;                 /* per node */
    int32_t *iterations;             /* per node */
    attr *attrs;                     /* root attributes */
    int nattrs;
    /* Interpolation instance for this CPU's vector ISA (chosen at load). */
    int (*interp)(const saw_table *, saw_table_cursor *, const double *, double *);
    const char *kernel_name; /* "avx512f", "avx2" or "sse2" */
};

/* node(it, il, ia, iv) = ((it*n_lef + il)*n_alpha + ia)*n_speed + iv */
static inline size_t node_index(const saw_table *t, int it, int il, int ia, int iv)
{
    return (((size_t)it * (size_t)t->n[1] + (size_t)il) * (size_t)t->n[2] + (size_t)ia) *
               (size_t)t->n[3] +
           (size_t)iv;
}

void saw_table_free(saw_table *t)
{
    if (!t)
        return;
    for (int a = 0; a < SAW_TABLE_NAXES; a++) {
        free(t->ax[a]);
    }
    free(t->data);
    free(t->status);
    free(t->iterations);
    for (int i = 0; i < t->nattrs; i++) {
        free(t->attrs[i].name);
        free(t->attrs[i].str);
    }
    free(t->attrs);
    free(t);
}

int saw_table_axis_len(const saw_table *t, int axis)
{
    return axis >= 0 && axis < SAW_TABLE_NAXES ? t->n[axis] : 0;
}
const double *saw_table_axis(const saw_table *t, int axis)
{
    return axis >= 0 && axis < SAW_TABLE_NAXES ? t->ax[axis] : NULL;
}
const double *saw_table_data(const saw_table *t) { return t->data; }
const char *const saw_table_axis_units[SAW_TABLE_NAXES] = {"deg", "deg", "deg", "m/s"};
int saw_table_axis_uniform(const saw_table *t, int axis)
{
    return axis >= 0 && axis < SAW_TABLE_NAXES ? t->uniform[axis] : 0;
}
int saw_table_attr_count(const saw_table *t) { return t->nattrs; }
const char *saw_table_attr_name(const saw_table *t, int i)
{
    return i >= 0 && i < t->nattrs ? t->attrs[i].name : NULL;
}
long saw_table_nodes(const saw_table *t) { return (long)t->nodes; }
const int32_t *saw_table_status(const saw_table *t) { return t->status; }
const int32_t *saw_table_iterations(const saw_table *t) { return t->iterations; }

const char *saw_table_attr(const saw_table *t, const char *name)
{
    for (int i = 0; i < t->nattrs; i++)
        if (!strcmp(t->attrs[i].name, name))
            return t->attrs[i].str;
    return NULL;
}

double saw_table_attr_num(const saw_table *t, const char *name)
{
    for (int i = 0; i < t->nattrs; i++)
        if (!strcmp(t->attrs[i].name, name))
            return t->attrs[i].str ? NAN : t->attrs[i].num;
    return NAN;
}

/* ---------------------------------------------------------------------------------------
 * Loader
 * ------------------------------------------------------------------------------------- */

/* Innermost (most specific) message of HDF5's error stack, then clear the stack. */
static herr_t walk_first(unsigned n, const H5E_error2_t *e, void *ctx)
{
    if (n == 0 && e->desc)
        snprintf((char *)ctx, 160, "%s", e->desc);
    return 0;
}

static const char *h5_reason(char buf[160])
{
    buf[0] = '\0';
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, walk_first, buf);
    H5Eclear2(H5E_DEFAULT);
    if (!buf[0])
        snprintf(buf, 160, "HDF5 error");
    return buf;
}

typedef struct loader {
    const char *path;
    hid_t file;
    hid_t axis[SAW_TABLE_NAXES];
    saw_table *t;
    saw_error *err;
    char why[160];
    int failed; /* an attribute callback set err */
} loader;

static char *dup_str(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d)
        memcpy(d, s, n);
    return d;
}

/* A numeric file type HDF5 can convert safely: 1/2/4/8 bytes and bit fields inside them.
 * HDF5 1.10 trusts a corrupt precision or offset and over-reads in its conversion
 * (H5T__bit_copy from H5T__conv_i_f, found by tests/fuzz/fuzz_table), so refuse the type
 * before any read that converts it. */
static int sane_numeric_type(hid_t ft)
{
    H5T_class_t cls = H5Tget_class(ft);
    size_t size = H5Tget_size(ft), prec = H5Tget_precision(ft);
    int off = H5Tget_offset(ft);
    if ((cls != H5T_INTEGER && cls != H5T_FLOAT) || !(size == 1 || size == 2 || size == 4 ||
                                                      size == 8))
        return 0;
    if (prec == 0 || off < 0 || prec + (size_t)off > 8 * size)
        return 0;
    if (cls == H5T_FLOAT) {
        size_t spos, epos, esize, mpos, msize;
        if (H5Tget_fields(ft, &spos, &epos, &esize, &mpos, &msize) < 0)
            return 0;
        if (spos >= prec || epos + esize > prec || mpos + msize > prec || esize == 0 ||
            esize > 32 || msize == 0 || msize > 64 || H5Tget_ebias(ft) > ((size_t)1 << esize))
            return 0;
    }
    return 1;
}

/* Read one root attribute: strings (fixed or variable length) and numeric scalars. Other
 * kinds are ignored (a newer generator may add them). */
static herr_t read_attr(hid_t loc, const char *name, const H5A_info_t *info, void *ctx)
{
    (void)info;
    loader *L = ctx;
    saw_table *t = L->t;
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a < 0)
        return 0;
    hid_t ft = H5Aget_type(a), sp = H5Aget_space(a);
    H5T_class_t cls = H5Tget_class(ft);
    hssize_t npts = H5Sget_simple_extent_npoints(sp);
    char *str = NULL;
    double num = NAN;
    int have = 0;
    if (cls == H5T_STRING && npts == 1) {
        if (H5Tis_variable_str(ft) > 0) {
            hid_t mt = H5Tcopy(H5T_C_S1);
            H5Tset_size(mt, H5T_VARIABLE);
            H5Tset_cset(mt, H5Tget_cset(ft));
            char *p = NULL;
            if (H5Aread(a, mt, &p) >= 0) {
                str = dup_str(p ? p : "");
                have = str != NULL;
                H5free_memory(p);
            }
            H5Tclose(mt);
        } else {
            size_t n = H5Tget_size(ft);
            hid_t mt = H5Tcopy(H5T_C_S1);
            H5Tset_size(mt, n + 1);
            H5Tset_strpad(mt, H5T_STR_NULLTERM);
            str = calloc(n + 2, 1);
            if (str && H5Aread(a, mt, str) >= 0)
                have = 1;
            H5Tclose(mt);
        }
    } else if ((cls == H5T_INTEGER || cls == H5T_FLOAT) && npts == 1 && sane_numeric_type(ft)) {
        have = H5Aread(a, H5T_NATIVE_DOUBLE, &num) >= 0;
    }
    H5Sclose(sp);
    H5Tclose(ft);
    H5Aclose(a);
    if (!have) {
        free(str);
        H5Eclear2(H5E_DEFAULT);
        return 0;
    }
    attr *na = realloc(t->attrs, (size_t)(t->nattrs + 1) * sizeof *na);
    char *nm = dup_str(name);
    if (!na || !nm) {
        if (na)
            t->attrs = na;
        free(nm);
        free(str);
        saw_error_set(L->err, SAW_E_NOMEM, "%s: out of memory reading attributes", L->path);
        L->failed = 1;
        return -1;
    }
    t->attrs = na;
    t->attrs[t->nattrs++] = (attr){nm, str, str ? NAN : num};
    return 0;
}

/* Open a dataset, check rank/shape/class; returns the id or sets err. */
static hid_t open_dataset(loader *L, const char *name, int rank, const hsize_t *dims,
                          H5T_class_t want)
{
    if (H5Lexists(L->file, name, H5P_DEFAULT) <= 0) {
        H5Eclear2(H5E_DEFAULT);
        saw_error_set(L->err, SAW_E_HDF5, "%s: not a complete saw table: dataset '%s' missing",
                      L->path, name);
        return -1;
    }
    hid_t d = H5Dopen2(L->file, name, H5P_DEFAULT);
    if (d < 0) {
        saw_error_set(L->err, SAW_E_HDF5, "%s: cannot open dataset '%s': %s", L->path, name,
                      h5_reason(L->why));
        return -1;
    }
    hid_t sp = H5Dget_space(d), ty = H5Dget_type(d);
    int r = H5Sget_simple_extent_ndims(sp);
    hsize_t got[4] = {0, 0, 0, 0};
    int ok = r == rank;
    if (ok)
        H5Sget_simple_extent_dims(sp, got, NULL);
    for (int k = 0; ok && k < rank; k++)
        ok = dims ? got[k] == dims[k] : got[k] >= 1;
    H5T_class_t cls = H5Tget_class(ty);
    if (!sane_numeric_type(ty))
        cls = H5T_NO_CLASS; /* refused below as not the expected values */
    H5Sclose(sp);
    H5Tclose(ty);
    if (!ok) {
        if (rank == 4 && r == 4)
            saw_error_set(L->err, SAW_E_HDF5,
                          "%s: dataset '%s': shape %llux%llux%llux%llu, expected the axes' "
                          "lengths %llux%llux%llux%llu",
                          L->path, name, (unsigned long long)got[0], (unsigned long long)got[1],
                          (unsigned long long)got[2], (unsigned long long)got[3],
                          (unsigned long long)dims[0], (unsigned long long)dims[1],
                          (unsigned long long)dims[2], (unsigned long long)dims[3]);
        else
            saw_error_set(L->err, SAW_E_HDF5, "%s: dataset '%s': rank %d, expected %d%s",
                          L->path, name, r, rank, rank == 1 ? " with at least one point" : "");
        H5Dclose(d);
        return -1;
    }
    if (cls != want) {
        saw_error_set(L->err, SAW_E_HDF5, "%s: dataset '%s': expected %s values", L->path, name,
                      want == H5T_FLOAT ? "floating-point" : "integer");
        H5Dclose(d);
        return -1;
    }
    return d;
}

/* Axes equally spaced to round-off get O(1) bracketing. */
static int detect_uniform(const double *v, int n, double *inv_h)
{
    if (n < 3) {
        *inv_h = n == 2 ? 1.0 / (v[1] - v[0]) : 0.0;
        return n == 2;
    }
    double h = (v[n - 1] - v[0]) / (double)(n - 1);
    double tol = 1e-9 * h;
    for (int i = 1; i < n - 1; i++)
        if (fabs(v[i] - (v[0] + (double)i * h)) > tol)
            return 0;
    *inv_h = 1.0 / h;
    return 1;
}

static int load_axes(loader *L)
{
    saw_table *t = L->t;
    for (int a = 0; a < SAW_TABLE_NAXES; a++) {
        const char *nm = saw_table_axis_names[a];
        hid_t d = open_dataset(L, nm, 1, NULL, H5T_FLOAT);
        if (d < 0)
            return L->err->code;
        L->axis[a] = d;
        hid_t sp = H5Dget_space(d);
        hsize_t n = 0;
        H5Sget_simple_extent_dims(sp, &n, NULL);
        H5Sclose(sp);
        if (n > (1u << 20))
            return saw_error_set(L->err, SAW_E_HDF5, "%s: axis '%s': %llu points, too many",
                                 L->path, nm, (unsigned long long)n);
        t->n[a] = (int)n;
        t->ax[a] = malloc(n * sizeof(double));
        if (!t->ax[a])
            return saw_error_set(L->err, SAW_E_NOMEM, "%s: out of memory", L->path);
        if (H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, t->ax[a]) < 0)
            return saw_error_set(L->err, SAW_E_HDF5, "%s: cannot read axis '%s': %s", L->path,
                                 nm, h5_reason(L->why));
        if (H5DSis_scale(d) <= 0) {
            H5Eclear2(H5E_DEFAULT);
            return saw_error_set(L->err, SAW_E_HDF5, "%s: axis '%s' is not a dimension scale",
                                 L->path, nm);
        }
        const double *v = t->ax[a];
        for (int i = 0; i < (int)n; i++) {
            if (!isfinite(v[i]))
                return saw_error_set(L->err, SAW_E_HDF5, "%s: axis '%s'[%d]: not finite",
                                     L->path, nm, i);
            if (i > 0 && !(v[i] > v[i - 1]))
                return saw_error_set(L->err, SAW_E_HDF5,
                                     "%s: axis '%s': not strictly increasing at index %d "
                                     "(%.17g after %.17g)",
                                     L->path, nm, i, v[i], v[i - 1]);
        }
        t->x0[a] = v[0];
        t->uniform[a] = detect_uniform(v, (int)n, &t->inv_h[a]);
        t->ncell[a] = n > 1 ? (int)n - 1 : 1;
        t->ai[a] = (axis_info){v, v[0], v[n - 1], t->inv_h[a], (int)n, t->ncell[a],
                               t->uniform[a]};
    }
    return SAW_OK;
}

static int check_scales(loader *L, hid_t d, const char *name)
{
    for (unsigned a = 0; a < SAW_TABLE_NAXES; a++) {
        if (H5DSis_attached(d, L->axis[a], a) <= 0) {
            H5Eclear2(H5E_DEFAULT);
            return saw_error_set(L->err, SAW_E_HDF5,
                                 "%s: dataset '%s': dimension %u has no '%s' scale attached",
                                 L->path, name, a, saw_table_axis_names[a]);
        }
    }
    return SAW_OK;
}

static int load_grid_data(loader *L)
{
    saw_table *t = L->t;
    hsize_t dims[4];
    size_t nn = 1;
    for (int a = 0; a < SAW_TABLE_NAXES; a++) {
        dims[a] = (hsize_t)t->n[a];
        nn *= (size_t)t->n[a];
    }
    if (nn > ((size_t)1 << 28))
        return saw_error_set(L->err, SAW_E_HDF5, "%s: %zu grid nodes, too many", L->path, nn);
    t->nodes = nn;
    /* Records are 144 B; the whole array is tens of MB for the default grid: ask for
     * transparent huge pages so a random query's 16 corners cost fewer TLB misses. */
    size_t bytes = nn * SAW_TABLE_NOUT * sizeof(double);
    size_t align = (size_t)2 << 20;
    size_t alloc = (bytes + align - 1) / align * align;
    void *p = NULL;
    if (posix_memalign(&p, bytes >= align ? align : 64, alloc) != 0)
        return saw_error_set(L->err, SAW_E_NOMEM, "%s: out of memory (%zu nodes)", L->path, nn);
    t->data = p;
    t->data_bytes = alloc;
#ifdef MADV_HUGEPAGE
    if (bytes >= align)
        madvise(p, alloc, MADV_HUGEPAGE); /* advisory: failure only costs speed */
#endif
    t->status = malloc(nn * sizeof(int32_t));
    t->iterations = malloc(nn * sizeof(int32_t));
    double *col = malloc(nn * sizeof(double));
    if (!t->status || !t->iterations || !col) {
        free(col);
        return saw_error_set(L->err, SAW_E_NOMEM, "%s: out of memory (%zu nodes)", L->path, nn);
    }

    int rc = SAW_OK;
    const char *int_names[2] = {"status", "iterations"};
    int32_t *int_dst[2] = {t->status, t->iterations};
    for (int k = 0; k < 2 && rc == SAW_OK; k++) {
        hid_t d = open_dataset(L, int_names[k], 4, dims, H5T_INTEGER);
        if (d < 0) {
            rc = L->err->code;
            break;
        }
        rc = check_scales(L, d, int_names[k]);
        if (rc == SAW_OK &&
            H5Dread(d, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, int_dst[k]) < 0)
            rc = saw_error_set(L->err, SAW_E_HDF5, "%s: cannot read dataset '%s': %s", L->path,
                               int_names[k], h5_reason(L->why));
        H5Dclose(d);
    }
    for (size_t i = 0; rc == SAW_OK && i < nn; i++) {
        if (t->status[i] < 0 || t->status[i] > 3)
            rc = saw_error_set(L->err, SAW_E_HDF5,
                               "%s: dataset 'status' at node %zu: %d is not a status code "
                               "(0 converged .. 3 stalled)",
                               L->path, i, (int)t->status[i]);
        else if (t->iterations[i] < 0)
            rc = saw_error_set(L->err, SAW_E_HDF5, "%s: dataset 'iterations' at node %zu: %d < 0",
                               L->path, i, (int)t->iterations[i]);
    }

    for (int k = 0; k < SAW_TABLE_NOUT && rc == SAW_OK; k++) {
        const char *nm = columns[k].name;
        hid_t d = open_dataset(L, nm, 4, dims, H5T_FLOAT);
        if (d < 0) {
            rc = L->err->code;
            break;
        }
        rc = check_scales(L, d, nm);
        if (rc == SAW_OK && H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, col) < 0)
            rc = saw_error_set(L->err, SAW_E_HDF5, "%s: cannot read dataset '%s': %s", L->path,
                               nm, h5_reason(L->why));
        H5Dclose(d);
        for (size_t i = 0; rc == SAW_OK && i < nn; i++) {
            if (t->status[i] != 0) {
                t->data[i * SAW_TABLE_NOUT + (size_t)k] = NAN; /* the BADCELL invariant */
                continue;
            }
            if (!isfinite(col[i])) {
                size_t r = i;
                int iv = (int)(r % (size_t)t->n[3]);
                r /= (size_t)t->n[3];
                int ia = (int)(r % (size_t)t->n[2]);
                r /= (size_t)t->n[2];
                int il = (int)(r % (size_t)t->n[1]);
                int it = (int)(r / (size_t)t->n[1]);
                rc = saw_error_set(L->err, SAW_E_HDF5,
                                   "%s: dataset '%s' at tef %g, lef %g, alpha %g deg, V %g m/s: "
                                   "%g but status says converged",
                                   L->path, nm, t->ax[0][it], t->ax[1][il], t->ax[2][ia],
                                   t->ax[3][iv], col[i]);
                break;
            }
            t->data[i * SAW_TABLE_NOUT + (size_t)k] = col[i];
        }
    }
    free(col);
    return rc;
}

static int load_body(loader *L, const saw_table_load_options *o)
{
    saw_table *t = L->t;
    saw_error *err = L->err;
    if (H5Aiterate2(L->file, H5_INDEX_NAME, H5_ITER_INC, NULL, read_attr, L) < 0 || L->failed) {
        if (!L->failed)
            return saw_error_set(err, SAW_E_HDF5, "%s: cannot read root attributes: %s",
                                 L->path, h5_reason(L->why));
        return err->code;
    }
    double ver = saw_table_attr_num(t, "schema_version");
    if (isnan(ver))
        return saw_error_set(err, SAW_E_HDF5,
                             "%s: not a saw table: no numeric root attribute 'schema_version'",
                             L->path);
    if (ver != SAW_TABLE_SCHEMA_VERSION)
        return saw_error_set(err, SAW_E_HDF5,
                             "%s: table schema version %g is not known (this build reads %d)",
                             L->path, ver, SAW_TABLE_SCHEMA_VERSION);
    if (o && o->config_sha256) {
        const char *h = saw_table_attr(t, "config_sha256");
        if (!h)
            return saw_error_set(err, SAW_E_HDF5,
                                 "%s: table has no config_sha256 attribute; cannot check it "
                                 "against the config (regenerate with make tables)",
                                 L->path);
        if (strcmp(h, o->config_sha256) != 0)
            return saw_error_set(err, SAW_E_INVAL,
                                 "%s: table is stale: config hash differs (regenerate with make "
                                 "tables)",
                                 L->path);
    }
    int rc = load_axes(L);
    if (rc == SAW_OK)
        rc = load_grid_data(L);
    if (rc != SAW_OK)
        return rc;

    /* Corner offsets: constant strides of the node-major layout. An axis with a single
     * breakpoint has no upper corner: it points at the same node (weight 0 anyway). */
    long sv = t->n[3] > 1 ? 1 : 0;
    long sa = t->n[2] > 1 ? (long)t->n[3] : 0;
    long sl = t->n[1] > 1 ? (long)t->n[2] * t->n[3] : 0;
    long st = t->n[0] > 1 ? (long)t->n[1] * t->n[2] * t->n[3] : 0;
    for (int c = 0; c < 16; c++)
        t->off[c] = (((c >> 3) & 1) * st + ((c >> 2) & 1) * sl + ((c >> 1) & 1) * sa +
                     (c & 1) * sv) *
                    SAW_TABLE_NOUT;
    return SAW_OK;
}

static void pick_kernel(saw_table *t);

int saw_table_load(saw_table **out, const char *path, const saw_table_load_options *o,
                   saw_error *err)
{
    *out = NULL;
    struct stat st;
    if (stat(path, &st) != 0)
        return saw_error_set(err, SAW_E_IO, "%s: cannot open table: %s", path, strerror(errno));
    if (!S_ISREG(st.st_mode))
        return saw_error_set(err, SAW_E_IO, "%s: not a regular file", path);

    H5Eset_auto2(H5E_DEFAULT, NULL, NULL); /* failures become messages, not stack prints */
    loader L;
    memset(&L, 0, sizeof L);
    L.path = path;
    L.err = err;
    L.file = -1;
    for (int a = 0; a < SAW_TABLE_NAXES; a++)
        L.axis[a] = -1;
    htri_t is = H5Fis_hdf5(path);
    if (is <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return saw_error_set(err, SAW_E_HDF5,
                             "%s: not an HDF5 file (foreign, truncated or corrupt; %lld bytes)",
                             path, (long long)st.st_size);
    }
    L.file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (L.file < 0)
        return saw_error_set(err, SAW_E_HDF5, "%s: cannot open as HDF5 (truncated or corrupt?): %s",
                             path, h5_reason(L.why));
    L.t = calloc(1, sizeof *L.t);
    int rc = L.t ? load_body(&L, o)
                 : saw_error_set(err, SAW_E_NOMEM, "%s: out of memory", path);
    for (int a = 0; a < SAW_TABLE_NAXES; a++)
        if (L.axis[a] >= 0)
            H5Dclose(L.axis[a]);
    if (H5Fclose(L.file) < 0 && rc == SAW_OK)
        rc = saw_error_set(err, SAW_E_HDF5, "%s: cannot close: %s", path, h5_reason(L.why));
    if (rc != SAW_OK) {
        saw_table_free(L.t);
        return rc;
    }
    pick_kernel(L.t);
    *out = L.t;
    return SAW_OK;
}

/* ---------------------------------------------------------------------------------------
 * Interpolation
 * ------------------------------------------------------------------------------------- */
void saw_table_cursor_init(saw_table_cursor *c, int refuse)
{
    memset(c, 0, sizeof *c);
    c->refuse = refuse ? 1 : 0;
}

/* Bracket x (already inside [lo, hi]) on one axis: the cell i with v[i] <= x < v[i+1]
 * (the last cell for x = hi). Uniform axes: O(1) from the step, then one correction for
 * round-off; others: the remembered cell, its neighbours, else bisection. */
static inline __attribute__((always_inline)) int bracket(const axis_info *ax, double x, int last)
{
    const double *v = ax->v;
    const int nc = ax->ncell;
    int i;
    if (ax->n < 2)
        return 0;
    if (ax->uniform) {
        i = (int)((x - ax->lo) * ax->inv_h);
        i = i > nc - 1 ? nc - 1 : i;
        if (x < v[i] && i > 0)
            i--;
        else if (x >= v[i + 1] && i < nc - 1)
            i++;
        return i;
    }
    i = (unsigned)last < (unsigned)nc ? last : 0;
    if (x >= v[i]) {
        if (x < v[i + 1] || i == nc - 1)
            return i;
        if (i + 1 < nc && x < v[i + 2])
            return i + 1;
    } else if (i > 0 && x >= v[i - 1]) {
        return i - 1;
    }
    int lo = 0, hi = nc - 1; /* invariant: v[lo] <= x, answer in [lo, hi] */
    while (lo < hi) {
        int mid = (lo + hi + 1) / 2;
        if (v[mid] <= x)
            lo = mid;
        else
            hi = mid - 1;
    }
    return lo;
}

/* The 16-corner weighted sum over all outputs, one kernel per vector width (GCC vector
 * extensions): a record of 18 doubles is 8 + 8 + 2 (AVX-512: one zmm per 8) or
 * 4 + 4 + 4 + 4 + 2 (AVX2 / SSE2). The corners are summed into two independent partial sums
 * (even and odd corners) held in named variables, so they stay in registers and the adds do
 * not form one 16-long dependency chain; they are combined in a fixed order. Multiply-adds
 * are fused where the ISA has FMA (fp-contract in the instances below): results then differ
 * between ISAs by rounding only, and stay exact at the nodes (weights 0 and 1). */
_Static_assert(SAW_TABLE_NOUT == 18, "the kernels handle records of 18 doubles");
typedef double v8d __attribute__((vector_size(64)));
typedef double v4d __attribute__((vector_size(32)));
typedef double v2d __attribute__((vector_size(16)));

/* Macros, not functions: a vector passed by value would change the ABI between ISAs. */
#define LD(v, p) memcpy(&(v), (p), sizeof(v))
#define ST(p, v) memcpy((p), &(v), sizeof(v))

#define CORNER_SUM_8(base, off, w, out)                                                       \
    do {                                                                                      \
        v8d e0, e1, o0, o1, x0, x1;                                                           \
        v2d e2, o2, x2;                                                                       \
        const double *r_ = (base) + (off)[0];                                                 \
        LD(x0, r_), LD(x1, r_ + 8), LD(x2, r_ + 16);                                          \
        e0 = (w)[0] * x0, e1 = (w)[0] * x1, e2 = (w)[0] * x2;                                 \
        r_ = (base) + (off)[1];                                                               \
        LD(x0, r_), LD(x1, r_ + 8), LD(x2, r_ + 16);                                          \
        o0 = (w)[1] * x0, o1 = (w)[1] * x1, o2 = (w)[1] * x2;                                 \
        _Pragma("GCC unroll 8") for (int c_ = 2; c_ < 16; c_ += 2) {                          \
            r_ = (base) + (off)[c_];                                                          \
            LD(x0, r_), LD(x1, r_ + 8), LD(x2, r_ + 16);                                      \
            e0 += (w)[c_] * x0, e1 += (w)[c_] * x1, e2 += (w)[c_] * x2;                       \
            r_ = (base) + (off)[c_ + 1];                                                      \
            LD(x0, r_), LD(x1, r_ + 8), LD(x2, r_ + 16);                                      \
            o0 += (w)[c_ + 1] * x0, o1 += (w)[c_ + 1] * x1, o2 += (w)[c_ + 1] * x2;           \
        }                                                                                     \
        e0 += o0, e1 += o1, e2 += o2;                                                         \
        ST((out), e0), ST((out) + 8, e1), ST((out) + 16, e2);                                 \
    } while (0)

#define CORNER_SUM_4(base, off, w, out)                                                       \
    do {                                                                                      \
        v4d e0, e1, e2, e3, o0, o1, o2, o3, x0, x1, x2, x3;                                   \
        v2d e4, o4, x4;                                                                       \
        const double *r_ = (base) + (off)[0];                                                 \
        LD(x0, r_), LD(x1, r_ + 4), LD(x2, r_ + 8), LD(x3, r_ + 12), LD(x4, r_ + 16);         \
        e0 = (w)[0] * x0, e1 = (w)[0] * x1, e2 = (w)[0] * x2, e3 = (w)[0] * x3;               \
        e4 = (w)[0] * x4;                                                                     \
        r_ = (base) + (off)[1];                                                               \
        LD(x0, r_), LD(x1, r_ + 4), LD(x2, r_ + 8), LD(x3, r_ + 12), LD(x4, r_ + 16);         \
        o0 = (w)[1] * x0, o1 = (w)[1] * x1, o2 = (w)[1] * x2, o3 = (w)[1] * x3;               \
        o4 = (w)[1] * x4;                                                                     \
        _Pragma("GCC unroll 8") for (int c_ = 2; c_ < 16; c_ += 2) {                          \
            double we = (w)[c_], wo = (w)[c_ + 1];                                            \
            r_ = (base) + (off)[c_];                                                          \
            LD(x0, r_), LD(x1, r_ + 4), LD(x2, r_ + 8), LD(x3, r_ + 12), LD(x4, r_ + 16);     \
            e0 += we * x0, e1 += we * x1, e2 += we * x2, e3 += we * x3, e4 += we * x4;        \
            r_ = (base) + (off)[c_ + 1];                                                      \
            LD(x0, r_), LD(x1, r_ + 4), LD(x2, r_ + 8), LD(x3, r_ + 12), LD(x4, r_ + 16);     \
            o0 += wo * x0, o1 += wo * x1, o2 += wo * x2, o3 += wo * x3, o4 += wo * x4;        \
        }                                                                                     \
        e0 += o0, e1 += o1, e2 += o2, e3 += o3, e4 += o4;                                     \
        ST((out), e0), ST((out) + 4, e1), ST((out) + 8, e2), ST((out) + 12, e3);              \
        ST((out) + 16, e4);                                                                   \
    } while (0)

/* Everything of a query but the corner sum: range test, clamping, brackets, weights. Fills
 * w (16 weights) and returns the offset of the cell's first record, or a negative status
 * (SAW_E_DOMAIN, out set to NaN). *flags gets the clamp bits. */
static inline __attribute__((always_inline)) long locate(const saw_table *t, saw_table_cursor *c,
                                                         const double x[SAW_TABLE_NAXES],
                                                         double out[SAW_TABLE_NOUT],
                                                         double w[16], int *flags)
{
    int cell[SAW_TABLE_NAXES];
    double tt[SAW_TABLE_NAXES];
    double xc[SAW_TABLE_NAXES] = {x[0], x[1], x[2], x[3]};
    /* The range test for all axes first: the common in-range case takes one branch. */
    int inside = 1;
#pragma GCC unroll 4
    for (int a = 0; a < SAW_TABLE_NAXES; a++)
        inside &= (xc[a] >= t->ai[a].lo) & (xc[a] <= t->ai[a].hi);
    *flags = 0;
    if (__builtin_expect(!inside, 0)) {
        for (int a = 0; a < SAW_TABLE_NAXES; a++) {
            const axis_info *ax = &t->ai[a];
            if (!(xc[a] >= ax->lo && xc[a] <= ax->hi) && (c->refuse || isnan(xc[a]))) {
                for (int k = 0; k < SAW_TABLE_NOUT; k++)
                    out[k] = NAN;
                c->queries++;
                return SAW_E_DOMAIN;
            }
        }
        for (int a = 0; a < SAW_TABLE_NAXES; a++) {
            const axis_info *ax = &t->ai[a];
            if (xc[a] >= ax->lo && xc[a] <= ax->hi)
                continue;
            xc[a] = xc[a] < ax->lo ? ax->lo : ax->hi;
            *flags |= SAW_TABLE_CLAMPED(a);
            c->clamped[a]++;
        }
    }
    v4d num, den;
#pragma GCC unroll 4
    for (int a = 0; a < SAW_TABLE_NAXES; a++) {
        const axis_info *ax = &t->ai[a];
        const int i = bracket(ax, xc[a], c->cell[a]);
        cell[a] = i;
        const int two = ax->n > 1; /* a single-point axis has t = 0 */
        num[a] = two ? xc[a] - ax->v[i] : 0.0;
        den[a] = two ? ax->v[i + 1] - ax->v[i] : 1.0;
    }
    /* Division, not a stored reciprocal: t = 1 exactly at the upper node, so a query on a
     * node returns the node's values exactly. One vector division for the four axes. */
    const v4d tv = num / den;
    memcpy(tt, &tv, sizeof tt);
#pragma GCC unroll 4
    for (int a = 0; a < SAW_TABLE_NAXES; a++)
        c->cell[a] = cell[a];
    c->queries++;
    /* Weights w[q] = prod over axes of (bit ? t : 1 - t), bit 3 tef .. bit 0 speed, as the
     * product of a (tef, lef) factor and an (alpha, speed) factor. */
    const double ut = 1.0 - tt[0], ul = 1.0 - tt[1], ua = 1.0 - tt[2], uv = 1.0 - tt[3];
    const double hi[4] = {ut * ul, ut * tt[1], tt[0] * ul, tt[0] * tt[1]};
    const double lo[4] = {ua * uv, ua * tt[3], tt[2] * uv, tt[2] * tt[3]};
#pragma GCC unroll 16
    for (int q = 0; q < 16; q++)
        w[q] = hi[q >> 2] * lo[q & 3];
    return (long)(node_index(t, cell[0], cell[1], cell[2], cell[3]) * SAW_TABLE_NOUT);
}

static inline __attribute__((always_inline)) int finish(saw_table_cursor *c, const double *out,
                                                        int flags)
{
    if (isnan(out[0])) {
        flags |= SAW_TABLE_BADCELL;
        c->bad_cells++;
    }
    return flags;
}

/* One instance per ISA; the loader picks one for the CPU it runs on (t->interp).
 * No SLP vectorisation in them: it turned the four scalar reads of x[] into one 32-byte
 * load, which cannot be store-forwarded from the caller's four scalar stores of x just
 * before the call (the usual case): a stall that doubled the cost of locate(). The corner
 * sums use explicit vector types and are unaffected. Contraction to FMA: ~15 % faster. */
#if defined(__GNUC__) && !defined(__clang__)
#define INTERP_ATTR __attribute__((optimize("no-tree-slp-vectorize", "fp-contract=fast")))
#else
#define INTERP_ATTR
#endif
#define INTERP_BODY(KERNEL)                                                                   \
    double w[16];                                                                             \
    int flags;                                                                                \
    long base = locate(t, c, x, out, w, &flags);                                              \
    if (base < 0)                                                                             \
        return (int)base;                                                                     \
    KERNEL(t->data + base, t->off, w, out);                                                   \
    return finish(c, out, flags)

INTERP_ATTR static int interp_generic(const saw_table *t, saw_table_cursor *c, const double *x,
                                      double *out)
{
    INTERP_BODY(CORNER_SUM_4);
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SAW_TABLE_X86 1
INTERP_ATTR __attribute__((target("avx2"))) static int interp_avx2(const saw_table *t, saw_table_cursor *c,
                                                       const double *x, double *out)
{
    INTERP_BODY(CORNER_SUM_4);
}

INTERP_ATTR __attribute__((target("avx512f"))) static int interp_avx512(const saw_table *t,
                                                            saw_table_cursor *c,
                                                            const double *x, double *out)
{
    INTERP_BODY(CORNER_SUM_8);
}
#endif

static void pick_kernel(saw_table *t)
{
    t->interp = interp_generic;
    t->kernel_name = "sse2";
#ifdef SAW_TABLE_X86
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f")) {
        t->interp = interp_avx512;
        t->kernel_name = "avx512f";
    } else if (__builtin_cpu_supports("avx2")) {
        t->interp = interp_avx2;
        t->kernel_name = "avx2";
    }
#endif
}

int saw_table_interp(const saw_table *t, saw_table_cursor *c, const double x[SAW_TABLE_NAXES],
                     double out[SAW_TABLE_NOUT])
{
    return t->interp(t, c, x, out);
}

const char *saw_table_kernel(const saw_table *t) { return t->kernel_name; }

int saw_table_set_kernel(saw_table *t, const char *name, saw_error *err)
{
    if (!strcmp(name, "sse2")) {
        t->interp = interp_generic;
        t->kernel_name = "sse2";
        return SAW_OK;
    }
#ifdef SAW_TABLE_X86
    __builtin_cpu_init();
    if (!strcmp(name, "avx2") && __builtin_cpu_supports("avx2")) {
        t->interp = interp_avx2;
        t->kernel_name = "avx2";
        return SAW_OK;
    }
    if (!strcmp(name, "avx512f") && __builtin_cpu_supports("avx512f")) {
        t->interp = interp_avx512;
        t->kernel_name = "avx512f";
        return SAW_OK;
    }
#endif
    return saw_error_set(err, SAW_E_INVAL,
                         "table kernel '%s' not available on this CPU/build (sse2 always is)",
                         name);
}

int saw_table_load_for_config(saw_table **out, const char *path, const char *config_path,
                              saw_error *err)
{
    char hash[65];
    saw_table_load_options lo = {NULL};
    if (config_path) {
        saw_wing w;
        int rc = saw_config_load(&w, config_path, err);
        if (rc != SAW_OK)
            return rc;
        rc = saw_config_hash(&w, hash, err);
        saw_config_free(&w);
        if (rc != SAW_OK)
            return rc;
        lo.config_sha256 = hash;
    }
    return saw_table_load(out, path, &lo, err);
}

/* ---------------------------------------------------------------------------------------
 * Batches (for the language bindings: one call per array of points)
 * ------------------------------------------------------------------------------------- */

/* The refusal message of saw-sim lookup, without the line number (the caller knows the
 * point's index in its own numbering). */
static int refused(const saw_table *t, const double x[SAW_TABLE_NAXES], saw_error *err)
{
    const axis_info *ai = t->ai;
    return saw_error_set(err, SAW_E_DOMAIN,
                         "point (%g, %g, %g, %g) %s the grid (tef %g..%g, lef %g..%g, alpha "
                         "%g..%g deg, V %g..%g m/s)",
                         x[0], x[1], x[2], x[3],
                         isnan(x[0] + x[1] + x[2] + x[3]) ? "is not in" : "is outside",
                         ai[0].lo, ai[0].hi, ai[1].lo, ai[1].hi, ai[2].lo, ai[2].hi, ai[3].lo,
                         ai[3].hi);
}

/* Prefetch the 16 records of the cell that x falls in (clamped to the grid), for a query a
 * few points ahead: a random query's 8 pairs of records are 40-odd cache lines from
 * anywhere in the table, and fetching the next points' lines while this one is summed
 * overlaps their latencies. Reads the cursor's remembered cells as hints, changes nothing;
 * a NaN coordinate prefetches nothing. */
static inline void prefetch_cell(const saw_table *t, const saw_table_cursor *c,
                                 const double x[SAW_TABLE_NAXES])
{
    int cell[SAW_TABLE_NAXES];
    for (int a = 0; a < SAW_TABLE_NAXES; a++) {
        const axis_info *ax = &t->ai[a];
        double xa = x[a];
        if (isnan(xa))
            return;
        xa = xa < ax->lo ? ax->lo : xa > ax->hi ? ax->hi : xa;
        cell[a] = bracket(ax, xa, c->cell[a]);
    }
    const double *base =
        t->data + node_index(t, cell[0], cell[1], cell[2], cell[3]) * SAW_TABLE_NOUT;
    for (int q = 0; q < 16; q += 2) {
        const char *p = (const char *)(base + t->off[q]);
        const char *end = (const char *)(base + t->off[q + 1] + SAW_TABLE_NOUT) - 1;
        for (; p < end; p += 64)
            __builtin_prefetch(p, 0, 0);
        __builtin_prefetch(end, 0, 0);
    }
}

#define BATCH_AHEAD 4 /* points prefetched ahead */

int saw_table_interp_batch(const saw_table *t, saw_table_cursor *c, size_t n,
                           const double *const x[SAW_TABLE_NAXES],
                           const size_t xstride[SAW_TABLE_NAXES],
                           double *const out[SAW_TABLE_NOUT], int32_t *flags, size_t *n_done,
                           saw_error *err)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (BATCH_AHEAD && i + BATCH_AHEAD < n) {
            const size_t j = i + BATCH_AHEAD;
            const double xj[SAW_TABLE_NAXES] = {x[0][j * xstride[0]], x[1][j * xstride[1]],
                                                x[2][j * xstride[2]], x[3][j * xstride[3]]};
            prefetch_cell(t, c, xj);
        }
        const double xi[SAW_TABLE_NAXES] = {x[0][i * xstride[0]], x[1][i * xstride[1]],
                                            x[2][i * xstride[2]], x[3][i * xstride[3]]};
        double y[SAW_TABLE_NOUT];
        const int f = t->interp(t, c, xi, y);
        if (f < 0) {
            if (n_done)
                *n_done = i;
            return refused(t, xi, err);
        }
        for (int k = 0; k < SAW_TABLE_NOUT; k++)
            if (out[k])
                out[k][i] = y[k];
        if (flags)
            flags[i] = f;
    }
    if (n_done)
        *n_done = n;
    return SAW_OK;
}
