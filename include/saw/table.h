/*
 * saw/table.h -- the aeroelastic table: HDF5 schema (shared with the generator's writer),
 * the validating loader, and fast multilinear interpolation over TEF x LEF x alpha x V
 * (docs/tables.md).
 *
 * File layout (schema version SAW_TABLE_SCHEMA_VERSION; docs/tables.md): a 512-byte HDF5 user
 * block holding the integrity header (below), then the HDF5 file, whose root group holds
 *  - axes tef_deg, lef_deg, alpha_deg, speed_m_s: 1-D double datasets, HDF5 dimension
 *    scales (H5DSset_scale) with a `units` attribute;
 *  - one 4-D dataset per output, dims [tef][lef][alpha][speed] (C order, speed fastest),
 *    each with `units` and `description`, the 4 scales attached; double except
 *    `iterations` and `status` (int32);
 *  - root attributes: saw_table_root_attrs() (below), the one list of names, types and
 *    meanings that the writer and the loader use.
 *
 * In memory every output of one grid node is stored contiguously:
 *   node(it, il, ia, iv) = ((it*n_lef + il)*n_alpha + ia)*n_speed + iv
 *   value(node, k)       = data[node*SAW_TABLE_NOUT + k]
 * so one fetch of the 16 corners of a cell serves all outputs; a compact copy of the 8
 * outputs a simulation's wings need (saw_table_pair_columns) serves saw_table_interp_pair.
 * A loaded table is immutable and shared by all threads; the per-query state lives in a
 * caller-owned cursor.
 */
#ifndef SAW_TABLE_H
#define SAW_TABLE_H

#include <stdint.h>

#include "saw/error.h"

#define SAW_TABLE_SCHEMA_VERSION 2

/* ---- The schema: outputs, axes, constants, integrity, validity --------------------- */

/* Interpolated outputs, in node-record order. */
enum {
    SAW_T_LIFT = 0,     /* lift            [N]        semi-wing lift */
    SAW_T_M,            /* rolling_moment  [N m]      semi-wing M about body x at root */
    SAW_T_PITCH,        /* pitching_moment [N m]      + nose up */
    SAW_T_TIP_W,        /* tip_deflection  [m]        + up */
    SAW_T_TIP_TWIST,    /* tip_twist       [deg]      streamwise, + nose up */
    SAW_T_DM_DTEF,      /* dM_dtef         [N m/rad] */
    SAW_T_DM_DLEF,      /* dM_dlef         [N m/rad] */
    SAW_T_DM_DP,        /* dM_dp           [N m s/rad] */
    SAW_T_DLIFT_DALPHA, /* dlift_dalpha    [N/rad] */
    SAW_T_DM_DALPHA,    /* dM_dalpha       [N m/rad] */
    SAW_T_DLIFT_DTEF,   /* dlift_dtef      [N/rad] */
    SAW_T_DLIFT_DLEF,   /* dlift_dlef      [N/rad] */
    SAW_T_L_DTEF,       /* L_dtef          [1/s^2]   Table I, antisymmetric TE */
    SAW_T_L_DLEF,       /* L_dlef          [1/s^2]   Table I, antisymmetric LE */
    SAW_T_L_P,          /* L_p             [1/s]     Table I roll damping */
    SAW_T_CL_DTEF,      /* Cl_dtef         [1/rad] */
    SAW_T_CL_DLEF,      /* Cl_dlef         [1/rad] */
    SAW_T_CL_P,         /* Cl_p            [1/rad]   per p b / (2V) */
    SAW_TABLE_NOUT
};

/* Static description of each output column: dataset name, units, description. */
typedef struct saw_table_column {
    const char *name;
    const char *units;
    const char *description;
} saw_table_column;
const saw_table_column *saw_table_columns(void); /* array of SAW_TABLE_NOUT */

