/*
 * table.c -- the aeroelastic table (docs/tables.md): the validating loader and multilinear
 * interpolation over TEF x LEF x alpha x V.
 *
 * Load (docs/tables.md "What the loader checks"): the file is read whole by plain I/O and
 * its integrity header and SHA-256 verified before HDF5 parses a byte of it (libhdf5 1.10
 * crashes or hangs on corrupt metadata); HDF5 then parses those same bytes in memory. Then
 * structure (hard links only; contiguous, unfiltered, fully written storage inside the
 * file; bounded attribute counts and sizes), schema version, optional config hash, the
 * physical and grid checks shared with the writer (saw_table_check_grid), every dataset
 * present with the axes' lengths and its scales attached, and the node values
 * (saw_table_check_nodes). The file's per-output 4-D arrays are repacked node-major,
 * SAW_TABLE_NOUT doubles per node, so the 16 corners of a cell are 16 records (8 contiguous
 * pairs along speed).
 *
 * Interpolation: tensor-product linear interpolation (multilinear) in the cell that
 * brackets the query; with t_a in [0,1] the position in the cell along axis a,
 *   f(x) = sum over the 16 corners c of  prod_a (c_a ? t_a : 1 - t_a) * f(corner c).
 * The corner offsets are the same for every cell, so they are computed once per table;
 * the weights, as the factors of (tef, lef) and of (alpha, speed), once per query; the
 * sums run over all outputs of a record at once, in vectors.
 * Every output of a non-converged node is NaN, and 0 * NaN = NaN, so a query whose cell has
 * such a corner yields NaN in every output whatever its weights: one isnan() reports it.
 */
#include "saw/table.h"

#include "saw/config.h"
#include "saw/h5.h"
#include "saw/io.h"

#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

#include <hdf5.h>
#include <hdf5_hl.h>
#include <nettle/sha2.h>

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

const saw_table_column *saw_table_columns(void)
{
    return columns;
}

#define ATTR_S SAW_TABLE_ATTR_STRING
#define ATTR_I SAW_TABLE_ATTR_INT
#define ATTR_D SAW_TABLE_ATTR_DOUBLE
static const saw_table_attr_def root_attrs[SAW_TABLE_NATTR] = {
    [SAW_TA_SCHEMA_VERSION] = {"schema_version", ATTR_I, "version of this file layout"},
    [SAW_TA_GENERATOR_VERSION] = {"generator_version", ATTR_S, "git describe of the generator"},
    [SAW_TA_CONFIG_TEXT] = {"config_text", ATTR_S, "full text of the wing config"},
    [SAW_TA_CONFIG_SHA256] = {"config_sha256", ATTR_S, "SHA-256 of the canonical config"},
    [SAW_TA_SOLVER_METHOD] = {"solver_method", ATTR_S, "newton or fixed-point"},
    [SAW_TA_SOLVER_TOL] = {"solver_tol", ATTR_D, "relative residual tolerance"},
    [SAW_TA_SOLVER_MAX_ITER] = {"solver_max_iter", ATTR_I, "maximum iterations per point"},
    [SAW_TA_SOLVER_PANELS] = {"solver_panels", ATTR_I, "panel-method nodes per section"},
    [SAW_TA_AERO_MODEL] = {"aero_model", ATTR_S, "wing-load model: strip or vlm"},
    [SAW_TA_VLM_STRIPS] = {"vlm_strips", ATTR_I, "lattice strips per beam section (0: strip)"},
    [SAW_TA_VLM_CHORD_PANELS] = {"vlm_chord_panels", ATTR_I, "lattice chordwise panels (0: strip)"},
    [SAW_TA_WARM_START] = {"warm_start", ATTR_I, "1 if warm-started along speed lines"},
    [SAW_TA_GRID_TEF] = {"grid_tef_deg", ATTR_S, "axis spec of tef_deg"},
    [SAW_TA_GRID_LEF] = {"grid_lef_deg", ATTR_S, "axis spec of lef_deg"},
    [SAW_TA_GRID_ALPHA] = {"grid_alpha_deg", ATTR_S, "axis spec of alpha_deg"},
    [SAW_TA_GRID_SPEED] = {"grid_speed_m_s", ATTR_S, "axis spec of speed_m_s"},
    [SAW_TA_CREATED_UTC] = {"created_utc", ATTR_S, "ISO 8601 UTC time of writing"},
    [SAW_TA_THREADS] = {"threads", ATTR_I, "threads of the sweep"},
    [SAW_TA_WALL_TIME] = {"wall_time_s", ATTR_D, "wall time of the sweep"},
    [SAW_TA_S] = {"S_m2", ATTR_D, "reference wing area of the derived columns"},
    [SAW_TA_B] = {"b_m", ATTR_D, "reference span of the derived columns"},
    [SAW_TA_IXX] = {"Ixx_kgm2", ATTR_D, "roll inertia of the derived columns"},
    [SAW_TA_RHO] = {"rho_kg_m3", ATTR_D, "air density of the derived columns"},
    [SAW_TA_MASS] = {"mass_kg", ATTR_D, "aircraft mass"},
    [SAW_TA_FLUTTER_SPEED] = {"flutter_speed_m_s", ATTR_D, "linear flutter speed (inf: none)"},
    [SAW_TA_FLUTTER_FREQUENCY] = {"flutter_frequency_hz", ATTR_D, "flutter frequency"},
    [SAW_TA_FLUTTER_MODE] = {"flutter_mode", ATTR_I, "in-vacuo mode going unstable (0: none)"},
    [SAW_TA_FLUTTER_MODES] = {"flutter_modes", ATTR_I, "modes of the flutter analysis"},
    [SAW_TA_FLUTTER_V_MAX] = {"flutter_v_max_m_s", ATTR_D, "highest speed analysed"},
};
#undef ATTR_S
#undef ATTR_I
#undef ATTR_D

const saw_table_attr_def *saw_table_root_attrs(void)
{
    return root_attrs;
}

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
    const double *v;    /* breakpoints, then one more (a copy of the table's ax[a]) */
    const double *rinv; /* rinv[i] = 1 / (v[i+1] - v[i]) per cell (see cell_fraction) */
    double lo, hi;      /* first and last breakpoint */
    double inv_h;       /* 1 / step if uniform */
    int n;              /* breakpoints */
    int ncell;          /* cells: max(n - 1, 1) */
    int uniform;        /* 1 if equally spaced (to 1e-9 of the step) */
} axis_info;