/* Root attributes, in the order the writer stores them (saw_table_root_attrs()[SAW_TA_*]). */
enum {
    SAW_TA_SCHEMA_VERSION = 0, /* int    SAW_TABLE_SCHEMA_VERSION */
    SAW_TA_GENERATOR_VERSION,  /* string `git describe` of the generator */
    SAW_TA_CONFIG_TEXT,        /* string full text of the wing config */
    SAW_TA_CONFIG_SHA256,      /* string SHA-256 of the canonical config (staleness check) */
    SAW_TA_SOLVER_METHOD,      /* string "newton" or "fixed-point" */
    SAW_TA_SOLVER_TOL,         /* double [-] relative residual tolerance */
    SAW_TA_SOLVER_MAX_ITER,    /* int    maximum iterations per point */
    SAW_TA_SOLVER_PANELS,      /* int    panel-method nodes per section */
    SAW_TA_AERO_MODEL,         /* string "strip" or "vlm" (absent in older tables: strip) */
    SAW_TA_VLM_STRIPS,         /* int    lattice strips per beam section; 0 with strip */
    SAW_TA_VLM_CHORD_PANELS,   /* int    lattice chordwise panels; 0 with strip */
    SAW_TA_WARM_START,         /* int    1 if points were warm-started along speed lines */
    SAW_TA_GRID_TEF,           /* string axis spec of tef_deg ("a:step:b" or a list) */
    SAW_TA_GRID_LEF,           /* string ... of lef_deg */
    SAW_TA_GRID_ALPHA,         /* string ... of alpha_deg */
    SAW_TA_GRID_SPEED,         /* string ... of speed_m_s */
    SAW_TA_CREATED_UTC,        /* string ISO 8601 UTC time of writing */
    SAW_TA_THREADS,            /* int    threads of the sweep */
    SAW_TA_WALL_TIME,          /* double [s] wall time of the sweep */
    SAW_TA_S,                  /* double [m^2] reference wing area (derived columns) */
    SAW_TA_B,                  /* double [m] reference span */
    SAW_TA_IXX,                /* double [kg m^2] roll inertia */
    SAW_TA_RHO,                /* double [kg/m^3] air density */
    SAW_TA_MASS,               /* double [kg] aircraft mass */
    SAW_TA_FLUTTER_SPEED,      /* double [m/s] linear flutter speed; inf none, NaN unknown */
    SAW_TA_FLUTTER_FREQUENCY,  /* double [Hz] flutter frequency; NaN when none */
    SAW_TA_FLUTTER_MODE,       /* int    1-based in-vacuo mode going unstable; 0 none */
    SAW_TA_FLUTTER_MODES,      /* int    modes of the converged flutter analysis */
    SAW_TA_FLUTTER_V_MAX,      /* double [m/s] highest speed of the flutter analysis */
    SAW_TABLE_NATTR
};
enum { SAW_TABLE_ATTR_STRING, SAW_TABLE_ATTR_INT, SAW_TABLE_ATTR_DOUBLE };
typedef struct saw_table_attr_def {
    const char *name;    /* attribute name, unit in the name where it has one */
    int type;            /* SAW_TABLE_ATTR_*: stored as UTF-8 string, int32 or float64 */
    const char *meaning; /* one line */
} saw_table_attr_def;
const saw_table_attr_def *saw_table_root_attrs(void); /* array of SAW_TABLE_NATTR */

/* Axes in the fixed order of the datasets' dimensions. */
enum { SAW_AX_TEF = 0, SAW_AX_LEF, SAW_AX_ALPHA, SAW_AX_SPEED, SAW_TABLE_NAXES };
extern const char *const saw_table_axis_names[SAW_TABLE_NAXES]; /* "tef_deg", ... */
/* Units of the axes, in the order of SAW_AX_* ("deg", "deg", "deg", "m/s"). */
extern const char *const saw_table_axis_units[SAW_TABLE_NAXES];

/* Largest axis and grid a table may have: a table must fit in SAW_IO_TABLE_MAX bytes. */
#define SAW_TABLE_AXIS_MAX (1 << 20)

/* The aircraft constants of the derived columns (root attributes of the same names). */
typedef struct saw_table_consts {
    double S_m2;      /* [m^2] reference wing area */
    double b_m;       /* [m] reference span */
    double Ixx_kgm2;  /* [kg m^2] roll inertia */
    double rho_kg_m3; /* [kg/m^3] air density */
    double mass_kg;   /* [kg] aircraft mass */
} saw_table_consts;

/* ---- Integrity (docs/tables.md "Integrity") -------------------------------------------
 * A table file begins with an HDF5 user block of SAW_TABLE_USERBLOCK bytes (HDF5 readers
 * find the superblock after it and skip it) holding, in ASCII,
 *   "saw table\n" "schema <SAW_TABLE_SCHEMA_VERSION>\n" "sha256 <64 lowercase hex>\n"
 * and then zero bytes to its end. The digest is the SHA-256 of every byte of the file except
 * the 64 hex digits themselves (the header text and the zero padding included), so no
 * change anywhere in the file goes unnoticed. A checksum, not a signature: it detects
 * corruption; whoever can write the file can stamp it. */
#define SAW_TABLE_USERBLOCK 512

/* Stamp a complete table image buf[0..len) (HDF5 file written with a SAW_TABLE_USERBLOCK
 * user block): write the header and the digest of the rest into buf[0..SAW_TABLE_USERBLOCK).
 * Returns SAW_OK, or SAW_E_INVAL if len is too short to be a table. */
int saw_table_stamp(unsigned char *buf, size_t len, saw_error *err);