struct saw_table {
    axis_info ai[SAW_TABLE_NAXES]; /* per-axis interpolation data */
    int n[SAW_TABLE_NAXES];        /* breakpoints per axis */
    double *ax[SAW_TABLE_NAXES];   /* breakpoints */
    double *rinv;                  /* every axis's cell reciprocals and breakpoint copies
                                      (axis_info.rinv, axis_info.v) */
    int uniform[SAW_TABLE_NAXES];  /* 1 if equally spaced (to round-off) */
    double x0[SAW_TABLE_NAXES];    /* first breakpoint */
    double inv_h[SAW_TABLE_NAXES]; /* 1 / uniform step */
    int ncell[SAW_TABLE_NAXES];    /* cells per axis: max(n - 1, 1) */
    long off[16];                  /* [doubles] offset of corner c from the cell's first;
                                      bit 3 tef, bit 2 lef, bit 1 alpha, bit 0 speed */
    size_t nodes;                  /* product of n */
    double *data;                  /* node-major records: data[node*NOUT + k] */
    double *pair_data;             /* the same nodes' saw_table_pair_columns() only:
                                      pair_data[node*SAW_TABLE_NPAIR + j], 64-byte records */
    long pair_off[16];             /* [doubles] corner offsets in pair_data */
    size_t data_bytes;             /* allocation size of data */
    int32_t *status;               /* per node */
    int32_t *iterations;           /* per node */
    attr *attrs;                   /* root attributes */
    int nattrs;
    /* Interpolation instance for this CPU's vector ISA (chosen at load). */
    int (*interp)(const saw_table *, saw_table_cursor *, const double *, double *);
    /* The same ISA's saw_table_interp_pair. */
    void (*interp_pair)(const saw_table *, saw_table_cursor *const *,
                        const double (*)[SAW_TABLE_NAXES], double (*)[SAW_TABLE_NOUT], int *);
    const char *kernel_name; /* "avx512f", "avx2" or "sse2" */
    /* Aircraft constants of the derived columns (see derive_columns), from the root
     * attributes; derive = 0 when one is missing or not > 0 (stored columns are used). */
    int derive;
    double rho, S, b, Ixx;      /* [kg/m^3], [m^2], [m], [kg m^2] */
    double half_Ixx, nhalf_Ixx; /* Ixx / 2, -Ixx / 2 (see derive_columns) */
    /* The vector locate (locate_affine), for tables whose four axes are all affine: every
     * breakpoint v[k] == fma(k, h, v[0]) bit for bit and every cell the same reciprocal
     * width. Per axis, in axis order, one 4-wide vector each. */
    int affine;
    double aff_lo[SAW_TABLE_NAXES], aff_hi[SAW_TABLE_NAXES]; /* first and last breakpoint */
    double aff_inv_h[SAW_TABLE_NAXES];                       /* axis_info.inv_h */
    double aff_h[SAW_TABLE_NAXES];                           /* step h of the check */
    double aff_rinv[SAW_TABLE_NAXES];                        /* the one cell reciprocal */
    double aff_last[SAW_TABLE_NAXES];                        /* last cell, ncell - 1 */
    int32_t aff_stride[SAW_TABLE_NAXES];                     /* node index per unit step */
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
    free(t->rinv);
    free(t->data);
    free(t->pair_data);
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
const double *saw_table_data(const saw_table *t)
{
    return t->data;
}
const char *const saw_table_axis_units[SAW_TABLE_NAXES] = {"deg", "deg", "deg", "m/s"};
int saw_table_axis_uniform(const saw_table *t, int axis)
{
    return axis >= 0 && axis < SAW_TABLE_NAXES ? t->uniform[axis] : 0;
}
int saw_table_attr_count(const saw_table *t)
{
    return t->nattrs;
}
const char *saw_table_attr_name(const saw_table *t, int i)
{
    return i >= 0 && i < t->nattrs ? t->attrs[i].name : NULL;
}
long saw_table_nodes(const saw_table *t)
{
    return (long)t->nodes;
}
const int32_t *saw_table_status(const saw_table *t)
{
    return t->status;
}
const int32_t *saw_table_iterations(const saw_table *t)
{
    return t->iterations;
}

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

/* A table written before the model could be chosen records none: it is strip theory, the
 * only model there was. The loader lets no other value than the two names through. */
const char *saw_table_aero_model(const saw_table *t)
{
    const char *s = saw_table_attr(t, root_attrs[SAW_TA_AERO_MODEL].name);
    return s ? s : "strip";
}

/* ---------------------------------------------------------------------------------------
 * Integrity header (saw/table.h; docs/tables.md "Integrity")
 * ------------------------------------------------------------------------------------- */
static const char ub_magic[] = "saw table\n";
static const unsigned char h5_signature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
enum { DIGEST_HEX = 2 * SHA256_DIGEST_SIZE, SUPERBLOCK_MIN = 96 };

/* SHA-256 of buf[0..len) leaving out the DIGEST_HEX bytes at field. */
static void digest_without(const unsigned char *buf, size_t len, size_t field,
                           char hex[DIGEST_HEX + 1])
{
    static const char digits[] = "0123456789abcdef";
    uint8_t d[SHA256_DIGEST_SIZE];
    struct sha256_ctx c;
    sha256_init(&c);
    sha256_update(&c, field, buf);
    sha256_update(&c, len - field - DIGEST_HEX, buf + field + DIGEST_HEX);
    sha256_digest(&c, sizeof d, d);
    for (int i = 0; i < SHA256_DIGEST_SIZE; i++) {
        hex[2 * i] = digits[d[i] >> 4];
        hex[2 * i + 1] = digits[d[i] & 15];
    }
    hex[DIGEST_HEX] = '\0';
}

int saw_table_stamp(unsigned char *buf, size_t len, saw_error *err)
{
    if (len < SAW_TABLE_USERBLOCK + SUPERBLOCK_MIN ||
        memcmp(buf + SAW_TABLE_USERBLOCK, h5_signature, sizeof h5_signature) != 0)
        return saw_error_set(err, SAW_E_INVAL,
                             "table image of %zu bytes: no HDF5 superblock after a %d-byte user "
                             "block",
                             len, SAW_TABLE_USERBLOCK);
    char head[64];
    size_t field = (size_t)snprintf(head, sizeof head, "%sschema %d\nsha256 ", ub_magic,
                                    SAW_TABLE_SCHEMA_VERSION);
    memset(buf, 0, SAW_TABLE_USERBLOCK);
    memcpy(buf, head, field);
    buf[field + DIGEST_HEX] = '\n';
    char hex[DIGEST_HEX + 1];
    digest_without(buf, len, field, hex);
    memcpy(buf + field, hex, DIGEST_HEX);
    return SAW_OK;
}

static int refuse_file(const char *path, saw_error *err, const char *why)
{
    return saw_error_set(err, SAW_E_HDF5, "%s: %s; regenerate with saw-gen sweep", path, why);
}

static uint64_t le64(const unsigned char *p)
{
    uint64_t v = 0;
    for (int i = 7; i >= 0; i--)
        v = v << 8 | p[i];
    return v;
}

/* The HDF5 superblock after the user block, as saw-gen writes it (version 0 or 1, 8-byte
 * addresses and lengths): its base address must be the end of the user block and its
 * end-of-file address the file's length, so that HDF5 addresses nothing outside the
 * verified bytes. */
static int check_superblock(const char *path, const unsigned char *b, size_t len, saw_error *err)
{
    const unsigned char *s = b + SAW_TABLE_USERBLOCK;
    if (memcmp(s, h5_signature, sizeof h5_signature) != 0)
        return refuse_file(path, err, "no HDF5 superblock after the integrity header");
    if (s[8] > 1 || s[13] != 8 || s[14] != 8)
        return saw_error_set(err, SAW_E_HDF5,
                             "%s: HDF5 superblock version %d with %d-byte addresses: saw tables "
                             "use version 0 or 1 with 8-byte addresses; regenerate with saw-gen "
                             "sweep",
                             path, s[8], s[13]);
    size_t at = s[8] == 0 ? 24 : 28;
    uint64_t base = le64(s + at), eof = le64(s + at + 16);
    if (base != SAW_TABLE_USERBLOCK || eof != len)
        return saw_error_set(err, SAW_E_HDF5,
                             "%s: HDF5 superblock records base address %llu and end of file "
                             "%llu, expected %d and the file's %zu bytes; regenerate with "
                             "saw-gen sweep",
                             path, (unsigned long long)base, (unsigned long long)eof,
                             SAW_TABLE_USERBLOCK, len);
    return SAW_OK;
}

/* The integrity header, parsed strictly, and the digest: before HDF5 sees a byte. */
static int check_integrity(const char *path, const unsigned char *b, size_t len, saw_error *err)
{
    if (len >= sizeof h5_signature && memcmp(b, h5_signature, sizeof h5_signature) == 0)
        return refuse_file(path, err,
                           "an HDF5 file without the saw integrity header (a table of schema 1, "
                           "or not written by saw-gen)");
    if (len < sizeof ub_magic - 1 || memcmp(b, ub_magic, sizeof ub_magic - 1) != 0)
        return saw_error_set(err, SAW_E_HDF5,
                             "%s: not a saw table: no 'saw table' integrity header (foreign, "
                             "truncated or corrupt; %zu bytes)",
                             path, len);
    if (len < SAW_TABLE_USERBLOCK + SUPERBLOCK_MIN)
        return saw_error_set(err, SAW_E_HDF5,
                             "%s: truncated: %zu bytes, fewer than the integrity header and an "
                             "HDF5 superblock; regenerate with saw-gen sweep",
                             path, len);
    const char *p = (const char *)b + sizeof ub_magic - 1;
    const char *const ub_end = (const char *)b + SAW_TABLE_USERBLOCK;
    if (strncmp(p, "schema ", 7) != 0)
        return refuse_file(path, err, "integrity header corrupt: line 2 is not 'schema N'");
    p += 7;
    long schema = 0;
    int nd = 0;
    while (nd < 6 && p[nd] >= '0' && p[nd] <= '9')
        schema = schema * 10 + (p[nd++] - '0');
    if (nd == 0 || p[nd] != '\n' || (nd > 1 && p[0] == '0'))
        return refuse_file(path, err, "integrity header corrupt: line 2 is not 'schema N'");
    p += nd + 1;
    if (schema != SAW_TABLE_SCHEMA_VERSION)
        return saw_error_set(err, SAW_E_HDF5,
                             "%s: table schema %ld is not known (this build reads schema %d); "
                             "regenerate with saw-gen sweep",
                             path, schema, SAW_TABLE_SCHEMA_VERSION);
    if (strncmp(p, "sha256 ", 7) != 0)
        return refuse_file(path, err,
                           "integrity header corrupt: line 3 is not 'sha256' and the digest");
    p += 7;
    for (int i = 0; i < DIGEST_HEX; i++)
        if (!((p[i] >= '0' && p[i] <= '9') || (p[i] >= 'a' && p[i] <= 'f')))
            return refuse_file(path, err,
                               "integrity header corrupt: the digest must be 64 lowercase hex "
                               "digits");
    if (p[DIGEST_HEX] != '\n')
        return refuse_file(path, err, "integrity header corrupt: no newline after the digest");
    for (const char *q = p + DIGEST_HEX + 1; q < ub_end; q++)
        if (*q != '\0')
            return saw_error_set(err, SAW_E_HDF5,
                                 "%s: integrity header corrupt: byte %td of the %d-byte user "
                                 "block must be zero (padding); regenerate with saw-gen sweep",
                                 path, q - (const char *)b, SAW_TABLE_USERBLOCK);
    char hex[DIGEST_HEX + 1];
    digest_without(b, len, (size_t)(p - (const char *)b), hex);
    if (memcmp(hex, p, DIGEST_HEX) != 0) {
        const unsigned char *s = b + SAW_TABLE_USERBLOCK;
        uint64_t eof = s[8] <= 1 ? le64(s + (s[8] == 0 ? 24 : 28) + 16) : len;
        if (memcmp(s, h5_signature, sizeof h5_signature) == 0 && eof != len)
            return saw_error_set(err, SAW_E_HDF5,
                                 "%s: truncated or extended: its HDF5 superblock records %llu "
                                 "bytes, the file has %zu; regenerate with saw-gen sweep",
                                 path, (unsigned long long)eof, len);
        return refuse_file(path, err,
                           "content does not match its SHA-256 digest (corrupted or altered "
                           "after it was written)");
    }
    return check_superblock(path, b, len, err);
}

/* ---------------------------------------------------------------------------------------
 * The validity checks shared with the writer (saw/table.h)
 * ------------------------------------------------------------------------------------- */

/* Bytes a table of nn nodes stores as values (18 float64 outputs, 2 int32 columns). */
static double value_bytes(double nn)
{
    return nn * (SAW_TABLE_NOUT * 8.0 + 2 * 4.0);
}

static int check_axis(const char *where, int a, int n, const double *v, saw_error *err)
{
    const char *nm = saw_table_axis_names[a];
    if (n < 1 || !v)
        return saw_error_set(err, SAW_E_INVAL, "%s: axis '%s': empty (at least one breakpoint)",
                             where, nm);
    if (n > SAW_TABLE_AXIS_MAX)
        return saw_error_set(err, SAW_E_INVAL, "%s: axis '%s': %d points, more than %d", where, nm,
                             n, SAW_TABLE_AXIS_MAX);
    for (int i = 0; i < n; i++) {
        if (!isfinite(v[i]))
            return saw_error_set(err, SAW_E_INVAL, "%s: axis '%s'[%d]: %g, not finite", where, nm,
                                 i, v[i]);
        if (i > 0 && !(v[i] > v[i - 1]))
            return saw_error_set(err, SAW_E_INVAL,
                                 "%s: axis '%s': not strictly increasing at index %d (%.17g "
                                 "after %.17g)",
                                 where, nm, i, v[i], v[i - 1]);
    }
    return SAW_OK;
}

int saw_table_check_grid(const char *where, const int n[SAW_TABLE_NAXES],
                         const double *const v[SAW_TABLE_NAXES], const saw_table_consts *c,
                         saw_error *err)
{
    double nn = 1;
    for (int a = 0; a < SAW_TABLE_NAXES; a++) {
        int rc = check_axis(where, a, n[a], v[a], err);
        if (rc != SAW_OK)
            return rc;
        nn *= n[a];
    }
    /* The values alone must fit in what the loader reads, with room for the metadata (the
     * config text, up to SAW_IO_TEXT_MAX, and HDF5's own). */
    const double room = (double)SAW_IO_TABLE_MAX - (double)SAW_IO_TEXT_MAX - (1 << 20);
    if (value_bytes(nn) > room)
        return saw_error_set(err, SAW_E_INVAL,
                             "%s: grid of %.0f nodes: its values need %.0f MiB, more than the "
                             "%.0f MiB a table may hold (SAW_IO_TABLE_MAX); use fewer points",
                             where, nn, value_bytes(nn) / 1048576.0, room / 1048576.0);
    static const struct {
        const char *name, *what, *units;
        size_t off;
    } k[] = {
        {"S_m2", "reference wing area", "m^2", offsetof(saw_table_consts, S_m2)},
        {"b_m", "reference span", "m", offsetof(saw_table_consts, b_m)},
        {"Ixx_kgm2", "roll inertia", "kg m^2", offsetof(saw_table_consts, Ixx_kgm2)},
        {"rho_kg_m3", "air density", "kg/m^3", offsetof(saw_table_consts, rho_kg_m3)},
        {"mass_kg", "aircraft mass", "kg", offsetof(saw_table_consts, mass_kg)},
    };
    for (size_t i = 0; i < sizeof k / sizeof k[0]; i++) {
        double x;
        memcpy(&x, (const char *)c + k[i].off, sizeof x);
        if (!(isnormal(x) && x > 0))
            return saw_error_set(err, SAW_E_INVAL,
                                 "%s: aircraft constant %s = %g is present but non-physical: the "
                                 "%s must be a finite number > 0 [%s]",
                                 where, k[i].name, x, k[i].what, k[i].units);
    }
    /* Cl = 2 dM / (q S b): the moments scale with q, so with q S b far from under- and
     * overflow their ratio is representable (a speed of 1e-200 m/s gives q = 0: 0/0). */
    const double *V = v[SAW_AX_SPEED];
    for (int i = 0; i < n[SAW_AX_SPEED]; i++) {
        double qSb = 0.5 * c->rho_kg_m3 * V[i] * V[i] * c->S_m2 * c->b_m;
        if (!(V[i] > 0) || !(qSb >= 1e-100 && qSb <= 1e100))
            return saw_error_set(err, SAW_E_INVAL,
                                 "%s: axis 'speed_m_s'[%d] = %g m/s: the Cl columns divide by "
                                 "1/2 rho V^2 S b = %g N m, which must lie in [1e-100, 1e100] "
                                 "(speeds > 0 of ordinary magnitude)",
                                 where, i, V[i], qSb);
    }
    return SAW_OK;
}

int saw_table_check_nodes(const char *where, const int n[SAW_TABLE_NAXES],
                          const double *const v[SAW_TABLE_NAXES], const double *data,
                          const int32_t *status, const int32_t *iterations, saw_error *err)
{
    size_t nn = (size_t)n[0] * (size_t)n[1] * (size_t)n[2] * (size_t)n[3];
    for (size_t i = 0; i < nn; i++) {
        if (status[i] < 0 || status[i] > 3)
            return saw_error_set(err, SAW_E_INVAL,
                                 "%s: dataset 'status' at node %zu: %d is not a status code (0 "
                                 "converged .. 3 stalled)",
                                 where, i, (int)status[i]);
        if (iterations[i] < 0)
            return saw_error_set(err, SAW_E_INVAL, "%s: dataset 'iterations' at node %zu: %d < 0",
                                 where, i, (int)iterations[i]);
        if (status[i] != 0)
            continue;
        for (int k = 0; k < SAW_TABLE_NOUT; k++) {
            double x = data[i * SAW_TABLE_NOUT + (size_t)k];
            if (isfinite(x))
                continue;
            size_t r = i;
            int iv = (int)(r % (size_t)n[3]);
            r /= (size_t)n[3];
            int ia = (int)(r % (size_t)n[2]);
            r /= (size_t)n[2];
            int il = (int)(r % (size_t)n[1]);
            int it = (int)(r / (size_t)n[1]);
            return saw_error_set(err, SAW_E_INVAL,
                                 "%s: dataset '%s' at tef %g, lef %g, alpha %g deg, V %g m/s: %g "
                                 "but status says converged (values must be finite there)",
                                 where, columns[k].name, v[0][it], v[1][il], v[2][ia], v[3][iv], x);
        }
    }
    return SAW_OK;
}

/* ---------------------------------------------------------------------------------------
 * Loader
 * ------------------------------------------------------------------------------------- */

/* What a table may hold, bounded before it is read: generous multiples of what saw-gen
 * writes (22 root attributes, 24 datasets with at most 8 attributes each). */
enum {
    MAX_LINKS = 64,         /* links in the root group */
    MAX_ROOT_ATTRS = 64,    /* root attributes */
    MAX_DSET_ATTRS = 32,    /* attributes of one dataset */
    MAX_ATTR_BYTES = 16384, /* stored bytes of one attribute (but config_text) */
    MAX_NAME = 255,         /* bytes of an attribute name */
    MAX_STRING = 4096       /* bytes of a string attribute other than config_text */
};

/* A name or text from the file made safe for a one-line message: control and non-ASCII
 * bytes as \\xNN, cut after max bytes (out holds max + 8). */
static const char *printable_n(const char *s, char *out, size_t max)
{
    size_t o = 0, i = 0;
    for (; s[i] && o < max; i++) {
        unsigned char ch = (unsigned char)s[i];
        if (ch >= 0x20 && ch < 0x7f && ch != '\\')
            out[o++] = (char)ch;
        else
            o += (size_t)snprintf(out + o, 8, "\\x%02x", ch);
    }
    if (s[i])
        o += (size_t)snprintf(out + o, 4, "...");
    out[o] = '\0';
    return out;
}

static const char *printable(const char *s, char out[80])
{
    return printable_n(s, out, 64);
}

/* HDF5's innermost message made printable: it may quote names from the file. */
static void describe_printable(const char *desc, char buf[160])
{
    printable_n(desc, buf, 150);
}

/* Innermost (most specific) message of HDF5's error stack, then clear the stack. */
static const char *h5_reason(char buf[160])
{
    return saw_h5_reason_with(buf, describe_printable);
}

typedef struct loader {
    const char *path;
    const unsigned char *img; /* the verified file image, as HDF5 parses it */
    size_t len;               /* [bytes] its length */
    hid_t file;
    hid_t axis[SAW_TABLE_NAXES];
    saw_table *t;
    saw_error *err;
    char why[160];
    char name[80]; /* scratch for printable() */
    int failed;    /* a callback set err */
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
    if ((cls != H5T_INTEGER && cls != H5T_FLOAT) ||
        !(size == 1 || size == 2 || size == 4 || size == 8))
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

static int fail(loader *L, int code, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int fail(loader *L, int code, const char *fmt, ...)
{
    char msg[SAW_ERROR_MSG_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    L->failed = 1;
    return saw_error_set(L->err, code, "%s: %s", L->path, msg);
}

/* ---------------------------------------------------------------------------------------
 * Variable-length attribute values, bounded before HDF5 reads them
 *
 * HDF5 1.10 sizes (and zeroes) the buffer of a variable-length value -- a string attribute,
 * a dimension list -- from the length recorded beside it in the attribute, trusting it: one
 * edited length turned a 16-byte string attribute into a 3.75 GiB allocation (7.8 GB
 * resident), and a recorded length shorter than the global-heap object it points at makes
 * H5HG_read write past the buffer. So before an object's attributes are read (by the loader
 * or by the dimension-scale calls), the loader walks the object's header in the verified
 * image itself -- version 1, the format saw-gen writes -- and checks every variable-length
 * element of every attribute: its length within the limit, equal to the size of the heap
 * object it points at, and that object inside the file. (File format: HDF5 File Format
 * Specification version 2.0, sections III.C "Global Heap", IV.A.1.a "Version 1 Object
 * Header Prefix", IV.A.2.c/d/m/q.)
 * ------------------------------------------------------------------------------------- */
enum { OH_MAX_CHUNKS = 256, OH_MAX_MESSAGES = 4096 }; /* saw-gen: < 40 each */

static uint32_t le16(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8;
}
static uint32_t le32(const unsigned char *p)
{
    return le16(p) | le16(p + 2) << 16;
}
static size_t pad8(size_t n)
{
    return (n + 7) & ~(size_t)7;
}

/* Is [at, at + n) (relative to the HDF5 base address) inside the image? Then *p points at it. */
static int in_image(const loader *L, uint64_t at, uint64_t n, const unsigned char **p)
{
    uint64_t abs = at + SAW_TABLE_USERBLOCK;
    if (at >= L->len || abs > L->len || n > L->len - abs)
        return 0;
    *p = L->img + abs;
    return 1;
}

/* The heap object a variable-length element points at must exist, inside the file, with
 * exactly the element's recorded size. */
static int check_heap_object(loader *L, const char *what, uint64_t addr, uint32_t idx,
                             uint64_t bytes)
{
    const unsigned char *h;
    if (!in_image(L, addr, 16, &h) || memcmp(h, "GCOL", 4) != 0 || h[4] != 1)
        return fail(L, SAW_E_HDF5, "%s: a variable-length value points outside the global heap",
                    what);
    uint64_t size = le64(h + 8);
    if (size < 16 || !in_image(L, addr, size, &h))
        return fail(L, SAW_E_HDF5, "%s: a global heap collection runs past the end of the file",
                    what);
    for (uint64_t at = 16; at + 16 <= size;) {
        uint32_t oidx = le16(h + at);
        uint64_t osize = le64(h + at + 8);
        if (oidx == 0 || osize > size - at - 16) /* free space, or nothing after it */
            break;
        if (oidx == idx) {
            if (osize != bytes)
                return fail(L, SAW_E_HDF5,
                            "%s: a variable-length value records %llu bytes but its heap "
                            "object holds %llu",
                            what, (unsigned long long)bytes, (unsigned long long)osize);
            return SAW_OK;
        }
        at += 16 + pad8(osize);
    }
    return fail(L, SAW_E_HDF5, "%s: a variable-length value points at no heap object", what);
}

/* Elements of the dataspace message ds[0..n) (version 1 or 2, exactly its encoded length,
 * no permutation); -1 if malformed. */
static int64_t space_points(const unsigned char *ds, size_t n)
{
    if (n < 4 || (ds[0] != 1 && ds[0] != 2) || ds[1] > 32 || (ds[2] & ~1u) != 0)
        return -1;
    int rank = ds[1];
    size_t dims_at = ds[0] == 1 ? 8 : 4;
    if (n != dims_at + 8 * (size_t)rank * (ds[2] & 1 ? 2 : 1))
        return -1;
    if (ds[0] == 2 && ds[3] == 2)
        return 0; /* null dataspace */
    int64_t np = 1;
    for (int k = 0; k < rank; k++) {
        uint64_t d = le64(ds + dims_at + 8 * (size_t)k);
        if (d > (uint64_t)INT32_MAX || (d && np > INT32_MAX / (int64_t)d))
            return -1;
        np *= (int64_t)d;
    }
    return np;
}

/* A datatype message t[0..n) of the classes saw-gen writes, its encoded length consistent
 * with its class: fixed-point 0, floating-point 1, string 3, compound 6, reference 7,
 * variable-length 9, array 10. Returns the size of one element, 0 if malformed. */
static uint32_t type_size(const unsigned char *t, size_t n)
{
    if (n < 8 || (t[0] >> 4) < 1 || (t[0] >> 4) > 3)
        return 0;
    uint32_t cls = t[0] & 0x0f, size = le32(t + 4);
    static const size_t min_len[11] = {12, 20, 0, 8, 0, 0, 8, 8, 0, 16, 8};
    if (cls > 10 || min_len[cls] == 0 || n < min_len[cls] || size == 0)
        return 0;
    return size;
}

/* One attribute message body b[0..n) (version 1 only: saw-gen writes no other): its parts
 * consistently sized, and if its type is variable-length, every element bounded and
 * checked against its heap object. */
static int check_attr_message(loader *L, const char *obj, const unsigned char *b, size_t n)
{
    if (n < 8 || b[0] != 1)
        return fail(L, SAW_E_HDF5, "%s: attribute message version %d; saw tables use version 1",
                    obj, n ? b[0] : -1);
    size_t nlen = le16(b + 2), tlen = le16(b + 4), slen = le16(b + 6);
    size_t t_at = 8 + pad8(nlen), s_at = t_at + pad8(tlen), d_at = s_at + pad8(slen);
    if (nlen < 1 || d_at > n || strnlen((const char *)b + 8, nlen) != nlen - 1)
        return fail(L, SAW_E_HDF5, "%s: malformed attribute message", obj);
    const char *name = (const char *)b + 8;
    char what[200];
    snprintf(what, sizeof what, "%s: attribute '%s'", obj, printable(name, L->name));
    const unsigned char *t = b + t_at;
    uint64_t esize = type_size(t, tlen);
    int64_t np = space_points(b + s_at, slen);
    if (esize == 0 || np < 0)
        return fail(L, SAW_E_HDF5, "%s: malformed attribute message", what);
    if ((uint64_t)np * esize > MAX_ATTR_BYTES)
        return fail(L, SAW_E_HDF5,
                    "%s: %llu bytes of stored values, more than the %d a saw table attribute may "
                    "hold",
                    what, (unsigned long long)np * esize, MAX_ATTR_BYTES);
    if ((uint64_t)np * esize > n - d_at)
        return fail(L, SAW_E_HDF5, "%s: malformed attribute message", what);
    if ((t[0] & 0x0f) != 9) /* not variable-length */
        return SAW_OK;
    /* HDF5 sizes the buffer from the base type's size (the "character" of a string too). */
    uint64_t base = type_size(t + 8, tlen - 8);
    if (esize != 16 || base < 1 || base > 8 || ((t[1] & 0x0f) == 1 && base != 1))
        return fail(L, SAW_E_HDF5, "%s: malformed variable-length attribute", what);
    uint64_t limit = strcmp(name, "config_text") == 0 ? SAW_IO_TEXT_MAX : MAX_ATTR_BYTES;
    uint64_t total = 0;
    for (int64_t e = 0; e < np; e++) {
        const unsigned char *v = b + d_at + 16 * (size_t)e;
        uint64_t bytes = (uint64_t)le32(v) * base;
        total += bytes;
        if (total > limit)
            return fail(L, SAW_E_HDF5,
                        "%s: variable-length values of %llu bytes, more than the %llu a saw "
                        "table attribute may hold",
                        what, (unsigned long long)total, (unsigned long long)limit);
        int rc = bytes ? check_heap_object(L, what, le64(v + 4), le32(v + 12), bytes) : SAW_OK;
        if (rc != SAW_OK)
            return rc;
    }
    return SAW_OK;
}

/* Walk the version-1 object header of obj (named what) at addr: every chunk inside the
 * file, bounded counts, every attribute message checked. */
static int walk_header(loader *L, const char *what, haddr_t addr)
{
    const unsigned char *h;
    if (!in_image(L, addr, 16, &h) || h[0] != 1)
        return fail(L, SAW_E_HDF5, "%s: object header not in the format saw tables use (version 1)",
                    what);
    uint64_t at[OH_MAX_CHUNKS], size[OH_MAX_CHUNKS];
    int nchunks = 1;
    unsigned nmsg = le16(h + 2), seen = 0;
    if (nmsg > OH_MAX_MESSAGES)
        return fail(L, SAW_E_HDF5,
                    "%s: %u messages in its object header, more than the %d a saw table object "
                    "may have",
                    what, nmsg, OH_MAX_MESSAGES);
    at[0] = addr + 16;
    size[0] = le32(h + 8);
    for (int c = 0; c < nchunks; c++) {
        const unsigned char *p;
        if (!in_image(L, at[c], size[c], &p))
            return fail(L, SAW_E_HDF5, "%s: object header runs past the end of the file", what);
        for (uint64_t off = 0; off + 8 <= size[c];) {
            unsigned type = le16(p + off), len = le16(p + off + 2), flags = p[off + 4];
            const unsigned char *body = p + off + 8;
            if (len > size[c] - off - 8 || ++seen > nmsg)
                return fail(L, SAW_E_HDF5, "%s: malformed object header", what);
            int rc = SAW_OK;
            if (type == 0x10) { /* continuation: the next chunk */
                if (len < 16 || nchunks == OH_MAX_CHUNKS)
                    return fail(L, SAW_E_HDF5, "%s: malformed object header", what);
                at[nchunks] = le64(body);
                size[nchunks++] = le64(body + 8);
            } else if (type == 0x0c) {
                rc = flags & 2 ? fail(L, SAW_E_HDF5, "%s: shared attribute message", what)
                               : check_attr_message(L, what, body, len);
            }
            if (rc != SAW_OK)
                return rc;
            off += 8 + (uint64_t)len;
        }
    }
    return SAW_OK;
}

/* Read one scalar string attribute into a malloc'ed string (NULL with L->err set). Fixed
 * strings are bounded by their stored size (checked by the caller), variable-length ones
 * after the read by their length: limit bytes. */
static char *read_str_attr(loader *L, hid_t a, hid_t ft, const char *name, size_t limit)
{
    char *str = NULL;
    hid_t mt = H5Tcopy(H5T_C_S1);
    if (H5Tis_variable_str(ft) > 0) {
        H5Tset_size(mt, H5T_VARIABLE);
        H5Tset_cset(mt, H5Tget_cset(ft));
        char *p = NULL;
        if (H5Aread(a, mt, &p) >= 0) {
            if (p && strlen(p) > limit)
                fail(L, SAW_E_HDF5,
                     "root attribute '%s': a string of %zu bytes, more than the %zu a saw table "
                     "attribute may hold",
                     printable(name, L->name), strlen(p), limit);
            else if (!(str = dup_str(p ? p : "")))
                fail(L, SAW_E_NOMEM, "out of memory reading attributes");
            H5free_memory(p);
        }
    } else {
        size_t n = H5Tget_size(ft);
        H5Tset_size(mt, n + 1);
        H5Tset_strpad(mt, H5T_STR_NULLTERM);
        str = calloc(n + 2, 1);
        if (!str)
            fail(L, SAW_E_NOMEM, "out of memory reading attributes");
        else if (H5Aread(a, mt, str) < 0)
            str = (free(str), NULL);
    }
    H5Tclose(mt);
    return str;
}

/* Read one root attribute: strings (fixed or variable length) and numeric scalars, each
 * bounded before it is read; a numeric type that cannot be converted safely is refused.
 * Other kinds are ignored (a newer generator may add them). */
static herr_t read_attr(hid_t loc, const char *name, const H5A_info_t *info, void *ctx)
{
    loader *L = ctx;
    saw_table *t = L->t;
    if (strlen(name) > MAX_NAME || info->data_size > MAX_ATTR_BYTES) {
        fail(L, SAW_E_HDF5,
             "root attribute '%s': %zu-byte name, %llu bytes stored: more than a saw table "
             "attribute may hold (%d, %d)",
             printable(name, L->name), strlen(name), (unsigned long long)info->data_size, MAX_NAME,
             MAX_ATTR_BYTES);
        return -1;
    }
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
        size_t limit = strcmp(name, "config_text") == 0 ? SAW_IO_TEXT_MAX : MAX_STRING;
        str = read_str_attr(L, a, ft, name, limit);
        have = str != NULL;
    } else if ((cls == H5T_INTEGER || cls == H5T_FLOAT) && npts == 1) {
        if (sane_numeric_type(ft))
            have = H5Aread(a, H5T_NATIVE_DOUBLE, &num) >= 0;
        else /* dropping it would hide it; reading it would overrun inside HDF5 */
            fail(L, SAW_E_HDF5,
                 "root attribute '%s': a %zu-byte %s type HDF5 cannot convert safely "
                 "(precision %zu, offset %d bits)",
                 printable(name, L->name), H5Tget_size(ft),
                 cls == H5T_INTEGER ? "integer" : "floating-point", H5Tget_precision(ft),
                 H5Tget_offset(ft));
    }
    H5Sclose(sp);
    H5Tclose(ft);
    H5Aclose(a);
    if (L->failed)
        return -1;
    if (!have) {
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
        fail(L, SAW_E_NOMEM, "out of memory reading attributes");
        return -1;
    }
    t->attrs = na;
    t->attrs[t->nattrs++] = (attr){nm, str, str ? NAN : num};
    return 0;
}

/* Only hard links: a soft or external link could lead outside the verified bytes. */
static herr_t check_link(hid_t g, const char *name, const H5L_info_t *li, void *ctx)
{
    (void)g;
    loader *L = ctx;
    if (li->type == H5L_TYPE_HARD)
        return 0;
    fail(L, SAW_E_HDF5,
         "'%s' is %s link: a saw table holds only hard links (a link could lead outside the "
         "verified file)",
         printable(name, L->name),
         li->type == H5L_TYPE_SOFT       ? "a soft"
         : li->type == H5L_TYPE_EXTERNAL ? "an external"
                                         : "a user-defined");
    return -1;
}

/* The root group, bounded before anything in it is read. */
static int check_root(loader *L)
{
    H5G_info_t gi;
    H5O_info_t oi;
    if (H5Gget_info(L->file, &gi) < 0 || H5Oget_info2(L->file, &oi, H5O_INFO_NUM_ATTRS) < 0)
        return fail(L, SAW_E_HDF5, "cannot read the root group: %s", h5_reason(L->why));
    if (gi.nlinks > MAX_LINKS)
        return fail(L, SAW_E_HDF5,
                    "root group has %llu links, more than the %d a saw table may have",
                    (unsigned long long)gi.nlinks, MAX_LINKS);
    if (oi.num_attrs > MAX_ROOT_ATTRS)
        return fail(L, SAW_E_HDF5,
                    "root group has %llu attributes, more than the %d a saw table may have",
                    (unsigned long long)oi.num_attrs, MAX_ROOT_ATTRS);
    hsize_t idx = 0;
    if (H5Literate(L->file, H5_INDEX_NAME, H5_ITER_INC, &idx, check_link, L) < 0 || L->failed)
        return L->failed ? L->err->code
                         : fail(L, SAW_E_HDF5, "cannot list the root group: %s", h5_reason(L->why));
    return SAW_OK;
}

static const char *layout_name(H5D_layout_t l)
{
    return l == H5D_COMPACT   ? "compact"
           : l == H5D_CHUNKED ? "chunked"
           : l == H5D_VIRTUAL ? "virtual"
                              : "unknown";
}

/* A dataset's storage is what saw-gen writes, checked before its values are read: no
 * external files, contiguous (not virtual, chunked or filtered), every value written (the
 * allocated size is points x element size: an unwritten dataset reads as fill values) and
 * inside the verified bytes; few attributes. */
static int check_storage(loader *L, hid_t d, const char *name)
{
    hid_t dcpl = H5Dget_create_plist(d), sp = H5Dget_space(d), ty = H5Dget_type(d);
    H5D_layout_t lay = dcpl >= 0 ? H5Pget_layout(dcpl) : H5D_LAYOUT_ERROR;
    int next = dcpl >= 0 ? H5Pget_external_count(dcpl) : -1;
    int nfil = dcpl >= 0 ? H5Pget_nfilters(dcpl) : -1;
    hssize_t np = sp >= 0 ? H5Sget_simple_extent_npoints(sp) : -1;
    size_t es = ty >= 0 ? H5Tget_size(ty) : 0;
    hsize_t got = H5Dget_storage_size(d);
    haddr_t off = H5Dget_offset(d);
    H5O_info_t oi;
    int nattr = H5Oget_info2(d, &oi, H5O_INFO_NUM_ATTRS) < 0
                    ? -1
                    : (int)(oi.num_attrs > INT_MAX ? INT_MAX : oi.num_attrs);
    if (dcpl >= 0)
        H5Pclose(dcpl);
    if (sp >= 0)
        H5Sclose(sp);
    if (ty >= 0)
        H5Tclose(ty);
    H5Eclear2(H5E_DEFAULT);
    if (next != 0)
        return fail(L, SAW_E_HDF5,
                    "dataset '%s' keeps its values in external files: a saw table holds its "
                    "values inside the file",
                    name);
    if (lay != H5D_CONTIGUOUS || nfil != 0)
        return fail(L, SAW_E_HDF5,
                    "dataset '%s': %s layout with %d filters; saw tables store datasets "
                    "contiguously, unfiltered",
                    name, lay == H5D_CONTIGUOUS ? "contiguous" : layout_name(lay), nfil);
    if (nattr < 0 || nattr > MAX_DSET_ATTRS)
        return fail(L, SAW_E_HDF5, "dataset '%s': %d attributes, more than the %d allowed", name,
                    nattr, MAX_DSET_ATTRS);
    double want = (double)np * (double)es;
    if (np < 0 || (double)got != want)
        return fail(L, SAW_E_HDF5,
                    "dataset '%s': %llu bytes of values stored for %lld points of %zu bytes: "
                    "never written or cut short",
                    name, (unsigned long long)got, (long long)np, es);
    if (off == HADDR_UNDEF || off < SAW_TABLE_USERBLOCK || off > L->len || got > L->len - off)
        return fail(L, SAW_E_HDF5, "dataset '%s': its %llu bytes of values lie outside the file",
                    name, (unsigned long long)got);
    return SAW_OK;
}

/* Open a dataset, check rank/shape/class and storage; returns the id or sets err. */
static hid_t open_dataset(loader *L, const char *name, int rank, const hsize_t *dims,
                          H5T_class_t want)
{
    if (H5Lexists(L->file, name, H5P_DEFAULT) <= 0) {
        H5Eclear2(H5E_DEFAULT);
        saw_error_set(L->err, SAW_E_HDF5, "%s: not a complete saw table: dataset '%s' missing",
                      L->path, name);
        return -1;
    }
    /* Its header is parsed by H5Dopen2 itself: walk it first, found through the hard link
     * (reading the link reads the group, not the object). */
    H5L_info_t li;
    char what[64];
    snprintf(what, sizeof what, "dataset '%s'", name);
    if (H5Lget_info(L->file, name, &li, H5P_DEFAULT) < 0 || li.type != H5L_TYPE_HARD) {
        H5Eclear2(H5E_DEFAULT);
        saw_error_set(L->err, SAW_E_HDF5, "%s: %s is not a hard link to a dataset", L->path, what);
        return -1;
    }
    if (walk_header(L, what, li.u.address) != SAW_OK)
        return -1;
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
            saw_error_set(L->err, SAW_E_HDF5, "%s: dataset '%s': rank %d, expected %d%s", L->path,
                          name, r, rank, rank == 1 ? " with at least one point" : "");
        H5Dclose(d);
        return -1;
    }
    if (cls != want) {
        saw_error_set(L->err, SAW_E_HDF5, "%s: dataset '%s': expected %s values", L->path, name,
                      want == H5T_FLOAT ? "floating-point" : "integer");
        H5Dclose(d);
        return -1;
    }
    if (check_storage(L, d, name) != SAW_OK) {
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

/* The axis is a dimension scale: its CLASS attribute is the 16-byte fixed string
 * "DIMENSION_SCALE" that H5DSset_scale writes. Checked here rather than by H5DSis_scale,
 * which frees its buffer twice on some malformed CLASS attributes (HDF5 1.10.8; found by
 * tests/fuzz/fuzz_table). */
static int is_scale(hid_t d)
{
    if (H5Aexists(d, "CLASS") <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return 0;
    }
    hid_t a = H5Aopen(d, "CLASS", H5P_DEFAULT);
    hid_t t = a >= 0 ? H5Aget_type(a) : -1, s = a >= 0 ? H5Aget_space(a) : -1;
    char buf[32] = "";
    int ok = t >= 0 && s >= 0 && H5Tget_class(t) == H5T_STRING && H5Tis_variable_str(t) == 0 &&
             H5Tget_size(t) == 16 && H5Sget_simple_extent_npoints(s) == 1;
    if (ok) {
        hid_t mt = H5Tcopy(H5T_C_S1);
        ok = mt >= 0 && H5Tset_size(mt, 16) >= 0 && H5Aread(a, mt, buf) >= 0 &&
             strcmp(buf, "DIMENSION_SCALE") == 0; /* buf[16..31] stay NUL */
        if (mt >= 0)
            H5Tclose(mt);
    }
    if (s >= 0)
        H5Sclose(s);
    if (t >= 0)
        H5Tclose(t);
    if (a >= 0)
        H5Aclose(a);
    H5Eclear2(H5E_DEFAULT);
    return ok;
}

/* Read the axes (their values are checked with the grid by saw_table_check_grid). */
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
        if (n > SAW_TABLE_AXIS_MAX)
            return saw_error_set(L->err, SAW_E_HDF5, "%s: axis '%s': %llu points, more than %d",
                                 L->path, nm, (unsigned long long)n, SAW_TABLE_AXIS_MAX);
        t->n[a] = (int)n;
        t->ax[a] = malloc(n * sizeof(double));
        if (!t->ax[a])
            return saw_error_set(L->err, SAW_E_NOMEM, "%s: out of memory", L->path);
        if (H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, t->ax[a]) < 0)
            return saw_error_set(L->err, SAW_E_HDF5, "%s: cannot read axis '%s': %s", L->path, nm,
                                 h5_reason(L->why));
        if (!is_scale(d)) {
            H5Eclear2(H5E_DEFAULT);
            return saw_error_set(L->err, SAW_E_HDF5, "%s: axis '%s' is not a dimension scale",
                                 L->path, nm);
        }
    }
    return SAW_OK;
}

/* Interpolation data of the (checked) axes. */
static int index_axes(loader *L)
{
    saw_table *t = L->t;
    size_t cells = 0;
    for (int a = 0; a < SAW_TABLE_NAXES; a++)
        cells += (size_t)(t->n[a] > 1 ? t->n[a] - 1 : 1) + (size_t)t->n[a] + 1;
    t->rinv = malloc(cells * sizeof(double));
    if (!t->rinv)
        return saw_error_set(L->err, SAW_E_NOMEM, "%s: out of memory", L->path);
    double *r = t->rinv;
    for (int a = 0; a < SAW_TABLE_NAXES; a++) {
        const double *v = t->ax[a];
        int n = t->n[a];
        t->x0[a] = v[0];
        t->uniform[a] = detect_uniform(v, n, &t->inv_h[a]);
        t->ncell[a] = n > 1 ? n - 1 : 1;
        for (int i = 0; i < t->ncell[a]; i++)
            r[i] = n > 1 ? 1.0 / (v[i + 1] - v[i]) : 0.0;
        /* The breakpoints padded with one more: a single-point axis then has the one cell
         * [v[0], next double) of reciprocal 0, which holds x = v[0] only, so bracket and
         * cell_fraction need no test of n (t = 0 there). */
        double *vp = r + t->ncell[a];
        memcpy(vp, v, (size_t)n * sizeof(double));
        vp[n] = n > 1 ? INFINITY : nextafter(v[0], INFINITY);
        t->ai[a] = (axis_info){vp, r, v[0], v[n - 1], t->inv_h[a], n, t->ncell[a], t->uniform[a]};
        r = vp + n + 1;
    }
    /* Affine axes (see struct saw_table): the vector locate computes the nodes it compares
     * against as fma(i, h, v[0]) instead of reading them, which gives the same bits only
     * when every node is exactly that, hence the check node by node. */
    t->affine = 1;
    for (int a = 0; a < SAW_TABLE_NAXES; a++) {
        const axis_info *ax = &t->ai[a];
        const int n = ax->n;
        int ok = n >= 2 && ax->uniform;
        const double h = ok ? (ax->v[n - 1] - ax->v[0]) / (double)(n - 1) : 0.0;
        for (int k = 0; ok && k < n; k++)
            ok = fma((double)k, h, ax->v[0]) == ax->v[k];
        for (int i = 0; ok && i < ax->ncell; i++)
            ok = ax->rinv[i] == ax->rinv[0];
        t->affine &= ok;
        t->aff_lo[a] = ax->lo;
        t->aff_hi[a] = ax->hi;
        t->aff_inv_h[a] = ax->inv_h;
        t->aff_h[a] = h;
        t->aff_rinv[a] = ax->rinv[0];
        t->aff_last[a] = (double)(ax->ncell - 1);
    }
    /* node indices in 32-bit lanes */
    double nodes = 1.0;
    for (int a = 0; a < SAW_TABLE_NAXES; a++)
        nodes *= (double)t->n[a];
    t->affine &= nodes <= (double)INT32_MAX;
    t->aff_stride[3] = 1;
    for (int a = 2; a >= 0; a--)
        t->aff_stride[a] = t->affine ? t->aff_stride[a + 1] * t->n[a + 1] : 0;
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

/* Open, check and read one 4-D dataset into buf (mem_type elements). */
static int read_4d(loader *L, const char *name, const hsize_t dims[4], H5T_class_t cls,
                   hid_t mem_type, void *buf)
{
    hid_t d = open_dataset(L, name, 4, dims, cls);
    if (d < 0)
        return L->err->code;
    int rc = check_scales(L, d, name);
    if (rc == SAW_OK && H5Dread(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0)
        rc = saw_error_set(L->err, SAW_E_HDF5, "%s: cannot read dataset '%s': %s", L->path, name,
                           h5_reason(L->why));
    H5Dclose(d);
    return rc;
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
    /* Every value must be stored in the file (checked per dataset before it is read), so a
     * grid whose values cannot fit in it is refused before anything is allocated for them. */
    if (value_bytes((double)nn) > (double)L->len)
        return saw_error_set(L->err, SAW_E_HDF5,
                             "%s: grid of %zu nodes needs %.0f bytes of values, more than the "
                             "file's %zu bytes",
                             L->path, nn, value_bytes((double)nn), L->len);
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
    int rc = read_4d(L, "status", dims, H5T_INTEGER, H5T_NATIVE_INT32, t->status);
    if (rc == SAW_OK)
        rc = read_4d(L, "iterations", dims, H5T_INTEGER, H5T_NATIVE_INT32, t->iterations);
    for (int k = 0; k < SAW_TABLE_NOUT && rc == SAW_OK; k++) {
        rc = read_4d(L, columns[k].name, dims, H5T_FLOAT, H5T_NATIVE_DOUBLE, col);
        /* Every output of a non-converged node is NaN: the BADCELL invariant. */
        for (size_t i = 0; rc == SAW_OK && i < nn; i++)
            t->data[i * SAW_TABLE_NOUT + (size_t)k] = t->status[i] == 0 ? col[i] : NAN;
    }
    free(col);
    if (rc == SAW_OK) {
        const double *ax[SAW_TABLE_NAXES] = {t->ax[0], t->ax[1], t->ax[2], t->ax[3]};
        rc = saw_table_check_nodes(L->path, t->n, ax, t->data, t->status, t->iterations, L->err);
    }
    return rc;
}

static const attr *find_attr(const saw_table *t, const char *name)
{
    for (int i = 0; i < t->nattrs; i++)
        if (!strcmp(t->attrs[i].name, name))
            return &t->attrs[i];
    return NULL;
}

/* schema_version: reported as what it is when it is not this build's integer. */
static int check_schema(loader *L)
{
    const attr *a = find_attr(L->t, root_attrs[SAW_TA_SCHEMA_VERSION].name);
    if (!a || a->str)
        return saw_error_set(L->err, SAW_E_HDF5,
                             "%s: not a saw table: no numeric root attribute 'schema_version'",
                             L->path);
    if (a->num != floor(a->num))
        return saw_error_set(L->err, SAW_E_HDF5,
                             "%s: root attribute 'schema_version' = %.17g is not an integer "
                             "(this build reads schema %d)",
                             L->path, a->num, SAW_TABLE_SCHEMA_VERSION);
    if (a->num != SAW_TABLE_SCHEMA_VERSION)
        return saw_error_set(L->err, SAW_E_HDF5,
                             "%s: table schema version %.17g is not known (this build reads %d)",
                             L->path, a->num, SAW_TABLE_SCHEMA_VERSION);
    return SAW_OK;
}

/* aero_model: absent (an older table, strip) or one of the models' names, so that
 * saw_table_aero_model always names a model. The value itself is not echoed: it is file
 * text, and messages reach terminals unescaped. */
static int check_aero_model(loader *L)
{
    const char *name = root_attrs[SAW_TA_AERO_MODEL].name;
    const attr *a = find_attr(L->t, name);
    if (!a || (a->str && (!strcmp(a->str, "strip") || !strcmp(a->str, "vlm"))))
        return SAW_OK;
    return saw_error_set(L->err, SAW_E_HDF5,
                         "%s: root attribute '%s' %s: a saw table's model is strip or vlm", L->path,
                         name, a->str ? "names no known model" : "is a number");
}

/* The aircraft constants, present as numbers (their values: saw_table_check_grid). */
static int load_consts(loader *L, saw_table_consts *c)
{
    static const int ids[5] = {SAW_TA_S, SAW_TA_B, SAW_TA_IXX, SAW_TA_RHO, SAW_TA_MASS};
    double *dst[5] = {&c->S_m2, &c->b_m, &c->Ixx_kgm2, &c->rho_kg_m3, &c->mass_kg};
    for (int i = 0; i < 5; i++) {
        const char *name = root_attrs[ids[i]].name;
        const attr *a = find_attr(L->t, name);
        if (!a || a->str)
            return saw_error_set(L->err, SAW_E_HDF5,
                                 "%s: root attribute '%s' %s: a saw table records the aircraft "
                                 "constants of its derived columns as numbers",
                                 L->path, name, a ? "is a string" : "missing");
        *dst[i] = a->num;
    }
    return SAW_OK;
}

/* The outputs saw_table_interp_pair interpolates (those a simulation's wings need, and lift
 * for the BADCELL test of finish), in record order: one 64-byte record per node. */
static const int pair_columns[SAW_TABLE_NPAIR] = {SAW_T_LIFT,         SAW_T_M,        SAW_T_PITCH,
                                                  SAW_T_DM_DTEF,      SAW_T_DM_DLEF,  SAW_T_DM_DP,
                                                  SAW_T_DLIFT_DALPHA, SAW_T_DM_DALPHA};

const int *saw_table_pair_columns(void)
{
    return pair_columns;
}

/* The compact copy of the records for saw_table_interp_pair: 8 of the 18 outputs, so that a
 * cell's 16 corners are 16 cache lines instead of 40 (several simulations stepped together
 * keep their cells in the first-level cache). */
static int pair_copy(loader *L)
{
    saw_table *t = L->t;
    _Static_assert(SAW_TABLE_NPAIR == 8, "a pair record is one 64-byte line");
    void *p = NULL;
    if (posix_memalign(&p, 64, t->nodes * SAW_TABLE_NPAIR * sizeof(double)) != 0)
        return saw_error_set(L->err, SAW_E_NOMEM, "%s: out of memory (%zu nodes)", L->path,
                             t->nodes);
    t->pair_data = p;
    for (size_t i = 0; i < t->nodes; i++)
        for (int j = 0; j < SAW_TABLE_NPAIR; j++)
            t->pair_data[i * SAW_TABLE_NPAIR + (size_t)j] =
                t->data[i * SAW_TABLE_NOUT + (size_t)pair_columns[j]];
    return SAW_OK;
}

static int load_body(loader *L, const saw_table_load_options *o)
{
    saw_table *t = L->t;
    saw_error *err = L->err;
    int rc = check_root(L);
    if (rc != SAW_OK)
        return rc;
    hsize_t idx = 0;
    if (H5Aiterate2(L->file, H5_INDEX_NAME, H5_ITER_INC, &idx, read_attr, L) < 0 || L->failed) {
        if (!L->failed)
            return saw_error_set(err, SAW_E_HDF5, "%s: cannot read root attributes: %s", L->path,
                                 h5_reason(L->why));
        return err->code;
    }
    if ((rc = check_schema(L)) != SAW_OK || (rc = check_aero_model(L)) != SAW_OK)
        return rc;
    if (o && o->config_sha256) {
        const char *h = saw_table_attr(t, root_attrs[SAW_TA_CONFIG_SHA256].name);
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
    saw_table_consts c;
    if ((rc = load_consts(L, &c)) != SAW_OK || (rc = load_axes(L)) != SAW_OK)
        return rc;
    const double *ax[SAW_TABLE_NAXES] = {t->ax[0], t->ax[1], t->ax[2], t->ax[3]};
    if ((rc = saw_table_check_grid(L->path, t->n, ax, &c, err)) != SAW_OK)
        return rc;
    if ((rc = index_axes(L)) != SAW_OK || (rc = load_grid_data(L)) != SAW_OK)
        return rc;

    /* Corner offsets: constant strides of the node-major layout. An axis with a single
     * breakpoint has no upper corner: it points at the same node (weight 0 anyway). */
    long sv = t->n[3] > 1 ? 1 : 0;
    long sa = t->n[2] > 1 ? (long)t->n[3] : 0;
    long sl = t->n[1] > 1 ? (long)t->n[2] * t->n[3] : 0;
    long st = t->n[0] > 1 ? (long)t->n[1] * t->n[2] * t->n[3] : 0;
    for (int k = 0; k < 16; k++) {
        long node = ((k >> 3) & 1) * st + ((k >> 2) & 1) * sl + ((k >> 1) & 1) * sa + (k & 1) * sv;
        t->off[k] = node * SAW_TABLE_NOUT;
        t->pair_off[k] = node * SAW_TABLE_NPAIR;
    }
    return pair_copy(L);
}

static void pick_kernel(saw_table *t);
static void derive_setup(saw_table *t);

/* File-image callbacks that let the core driver use the caller's buffer in place: no copy,
 * no allocation, nothing freed (the loader owns and frees the buffer), read-only (no
 * resize). H5LTopen_file_image does the same but leaks 72 bytes per open in HDF5 1.10. */
typedef struct image {
    void *buf;
    size_t len;
} image;

static void *image_malloc(size_t size, H5FD_file_image_op_t op, void *udata)
{
    (void)op;
    const image *im = udata;
    return size == im->len ? im->buf : NULL;
}

static void *image_memcpy(void *dst, const void *src, size_t size, H5FD_file_image_op_t op,
                          void *udata)
{
    (void)size, (void)op, (void)udata;
    return dst == src ? dst : NULL; /* every "copy" is of the one buffer onto itself */
}

static void *image_realloc(void *ptr, size_t size, H5FD_file_image_op_t op, void *udata)
{
    (void)ptr, (void)size, (void)op, (void)udata;
    return NULL;
}

static herr_t image_free(void *ptr, H5FD_file_image_op_t op, void *udata)
{
    (void)ptr, (void)op, (void)udata;
    return 0;
}

static void *image_udata_copy(void *udata)
{
    return udata;
}
static herr_t image_udata_free(void *udata)
{
    (void)udata;
    return 0;
}

/* Open the verified bytes read-only with the core driver. */
static hid_t open_image(image *im)
{
    H5FD_file_image_callbacks_t cb = {image_malloc,
                                      image_memcpy,
                                      image_realloc,
                                      image_free,
                                      image_udata_copy,
                                      image_udata_free,
                                      im};
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS), f = -1;
    char name[64]; /* an identifier only: unique while the image is open */
    snprintf(name, sizeof name, "saw-table-image-%p", im->buf);
    if (fapl >= 0 && H5Pset_fapl_core(fapl, 1 << 16, 0) >= 0 &&
        H5Pset_file_image_callbacks(fapl, &cb) >= 0 &&
        H5Pset_file_image(fapl, im->buf, im->len) >= 0)
        f = H5Fopen(name, H5F_ACC_RDONLY, fapl);
    if (fapl >= 0)
        H5Pclose(fapl);
    return f;
}

/* Parse the verified image with HDF5 (the core driver reads our buffer in place, so what
 * HDF5 parses is exactly what was checked: the file cannot change in between). */
static int load_image(saw_table **out, const char *path, unsigned char *img, size_t len,
                      const saw_table_load_options *o, saw_error *err)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL); /* failures become messages, not stack prints */
    loader L;
    memset(&L, 0, sizeof L);
    L.path = path;
    L.img = img;
    L.len = len;
    L.err = err;
    for (int a = 0; a < SAW_TABLE_NAXES; a++)
        L.axis[a] = -1;
    /* The root group's header is parsed by H5Fopen itself: walk it first. Its address is
     * in the root symbol-table entry after the superblock's four addresses (checked by
     * check_superblock: version 0 or 1, 8-byte addresses). */
    const unsigned char *sb = img + SAW_TABLE_USERBLOCK;
    int rc = walk_header(&L, "root group", le64(sb + (sb[8] == 0 ? 24 : 28) + 32 + 8));
    if (rc != SAW_OK)
        return rc;
    image im = {img, len};
    L.file = open_image(&im);
    if (L.file < 0)
        return saw_error_set(err, SAW_E_HDF5, "%s: cannot open as HDF5 (corrupt?): %s", path,
                             h5_reason(L.why));
    L.t = calloc(1, sizeof *L.t);
    rc = L.t ? load_body(&L, o) : saw_error_set(err, SAW_E_NOMEM, "%s: out of memory", path);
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
    derive_setup(L.t);
    *out = L.t;
    return SAW_OK;
}

int saw_table_load(saw_table **out, const char *path, const saw_table_load_options *o,
                   saw_error *err)
{
    *out = NULL;
    char *img = NULL;
    size_t len = 0;
    int rc = saw_io_read(path, SAW_IO_TABLE_MAX, 0, &img, &len, err);
    if (rc != SAW_OK)
        return rc;
    rc = check_integrity(path, (const unsigned char *)img, len, err);
    if (rc == SAW_OK)
        rc = load_image(out, path, (unsigned char *)img, len, o, err);
    free(img);
    return rc;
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
 * round-off; others: the remembered cell, its neighbours, else bisection. The answer does
 * not depend on the remembered cell. Uniform axes do not read it: trying the remembered
 * cell first (here, or for all axes at once in locate) made a query read the cursor cells
 * the previous one had just written, and cost random points 40-60 % (140 -> 230 ns) for
 * 15 % along a trajectory; not kept. */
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

/* The 16-corner sum, one kernel per vector width (GCC vector extensions), factorised along
 * the corner bits: with corner q = 4h + l (h: its tef and lef bits, l: its alpha and speed
 * bits) the weight is w_q = hi[h] lo[l], so
 *   f = sum_h hi[h] S_h,   S_h = sum_l lo[l] f(corner 4h + l),
 * and every sum of four is formed as (a0 y0 + a1 y1) + (a2 y2 + a3 y3). From the fractions
 * the chain is then two such sums (multiply, multiply-add, add: ~10 cycles each) instead
 * of the 16 products w_q and 8 dependent multiply-adds, and 8 factors are broadcast
 * instead of 16 weights formed, stored and reloaded (the inner sums only need alpha's and
 * speed's fractions, so they start before tef's and lef's are known). A record of 18
 * doubles is summed as 8 + 4 (AVX-512) or 4 + 4 + 4 (AVX2) or six 2-wide vectors (SSE2)
 * when the derived columns 12..17 are formed afterwards (derive_columns overwrites them:
 * summing them was a third of the work), all 18 otherwise. Multiply-adds are fused where
 * the ISA has FMA (fp-contract in the instances below): results then differ between ISAs
 * by rounding only. At a node every factor is 0 or 1 (fractions exactly 0 or 1, see
 * locate), so each sum of four is one stored value plus zeros: exact. */
_Static_assert(SAW_TABLE_NOUT == 18, "the kernels handle records of 18 doubles");
_Static_assert(SAW_T_CL_P == 17 && SAW_T_L_DTEF == 12, "derived columns are 12..17");
typedef double v8d __attribute__((vector_size(64)));
typedef double v4d __attribute__((vector_size(32)));
typedef double v2d __attribute__((vector_size(16)));

/* Macros, not functions: a vector passed by value would change the ABI between ISAs. */
#define LD(v, p) memcpy(&(v), (p), sizeof(v))
#define ST(p, v) memcpy((p), &(v), sizeof(v))

/* (a0 y0 + a1 y1) + (a2 y2 + a3 y3), a scalar factor times a vector each. */
#define SUM4(a, y0, y1, y2, y3) (((a)[0] * (y0) + (a)[1] * (y1)) + ((a)[2] * (y2) + (a)[3] * (y3)))

/* The cell's four (tef, lef) corner pointers and three (alpha, speed) corner offsets, read
 * once into locals: the stores of the results (memcpy) may alias the table, so offsets
 * read through o after one would be read again. Every record address is then a pointer
 * plus an offset plus a constant: one addressing mode, no address arithmetic. */
#define CORNER_SETUP(base, o)                                                                      \
    const long o1_ = (o)[1], o2_ = (o)[2], o3_ = (o)[3];                                           \
    const double *const q0_ = (base), *const q1_ = q0_ + (o)[4], *const q2_ = q0_ + (o)[8],        \
                        *const q3_ = q0_ + (o)[12]

/* The inner sum S over the four (alpha, speed) corners of outputs j.. at q. */
#define SUM_INNER(T, q, j, lo, s)                                                                  \
    do {                                                                                           \
        T y0_, y1_, y2_, y3_;                                                                      \
        LD(y0_, (q) + (j)), LD(y1_, (q) + o1_ + (j)), LD(y2_, (q) + o2_ + (j));                    \
        LD(y3_, (q) + o3_ + (j));                                                                  \
        s = SUM4(lo, y0_, y1_, y2_, y3_);                                                          \
    } while (0)

/* Outputs j .. j + width(T) - 1 of the cell set up by CORNER_SETUP, into out + dst. */
#define CORNER_COL(T, j, lo, hi, out, dst)                                                         \
    do {                                                                                           \
        T s0_, s1_, s2_, s3_, f_;                                                                  \
        SUM_INNER(T, q0_, j, lo, s0_);                                                             \
        SUM_INNER(T, q1_, j, lo, s1_);                                                             \
        SUM_INNER(T, q2_, j, lo, s2_);                                                             \
        SUM_INNER(T, q3_, j, lo, s3_);                                                             \
        f_ = SUM4(hi, s0_, s1_, s2_, s3_);                                                         \
        ST((out) + (dst), f_);                                                                     \
    } while (0)

#define CORNER_SUM_8(base, o, lo, hi, out, all)                                                    \
    do {                                                                                           \
        CORNER_SETUP(base, o);                                                                     \
        CORNER_COL(v8d, 0, lo, hi, out, 0);                                                        \
        if (all) {                                                                                 \
            CORNER_COL(v8d, 8, lo, hi, out, 8);                                                    \
            CORNER_COL(v2d, 16, lo, hi, out, 16);                                                  \
        } else {                                                                                   \
            CORNER_COL(v4d, 8, lo, hi, out, 8);                                                    \
        }                                                                                          \
    } while (0)

#define CORNER_SUM_4(base, o, lo, hi, out, all)                                                    \
    do {                                                                                           \
        CORNER_SETUP(base, o);                                                                     \
        CORNER_COL(v4d, 0, lo, hi, out, 0);                                                        \
        CORNER_COL(v4d, 4, lo, hi, out, 4);                                                        \
        CORNER_COL(v4d, 8, lo, hi, out, 8);                                                        \
        if (all) {                                                                                 \
            CORNER_COL(v4d, 12, lo, hi, out, 12);                                                  \
            CORNER_COL(v2d, 16, lo, hi, out, 16);                                                  \
        }                                                                                          \
    } while (0)

#define CORNER_SUM_2(base, o, lo, hi, out, all)                                                    \
    do {                                                                                           \
        CORNER_SETUP(base, o);                                                                     \
        _Pragma("GCC unroll 6") for (int j_ = 0; j_ < 12; j_ += 2)                                 \
            CORNER_COL(v2d, j_, lo, hi, out, j_);                                                  \
        if (all) {                                                                                 \
            _Pragma("GCC unroll 3") for (int j_ = 12; j_ < 18; j_ += 2)                            \
                CORNER_COL(v2d, j_, lo, hi, out, j_);                                              \
        }                                                                                          \
    } while (0)

/* The corner sums of saw_table_interp_pair over the compact records (8 outputs): per
 * output, the same operations as the kernels above make on it (only the vector width
 * differs), so the same bits; the results are put back at the outputs' places in out. */
#define PAIR_SCATTER(r, out)                                                                       \
    do {                                                                                           \
        _Pragma("GCC unroll 8") for (int j_ = 0; j_ < SAW_TABLE_NPAIR;                             \
                                     j_++)(out)[pair_columns[j_]] = (r)[j_];                       \
    } while (0)

#define CORNER_SUM_8_PAIR(base, o, lo, hi, out)                                                    \
    do {                                                                                           \
        CORNER_SETUP(base, o);                                                                     \
        double r_[SAW_TABLE_NPAIR];                                                                \
        CORNER_COL(v8d, 0, lo, hi, r_, 0);                                                         \
        PAIR_SCATTER(r_, out);                                                                     \
    } while (0)

#define CORNER_SUM_4_PAIR(base, o, lo, hi, out)                                                    \
    do {                                                                                           \
        CORNER_SETUP(base, o);                                                                     \
        double r_[SAW_TABLE_NPAIR];                                                                \
        CORNER_COL(v4d, 0, lo, hi, r_, 0);                                                         \
        CORNER_COL(v4d, 4, lo, hi, r_, 4);                                                         \
        PAIR_SCATTER(r_, out);                                                                     \
    } while (0)

#define CORNER_SUM_2_PAIR(base, o, lo, hi, out)                                                    \
    do {                                                                                           \
        CORNER_SETUP(base, o);                                                                     \
        double r_[SAW_TABLE_NPAIR];                                                                \
        _Pragma("GCC unroll 4") for (int j_ = 0; j_ < 8; j_ += 2)                                  \
            CORNER_COL(v2d, j_, lo, hi, r_, j_);                                                   \
        PAIR_SCATTER(r_, out);                                                                     \
    } while (0)

/* The position t in [0, 1] of x in cell i (v[i] <= x <= v[i+1]): (x - v[i]) times the
 * cell's stored reciprocal width, a multiply where a division was (13 cycles of latency
 * and of the divider on the chain of every query). At the lower node x - v[i] = 0: t = 0
 * exactly; at the upper node (only the last cell reaches it) the product may miss 1 by an
 * ulp, so t = 1 is taken there: a query on a node still gets weights 0 and 1 and returns
 * the node's values bit for bit. Elsewhere t is within an ulp or so of the quotient. A
 * single-point axis has t = 0 (rinv 0; v[1] is the double after v[0]). */
static inline __attribute__((always_inline)) double cell_fraction(const axis_info *ax, int i,
                                                                  double x)
{
    const double t = (x - ax->v[i]) * ax->rinv[i];
    return x == ax->v[i + 1] ? 1.0 : t;
}

/* Everything of a query but the corner sum: range test, clamping, brackets, weights. Fills
 * the weight factors hi (tef, lef) and lo (alpha, speed) and returns the index of the
 * cell's first node, or a negative status (SAW_E_DOMAIN, out set to NaN). *flags gets the
 * clamp bits. */
static inline __attribute__((always_inline)) long locate(const saw_table *t, saw_table_cursor *c,
                                                         const double x[SAW_TABLE_NAXES],
                                                         double out[SAW_TABLE_NOUT], double hi[4],
                                                         double lo[4], int *flags, double *speed)
{
    int cell[SAW_TABLE_NAXES];
    double tt[SAW_TABLE_NAXES];
    double xc[SAW_TABLE_NAXES] = {x[0], x[1], x[2], x[3]};
    *flags = 0;
    /* The range test for all axes first: the common in-range case takes one branch. */
    int inside = 1;
#pragma GCC unroll 4
    for (int a = 0; a < SAW_TABLE_NAXES; a++)
        inside &= (xc[a] >= t->ai[a].lo) & (xc[a] <= t->ai[a].hi);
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
#pragma GCC unroll 4
    for (int a = 0; a < SAW_TABLE_NAXES; a++) {
        const axis_info *ax = &t->ai[a];
        const int i = bracket(ax, xc[a], c->cell[a]);
        cell[a] = i;
        tt[a] = cell_fraction(ax, i, xc[a]);
    }
#pragma GCC unroll 4
    for (int a = 0; a < SAW_TABLE_NAXES; a++)
        c->cell[a] = cell[a];
    c->queries++;
    *speed = xc[SAW_AX_SPEED];
    /* Weights w[q] = prod over axes of (bit ? t : 1 - t), bit 3 tef .. bit 0 speed, as the
     * product of a (tef, lef) factor hi[q >> 2] and an (alpha, speed) factor lo[q & 3]. */
    const double ut = 1.0 - tt[0], ul = 1.0 - tt[1], ua = 1.0 - tt[2], uv = 1.0 - tt[3];
    hi[0] = ut * ul, hi[1] = ut * tt[1], hi[2] = tt[0] * ul, hi[3] = tt[0] * tt[1];
    lo[0] = ua * uv, lo[1] = ua * tt[3], lo[2] = tt[2] * uv, lo[3] = tt[2] * tt[3];
    return (long)node_index(t, cell[0], cell[1], cell[2], cell[3]);
}

/* locate for a second query x that has the first one's alpha and speed (bitwise) and the
 * same refusal policy, the first one located (cursor c0, flags f0): only tef and lef are
 * tested, clamped and bracketed, and only the (tef, lef) factors hi formed; alpha and speed
 * take the first query's clamps, cells and (alpha, speed) factors lo, which locate would
 * compute again from the same values. The cursor ends as after locate(t, c, x, ...). */
static inline __attribute__((always_inline)) long
locate_second(const saw_table *t, saw_table_cursor *c, const double x[SAW_TABLE_NAXES],
              double out[SAW_TABLE_NOUT], double hi[4], int *flags, const saw_table_cursor *c0,
              int f0)
{
    int cell[2];
    double xc[2] = {x[0], x[1]};
    int inside = 1;
#pragma GCC unroll 2
    for (int a = 0; a < 2; a++)
        inside &= (xc[a] >= t->ai[a].lo) & (xc[a] <= t->ai[a].hi);
    *flags = 0;
    if (__builtin_expect(!inside, 0)) {
        for (int a = 0; a < 2; a++) {
            const axis_info *ax = &t->ai[a];
            if (!(xc[a] >= ax->lo && xc[a] <= ax->hi) && (c->refuse || isnan(xc[a]))) {
                for (int k = 0; k < SAW_TABLE_NOUT; k++)
                    out[k] = NAN;
                c->queries++;
                return SAW_E_DOMAIN;
            }
        }
        for (int a = 0; a < 2; a++) {
            const axis_info *ax = &t->ai[a];
            if (xc[a] >= ax->lo && xc[a] <= ax->hi)
                continue;
            xc[a] = xc[a] < ax->lo ? ax->lo : ax->hi;
            *flags |= SAW_TABLE_CLAMPED(a);
            c->clamped[a]++;
        }
    }
    for (int a = 2; a < 4; a++)
        if (f0 & SAW_TABLE_CLAMPED(a)) {
            *flags |= SAW_TABLE_CLAMPED(a);
            c->clamped[a]++;
        }
    double tt[2];
#pragma GCC unroll 2
    for (int a = 0; a < 2; a++) {
        const axis_info *ax = &t->ai[a];
        const int i = bracket(ax, xc[a], c->cell[a]);
        cell[a] = i;
        tt[a] = cell_fraction(ax, i, xc[a]);
    }
    const double tt0 = tt[0], tt1 = tt[1];
    c->cell[0] = cell[0];
    c->cell[1] = cell[1];
    c->cell[2] = c0->cell[2];
    c->cell[3] = c0->cell[3];
    c->queries++;
    const double ut = 1.0 - tt0, ul = 1.0 - tt1;
    hi[0] = ut * ul, hi[1] = ut * tt1, hi[2] = tt0 * ul, hi[3] = tt0 * tt1;
    return (long)node_index(t, cell[0], cell[1], c0->cell[2], c0->cell[3]);
}

/* The derived columns from the interpolated moments at the (clamped) query speed V, as
 * the writer forms them at the nodes (saw_sweep_record, the same operations in the same
 * order, so a query on a node returns the stored values bit for bit):
 *   L_d = 2 dM_d / Ixx,  Cl_d = 2 dM_d / (q S b),  L_p = -2 dM_dp / Ixx,
 *   Cl_p = -2 dM_dp (2V/b) / (q S b),  q = rho V^2 / 2.
 * Interpolating them on their own would not commute with the 1/V^2 and 1/V of q and of
 * p b/(2V): off the grid Cl_dtef and 2 dM_dtef/(q S b) drifted apart (5 % near the zero
 * of dM_dtef), so they are computed here and the stored columns serve the nodes only. */
static inline __attribute__((always_inline)) void derive_columns(const saw_table *t, double V,
                                                                 double *out)
{
    if (!t->derive)
        return;
    /* The factor +-2 moved into the divisors: (2 m) / d and m / (d / 2) are the same real
     * number, correctly rounded the same way (scaling by 2 is exact), so the same bits with
     * one multiply less after the corner sum. The divisors depend on V only. */
    const double q = 0.5 * t->rho * V * V, qSb = q * t->S * t->b;
    const double hq = 0.5 * qSb, nhq = -0.5 * qSb;
    const double dtef = out[SAW_T_DM_DTEF], dlef = out[SAW_T_DM_DLEF], dp = out[SAW_T_DM_DP];
    out[SAW_T_L_DTEF] = dtef / t->half_Ixx;
    out[SAW_T_L_DLEF] = dlef / t->half_Ixx;
    out[SAW_T_L_P] = dp / t->nhalf_Ixx;
    out[SAW_T_CL_DTEF] = dtef / hq;
    out[SAW_T_CL_DLEF] = dlef / hq;
    out[SAW_T_CL_P] = dp * (2.0 * V / t->b) / nhq;
}

static void derive_setup(saw_table *t)
{
    t->rho = saw_table_attr_num(t, "rho_kg_m3");
    t->S = saw_table_attr_num(t, "S_m2");
    t->b = saw_table_attr_num(t, "b_m");
    t->Ixx = saw_table_attr_num(t, "Ixx_kgm2");
    t->derive = t->rho > 0 && t->S > 0 && t->b > 0 && t->Ixx > 0 && isfinite(t->rho) &&
                isfinite(t->S) && isfinite(t->b) && isfinite(t->Ixx);
    t->half_Ixx = 0.5 * t->Ixx;
    t->nhalf_Ixx = -0.5 * t->Ixx;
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
 * sums use explicit vector types and are unaffected. Contraction to FMA: ~15 % faster.
 * The x86 targets name FMA with AVX2 and AVX-512F (GCC implies it with neither): without
 * it the AVX2 instance fused nothing and the AVX-512 one only its 8-wide operations, so the
 * 4- and 2-wide parts of a record rounded unlike the pair kernel's 8-wide ones. */
#if defined(__GNUC__) && !defined(__clang__)
#define INTERP_ATTR __attribute__((optimize("no-tree-slp-vectorize", "fp-contract=fast")))
#else
#define INTERP_ATTR
#endif
#define INTERP_BODY(KERNEL, LOCATE)                                                                \
    double hi[4], lo[4], speed;                                                                    \
    int flags;                                                                                     \
    long node = LOCATE(t, c, x, out, hi, lo, &flags, &speed);                                      \
    if (node < 0)                                                                                  \
        return (int)node;                                                                          \
    KERNEL(t->data + node * SAW_TABLE_NOUT, t->off, lo, hi, out, !t->derive);                      \
    derive_columns(t, speed, out);                                                                 \
    return finish(c, out, flags)

/* The same with locate_affine, whose factors are vectors (SUM4 indexes either). */
#define INTERP_BODY_AFFINE(KERNEL)                                                                 \
    v4d hi, lo;                                                                                    \
    double speed;                                                                                  \
    int flags;                                                                                     \
    long node = locate_affine(t, c, x, out, &hi, &lo, &flags, &speed);                             \
    if (node < 0)                                                                                  \
        return (int)node;                                                                          \
    KERNEL(t->data + node * SAW_TABLE_NOUT, t->off, lo, hi, out, !t->derive);                      \
    derive_columns(t, speed, out);                                                                 \
    return finish(c, out, flags)

/* Two queries, the second sharing the first one's alpha and speed when it can (the same
 * values and refusal policy, the first one not refused); the pair columns only. */
#define INTERP_PAIR_BODY(KERNEL, LOCATE)                                                           \
    double hi0[4], hi1[4], lo0[4], lo1[4], sp;                                                     \
    const double *lo1p = lo1;                                                                      \
    int f0, f1;                                                                                    \
    long n0 = LOCATE(t, c[0], x[0], out[0], hi0, lo0, &f0, &sp);                                   \
    long n1;                                                                                       \
    if (n0 >= 0 && c[0]->refuse == c[1]->refuse &&                                                 \
        !memcmp(&x[0][SAW_AX_ALPHA], &x[1][SAW_AX_ALPHA], 2 * sizeof(double))) {                   \
        n1 = locate_second(t, c[1], x[1], out[1], hi1, &f1, c[0], f0);                             \
        lo1p = lo0;                                                                                \
    } else {                                                                                       \
        n1 = LOCATE(t, c[1], x[1], out[1], hi1, lo1, &f1, &sp);                                    \
    }                                                                                              \
    if (n0 >= 0)                                                                                   \
        KERNEL(t->pair_data + n0 * SAW_TABLE_NPAIR, t->pair_off, lo0, hi0, out[0]);                \
    if (n1 >= 0)                                                                                   \
        KERNEL(t->pair_data + n1 * SAW_TABLE_NPAIR, t->pair_off, lo1p, hi1, out[1]);               \
    rc[0] = n0 >= 0 ? finish(c[0], out[0], f0) : (int)n0;                                          \
    rc[1] = n1 >= 0 ? finish(c[1], out[1], f1) : (int)n1

/* The same with locate_affine (vector factors). */
#define INTERP_PAIR_BODY_AFFINE(KERNEL)                                                            \
    v4d hi0, hi1, lo0, lo1;                                                                        \
    double sp;                                                                                     \
    int f0, f1;                                                                                    \
    long n0 = locate_affine(t, c[0], x[0], out[0], &hi0, &lo0, &f0, &sp);                          \
    long n1;                                                                                       \
    if (n0 >= 0 && c[0]->refuse == c[1]->refuse &&                                                 \
        !memcmp(&x[0][SAW_AX_ALPHA], &x[1][SAW_AX_ALPHA], 2 * sizeof(double))) {                   \
        double h4[4] = {0};                                                                        \
        n1 = locate_second(t, c[1], x[1], out[1], h4, &f1, c[0], f0);                              \
        hi1 = (v4d){h4[0], h4[1], h4[2], h4[3]};                                                   \
        lo1 = lo0;                                                                                 \
    } else {                                                                                       \
        n1 = locate_affine(t, c[1], x[1], out[1], &hi1, &lo1, &f1, &sp);                           \
    }                                                                                              \
    if (n0 >= 0)                                                                                   \
        KERNEL(t->pair_data + n0 * SAW_TABLE_NPAIR, t->pair_off, lo0, hi0, out[0]);                \
    if (n1 >= 0)                                                                                   \
        KERNEL(t->pair_data + n1 * SAW_TABLE_NPAIR, t->pair_off, lo1, hi1, out[1]);                \
    rc[0] = n0 >= 0 ? finish(c[0], out[0], f0) : (int)n0;                                          \
    rc[1] = n1 >= 0 ? finish(c[1], out[1], f1) : (int)n1

INTERP_ATTR static int interp_generic(const saw_table *t, saw_table_cursor *c, const double *x,
                                      double *out)
{
    INTERP_BODY(CORNER_SUM_2, locate);
}

INTERP_ATTR static void interp_pair_generic(const saw_table *t, saw_table_cursor *const *c,
                                            const double (*x)[SAW_TABLE_NAXES],
                                            double (*out)[SAW_TABLE_NOUT], int *rc)
{
    INTERP_PAIR_BODY(CORNER_SUM_2_PAIR, locate);
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SAW_TABLE_X86 1
#include <immintrin.h>

/* locate for tables with four affine axes (see struct saw_table), the four axes as one
 * 4-wide vector: the range test is one pair of compares, and the bracket, its round-off
 * correction and the fraction are the uniform bracket's and cell_fraction's operations
 * lane by lane, with the nodes v[i], v[i+1] computed as fma(i, h, v[0]) (the load checked
 * that this is each node bit for bit) and the one cell reciprocal: the same cells, fractions
 * and weights as locate, with no loads of nodes or reciprocals and no branch per axis.
 * Any query outside the grid, NaN included, and any other table take locate. Used by the
 * AVX-512 instance only (see interp_avx2). */
static inline __attribute__((always_inline, target("avx2,fma"))) long
locate_affine(const saw_table *t, saw_table_cursor *c, const double x[SAW_TABLE_NAXES],
              double out[SAW_TABLE_NOUT], v4d *hi, v4d *lo, int *flags, double *speed)
{
    /* Four scalar loads, not one vector load: see INTERP_ATTR on store forwarding. */
    const __m256d xv = _mm256_set_pd(x[3], x[2], x[1], x[0]);
    const __m256d vlo = _mm256_loadu_pd(t->aff_lo);
    const __m256d in = _mm256_and_pd(_mm256_cmp_pd(xv, vlo, _CMP_GE_OQ),
                                     _mm256_cmp_pd(xv, _mm256_loadu_pd(t->aff_hi), _CMP_LE_OQ));
    if (__builtin_expect(!t->affine || _mm256_movemask_pd(in) != 0xF, 0)) {
        double h4[4] = {0}, l4[4] = {0}; /* a refused query leaves them unset */
        const long node = locate(t, c, x, out, h4, l4, flags, speed);
        *hi = (v4d){h4[0], h4[1], h4[2], h4[3]};
        *lo = (v4d){l4[0], l4[1], l4[2], l4[3]};
        return node;
    }
    *flags = 0;
    const __m256d h = _mm256_loadu_pd(t->aff_h), last = _mm256_loadu_pd(t->aff_last);
    const __m256d one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
    /* i = (int)((x - lo) * inv_h), at most the last cell (x >= lo: truncation) */
    __m256d fi = _mm256_mul_pd(_mm256_sub_pd(xv, vlo), _mm256_loadu_pd(t->aff_inv_h));
    fi = _mm256_min_pd(_mm256_round_pd(fi, _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC), last);
    /* One step down if x < v[i] and i > 0, else one up if x >= v[i+1] and i is not last:
     * behind a branch (round-off rarely needs it; never with a step and reciprocal exact in
     * binary), so the cell index and the corner addresses do not wait for the compares. */
    const __m256d vi = _mm256_fmadd_pd(fi, h, vlo);
    const __m256d fu = _mm256_add_pd(fi, one);
    const __m256d vu = _mm256_fmadd_pd(fu, h, vlo);
    const __m256d dn =
        _mm256_and_pd(_mm256_cmp_pd(xv, vi, _CMP_LT_OQ), _mm256_cmp_pd(fi, zero, _CMP_GT_OQ));
    const __m256d up =
        _mm256_and_pd(_mm256_cmp_pd(xv, vu, _CMP_GE_OQ), _mm256_cmp_pd(fi, last, _CMP_LT_OQ));
    __m256d vc = vi, vc1 = vu;
    if (__builtin_expect(_mm256_movemask_pd(_mm256_or_pd(dn, up)) != 0, 0)) {
        const __m256d fd = _mm256_sub_pd(fi, one);
        const __m256d vd = _mm256_fmadd_pd(fd, h, vlo);
        const __m256d vu2 = _mm256_fmadd_pd(_mm256_add_pd(fu, one), h, vlo);
        fi = _mm256_blendv_pd(_mm256_blendv_pd(fi, fu, up), fd, dn);
        vc = _mm256_blendv_pd(_mm256_blendv_pd(vi, vu, up), vd, dn);
        vc1 = _mm256_blendv_pd(_mm256_blendv_pd(vu, vu2, up), vi, dn);
    }
    /* cell_fraction: t = (x - v[i]) rinv, 1 exactly at the upper node */
    const __m256d tv =
        _mm256_blendv_pd(_mm256_mul_pd(_mm256_sub_pd(xv, vc), _mm256_loadu_pd(t->aff_rinv)), one,
                         _mm256_cmp_pd(xv, vc1, _CMP_EQ_OQ));
    const __m128i ci = _mm256_cvttpd_epi32(fi);
    _mm_storeu_si128((__m128i *)c->cell, ci);
    c->queries++;
    *speed = x[SAW_AX_SPEED];
    /* The weight factors as locate forms them: hi = (u0 u1, u0 t1, t0 u1, t0 t1) and lo the
     * same of axes 2 and 3, u = 1 - t. */
    const __m256d u = _mm256_sub_pd(one, tv);
    const __m256d p = _mm256_unpacklo_pd(u, tv); /* u0 t0 u2 t2 */
    const __m256d q = _mm256_unpackhi_pd(u, tv); /* u1 t1 u3 t3 */
    /* Returned as vectors, not stored: the corner sums broadcast them from registers. */
    *hi = (v4d)_mm256_mul_pd(_mm256_permute4x64_pd(p, _MM_SHUFFLE(1, 1, 0, 0)),
                             _mm256_permute4x64_pd(q, _MM_SHUFFLE(1, 0, 1, 0)));
    *lo = (v4d)_mm256_mul_pd(_mm256_permute4x64_pd(p, _MM_SHUFFLE(3, 3, 2, 2)),
                             _mm256_permute4x64_pd(q, _MM_SHUFFLE(3, 2, 3, 2)));
    /* node index: the cells times the strides, summed (below 2^31: checked at load) */
    __m128i nd = _mm_mullo_epi32(ci, _mm_loadu_si128((const __m128i *)t->aff_stride));
    nd = _mm_add_epi32(nd, _mm_shuffle_epi32(nd, _MM_SHUFFLE(1, 0, 3, 2)));
    nd = _mm_add_epi32(nd, _mm_shuffle_epi32(nd, _MM_SHUFFLE(2, 3, 0, 1)));
    return (long)_mm_cvtsi128_si32(nd);
}

INTERP_ATTR __attribute__((target("avx2,fma"))) static int
interp_avx2(const saw_table *t, saw_table_cursor *c, const double *x, double *out)
{
    /* The scalar locate: measured with the vector one, this kernel was 5 % slower along a
     * trajectory (28.9 against 27.6 ns) and 12 % in the same cell, though 15 % faster on
     * random points; the AVX-512 instance gained on both. */
    INTERP_BODY(CORNER_SUM_4, locate);
}

INTERP_ATTR __attribute__((target("avx512f,fma"))) static int
interp_avx512(const saw_table *t, saw_table_cursor *c, const double *x, double *out)
{
    INTERP_BODY_AFFINE(CORNER_SUM_8);
}

INTERP_ATTR __attribute__((target("avx2,fma"))) static void
interp_pair_avx2(const saw_table *t, saw_table_cursor *const *c, const double (*x)[SAW_TABLE_NAXES],
                 double (*out)[SAW_TABLE_NOUT], int *rc)
{
    INTERP_PAIR_BODY(CORNER_SUM_4_PAIR, locate);
}

INTERP_ATTR __attribute__((target("avx512f,fma"))) static void
interp_pair_avx512(const saw_table *t, saw_table_cursor *const *c,
                   const double (*x)[SAW_TABLE_NAXES], double (*out)[SAW_TABLE_NOUT], int *rc)
{
    INTERP_PAIR_BODY_AFFINE(CORNER_SUM_8_PAIR);
}
#endif

static void pick_kernel(saw_table *t)
{
    t->interp = interp_generic;
    t->interp_pair = interp_pair_generic;
    t->kernel_name = "sse2";
#ifdef SAW_TABLE_X86
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("fma")) {
        t->interp = interp_avx512;
        t->interp_pair = interp_pair_avx512;
        t->kernel_name = "avx512f";
    } else if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
        t->interp = interp_avx2;
        t->interp_pair = interp_pair_avx2;
        t->kernel_name = "avx2";
    }
#endif
}

int saw_table_interp(const saw_table *t, saw_table_cursor *c, const double x[SAW_TABLE_NAXES],
                     double out[SAW_TABLE_NOUT])
{
    return t->interp(t, c, x, out);
}

void saw_table_interp_pair(const saw_table *t, saw_table_cursor *const c[2],
                           const double x[2][SAW_TABLE_NAXES], double out[2][SAW_TABLE_NOUT],
                           int rc[2])
{
    t->interp_pair(t, c, x, out, rc);
}

const char *saw_table_kernel(const saw_table *t)
{
    return t->kernel_name;
}

int saw_table_set_kernel(saw_table *t, const char *name, saw_error *err)
{
    if (!strcmp(name, "sse2")) {
        t->interp = interp_generic;
        t->interp_pair = interp_pair_generic;
        t->kernel_name = "sse2";
        return SAW_OK;
    }
#ifdef SAW_TABLE_X86
    __builtin_cpu_init();
    if (!strcmp(name, "avx2") && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
        t->interp = interp_avx2;
        t->interp_pair = interp_pair_avx2;
        t->kernel_name = "avx2";
        return SAW_OK;
    }
    if (!strcmp(name, "avx512f") && __builtin_cpu_supports("avx512f") &&
        __builtin_cpu_supports("fma")) {
        t->interp = interp_avx512;
        t->interp_pair = interp_pair_avx512;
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
                         isnan(x[0] + x[1] + x[2] + x[3]) ? "is not in" : "is outside", ai[0].lo,
                         ai[0].hi, ai[1].lo, ai[1].hi, ai[2].lo, ai[2].hi, ai[3].lo, ai[3].hi);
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
                           const size_t xstride[SAW_TABLE_NAXES], double *const out[SAW_TABLE_NOUT],
                           int32_t *flags, size_t *n_done, saw_error *err)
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