/* ---- The validity checks shared by the writer and the loader ---------------------------
 * The writer runs them before it computes or writes anything and the loader after reading,
 * so the generator cannot write a table that the runtime would refuse. */

/* The grid and constants: every axis 1..SAW_TABLE_AXIS_MAX finite, strictly increasing
 * breakpoints; the whole table small enough for the loader; every constant finite and > 0
 * (a normal number); every speed > 0 with the dynamic-pressure scale 1/2 rho V^2 S b of the
 * Cl columns within [1e-100, 1e100] N m. where (file or config name) starts the message.
 * Returns SAW_OK or SAW_E_INVAL. */
int saw_table_check_grid(const char *where, const int n[SAW_TABLE_NAXES],
                         const double *const v[SAW_TABLE_NAXES], const saw_table_consts *c,
                         saw_error *err);

/* The node values (node-major records as in saw_table_data): status 0..3, iterations >= 0,
 * every output finite at a converged node; the message names the output and the grid point.
 * Returns SAW_OK or SAW_E_INVAL. */
int saw_table_check_nodes(const char *where, const int n[SAW_TABLE_NAXES],
                          const double *const v[SAW_TABLE_NAXES], const double *data,
                          const int32_t *status, const int32_t *iterations, saw_error *err);

/* ---- Loading -------------------------------------------------------------------------- */

typedef struct saw_table saw_table; /* opaque, immutable after load */

typedef struct saw_table_load_options {
    const char *config_sha256; /* if non-NULL: refuse a table whose hash differs (stale) */
} saw_table_load_options;

/* Load and validate (docs/tables.md "What the loader checks"). The file is read whole by
 * plain I/O (a regular file of at most SAW_IO_TABLE_MAX bytes), its integrity header and
 * SHA-256 checked, and only then parsed by HDF5, from those verified bytes in memory. Refuses
 * missing, truncated, corrupt, altered, foreign, structurally unsafe (links, external or
 * unwritten storage, filters), non-physical or stale files with the path and the reason.
 * Returns SAW_OK with *out the table (free with saw_table_free), or (*out NULL):
 *   SAW_E_IO     the file cannot be opened, stat'ed or read;
 *   SAW_E_INVAL  not a regular file, larger than SAW_IO_TABLE_MAX, non-physical values
 *                (saw_table_check_grid / saw_table_check_nodes), or stale (o->config_sha256);
 *   SAW_E_HDF5   not a saw table, corrupt, altered (digest), unsafe structure, wrong schema;
 *   SAW_E_NOMEM  out of memory. */
int saw_table_load(saw_table **out, const char *path, const saw_table_load_options *o,
                   saw_error *err);
void saw_table_free(saw_table *t); /* NULL-safe */

/* saw_table_load, refusing the table as stale unless it was generated from the wing config
 * at config_path (its canonical SHA-256 must equal the table's); config_path NULL: no
 * staleness check. Returns saw_table_load's codes, or saw_config_load's / saw_config_hash's
 * for the config (SAW_E_IO, SAW_E_INVAL, SAW_E_NOMEM). */
int saw_table_load_for_config(saw_table **out, const char *path, const char *config_path,
                              saw_error *err);

/* ---- The loaded table (immutable; pointers valid until saw_table_free) ---------------- */

int saw_table_axis_len(const saw_table *t, int axis);
const double *saw_table_axis(const saw_table *t, int axis);
/* 1 if the axis is equally spaced (to 1e-9 of its step): O(1) bracketing. */
int saw_table_axis_uniform(const saw_table *t, int axis);
const double *saw_table_data(const saw_table *t);    /* node-major, SAW_TABLE_NOUT per node */
const int32_t *saw_table_status(const saw_table *t); /* per node, SAW_AERO_* codes */
const int32_t *saw_table_iterations(const saw_table *t);
/* Number of grid nodes (product of the axis lengths). */
long saw_table_nodes(const saw_table *t);
/* Root string attribute (config_text, config_sha256, generator_version, ...) or NULL. */
const char *saw_table_attr(const saw_table *t, const char *name);
/* Root numeric attribute (S_m2, b_m, Ixx_kgm2, rho_kg_m3, mass_kg, ...); NaN if absent. */
double saw_table_attr_num(const saw_table *t, const char *name);
/* The wing-load model the table was swept with: its aero_model attribute ("strip" or "vlm",
 * the loader refuses any other), or "strip" for a table without one (written before the
 * model could be chosen). Never NULL. */
const char *saw_table_aero_model(const saw_table *t);
/* Root attributes in name order: count, i-th name (NULL if out of range). */
int saw_table_attr_count(const saw_table *t);
const char *saw_table_attr_name(const saw_table *t, int i);

/* ---- Interpolation --------------------------------------------------------------------- */

/* Caller-owned interpolation cursor: remembered cell per axis plus counters. */
typedef struct saw_table_cursor {
    int cell[SAW_TABLE_NAXES];         /* last lower breakpoint index per axis */
    int refuse;                        /* 0: clamp out-of-range queries and count; 1: refuse */
    uint64_t clamped[SAW_TABLE_NAXES]; /* how many queries were clamped on each axis */
    uint64_t bad_cells;                /* queries touching a non-converged corner */
    uint64_t queries;
} saw_table_cursor;

void saw_table_cursor_init(saw_table_cursor *c, int refuse);

/* Flags returned by saw_table_interp (>= 0) */
#define SAW_TABLE_CLAMPED(axis) (1 << (axis)) /* query was clamped on that axis */
#define SAW_TABLE_BADCELL       (1 << 8)      /* some corner not converged: out is NaN */

/* Multilinear interpolation of all outputs at x = {tef_deg, lef_deg, alpha_deg, speed}.
 * The derived columns L_dtef, L_dlef, L_p, Cl_dtef, Cl_dlef, Cl_p are not interpolated but
 * formed from the interpolated dM_dtef, dM_dlef, dM_dp at the (clamped) query speed with
 * the table's rho_kg_m3, S_m2, b_m, Ixx_kgm2 (as the generator forms them at the nodes), so
 * they agree with the moments at every point; a table lacking one of those attributes
 * interpolates its stored columns instead.
 * Returns flags >= 0, or SAW_E_DOMAIN if refusing and x is outside the grid (or NaN).
 * Never allocates; thread-safe for distinct cursors. */
int saw_table_interp(const saw_table *t, saw_table_cursor *c, const double x[SAW_TABLE_NAXES],
                     double out[SAW_TABLE_NOUT]);

/* Two queries in one call, each with its own cursor (c[0] and c[1] may be the same), for
 * a simulation's two wings: rc[i] and the outputs out[i][k] for the SAW_TABLE_NPAIR outputs
 * k of saw_table_pair_columns() (lift, rolling and pitching moment, dM_dtef, dM_dlef,
 * dM_dp, dlift_dalpha, dM_dalpha) are what saw_table_interp(t, c[i], x[i], out[i]) gives,
 * bit for bit, and the cursors end as after those two calls in order; the other outputs are
 * left unspecified. It reads a compact copy of those outputs (made at load: 8 of the 18 per
 * node), so a cell is 16 cache lines instead of 40; when the points share alpha and speed
 * (and the cursors their policy) those axes are bracketed once, and the two queries'
 * chains of dependent operations overlap. Never allocates. */
#define SAW_TABLE_NPAIR 8
const int *saw_table_pair_columns(void); /* [SAW_TABLE_NPAIR], increasing */
void saw_table_interp_pair(const saw_table *t, saw_table_cursor *const c[2],
                           const double x[2][SAW_TABLE_NAXES], double out[2][SAW_TABLE_NOUT],
                           int rc[2]);

/* Interpolate n points in one call (for the language bindings: one call per array), with
 * the cursor's policy (clamp and count, or refuse). Point i is x_a = x[a][i * xstride[a]]
 * for the four axes in SAW_AX_* order [deg, deg, deg, m/s]; a stride of 0 repeats one value for
 * every point. Output k of point i goes to out[k][i] (out[k] NULL: that output is not stored), its
 * flags (saw_table_interp's) to flags[i] (flags NULL: not stored). Each point gives exactly the
 * bits saw_table_interp gives it. The cursor's counters add up over the points, as over n single
 * calls. Returns SAW_OK, or SAW_E_DOMAIN at the first refused point (off the grid with a refusing
 * cursor, or NaN on any axis): err says which values and the grid's range, *n_done (if
 * non-NULL) is its index, points before it are filled and the rest are not touched. On
 * success *n_done = n. Never allocates; thread-safe for distinct cursors. */
int saw_table_interp_batch(const saw_table *t, saw_table_cursor *c, size_t n,
                           const double *const x[SAW_TABLE_NAXES],
                           const size_t xstride[SAW_TABLE_NAXES], double *const out[SAW_TABLE_NOUT],
                           int32_t *flags, size_t *n_done, saw_error *err);

/* Vector ISA of the interpolation kernel chosen at load: "avx512f", "avx2" or "sse2" (the
 * first two with FMA, which they need). */
const char *saw_table_kernel(const saw_table *t);
/* Force one kernel ("sse2", "avx2", "avx512f") for tests and benchmarks. Returns SAW_OK, or
 * SAW_E_INVAL (table unchanged) if the name is unknown or the CPU or build lacks it. Call
 * before the table is shared between threads. */
int saw_table_set_kernel(saw_table *t, const char *name, saw_error *err);

#endif
