/*
 * sweep.c -- the table generator (docs/tables.md): the OpenMP sweep of the static
 * aeroelastic solver over TEF x LEF x alpha x V, the Table I derived columns, and the
 * atomic HDF5 writer of the schema in saw/table.h.
 *
 * Validity: the grid and constants pass saw_table_check_grid before anything is solved,
 * and the node values saw_table_check_nodes before anything is written -- the loader's own
 * checks -- so the generator never writes a table that the runtime would refuse.
 * Integrity: the file has a SAW_TABLE_USERBLOCK-byte HDF5 user block; once HDF5 has closed
 * the temporary, it is read back and the header with its SHA-256 (saw_table_stamp) written
 * into the user block by plain I/O, before the temporary is renamed onto the target.
 *
 * Threading: HDF5 is called only from saw_sweep_write, which runs serially. The sweep's
 * parallel region touches only its own solver workspace and disjoint output slots.
 */
#include "saw/sweep.h"
#include "saw/h5.h"
#include "saw/io.h"
#include "saw/flutter.h"

#include <assert.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <hdf5.h>
#include <hdf5_hl.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "saw/clock.h"

#ifndef SAW_VERSION
#define SAW_VERSION "unknown"
#endif

const char *saw_sweep_version(void)
{
    return SAW_VERSION;
}

void saw_sweep_options_default(saw_sweep_options *o)
{
    *o = (saw_sweep_options){
        .threads = 0, .warm_start = 1, .shared_prepare = 1, .parts = 1, .block = 1, .flutter = 1};
}

/* ---------------------------------------------------------------------------------------
 * Node record: semi-wing outputs + Table I aircraft derivatives.
 *
 * Antisymmetric deflection about the point (docs/theory.md, Conventions): the left surface at
 * +delta, the right at -delta; the left wing is the right wing's mirror, so M_left(delta) =
 * M(delta) and M_right = M(-delta), and L = M_left - M_right gives dL/ddelta = 2 dM/ddelta. A roll
 * rate p > 0 raises the right wing's angle by p y / V and lowers the left's by the same, so M_right
 * = M(p), M_left = M(-p) and dL/dp = -2 dM/dp (damping: dM/dp > 0). Paper Table I: L_delta = rho
 * V^2 S b Cl_delta / (2 Ixx) = (dL/ddelta) / Ixx, so L_dtef = 2 dM_dtef / Ixx [1/s^2],  Cl_dtef = 2
 * dM_dtef / (q S b); L_p = -2 dM_dp / Ixx [1/s],        Cl_p = (dL/dp) (2V/b) / (q S b)  (per p b /
 * (2V)).
 * ------------------------------------------------------------------------------------- */
void saw_sweep_record(const saw_aero_result *r, double speed_m_s, double rho_kg_m3, double S_m2,
                      double b_m, double Ixx_kgm2, double rec[SAW_TABLE_NOUT])
{
    if (r->status != SAW_AERO_CONVERGED) {
        for (int k = 0; k < SAW_TABLE_NOUT; k++)
            rec[k] = NAN;
        return;
    }
    double q = 0.5 * rho_kg_m3 * speed_m_s * speed_m_s; /* [Pa] dynamic pressure */
    double qSb = q * S_m2 * b_m;                        /* [N m] */
    double dL_dtef = 2.0 * r->dM_dtef;                  /* [N m/rad] aircraft */
    double dL_dlef = 2.0 * r->dM_dlef;                  /* [N m/rad] */
    double dL_dp = -2.0 * r->dM_dp;                     /* [N m s/rad] */
    rec[SAW_T_LIFT] = r->lift_N;
    rec[SAW_T_M] = r->M_Nm;
    rec[SAW_T_PITCH] = r->pitch_Nm;
    rec[SAW_T_TIP_W] = r->tip_w_m;
    rec[SAW_T_TIP_TWIST] = r->tip_twist_deg;
    rec[SAW_T_DM_DTEF] = r->dM_dtef;
    rec[SAW_T_DM_DLEF] = r->dM_dlef;
    rec[SAW_T_DM_DP] = r->dM_dp;
    rec[SAW_T_DLIFT_DALPHA] = r->dlift_dalpha;
    rec[SAW_T_DM_DALPHA] = r->dM_dalpha;
    rec[SAW_T_DLIFT_DTEF] = r->dlift_dtef;
    rec[SAW_T_DLIFT_DLEF] = r->dlift_dlef;
    rec[SAW_T_L_DTEF] = dL_dtef / Ixx_kgm2; /* Table I L_delta */
    rec[SAW_T_L_DLEF] = dL_dlef / Ixx_kgm2;
    rec[SAW_T_L_P] = dL_dp / Ixx_kgm2; /* Table I L_p */
    rec[SAW_T_CL_DTEF] = dL_dtef / qSb;
    rec[SAW_T_CL_DLEF] = dL_dlef / qSb;
    rec[SAW_T_CL_P] = dL_dp * (2.0 * speed_m_s / b_m) / qSb;
}

/* ---------------------------------------------------------------------------------------
 * HDF5 writer
 * ------------------------------------------------------------------------------------- */

static const char *const axis_desc[SAW_TABLE_NAXES] = {
    "trailing-edge surface deflection, > 0 trailing edge down",
    "leading-edge surface deflection, > 0 leading edge down (droop)",
    "rigid (root) streamwise angle of attack",
    "airspeed V",
};

/* Everything the writer opened, closed in one place. */
typedef struct writer {
    hid_t file;
    hid_t axis[SAW_TABLE_NAXES];
    char why[160]; /* reason of the last HDF5 failure */
} writer;

/* Create a 4-D dataset of the given types, write buf, attach units/description/scales. */
static int put_4d(writer *w, const hsize_t dims[4], const char *name, const char *units,
                  const char *desc, hid_t file_type, hid_t mem_type, const void *buf,
                  saw_error *err, const char *path)
{
    hid_t d = saw_h5_dataset(w->file, name, 4, dims, file_type, mem_type, H5P_DEFAULT, buf);
    int ok = d >= 0 && saw_h5_attr_str(d, "units", units) == 0 &&
             saw_h5_attr_str(d, "description", desc) == 0 &&
             saw_h5_attach_scales(d, SAW_TABLE_NAXES, w->axis, saw_table_axis_names) == 0;
    if (!ok)
        saw_error_set(err, SAW_E_HDF5, "%s: cannot write dataset '%s': %s", path, name,
                      saw_h5_reason(w->why));
    if (d >= 0)
        H5Dclose(d);
    return ok ? SAW_OK : SAW_E_HDF5;
}

static void utc_now(char buf[32])
{
    time_t t = time(NULL);
    struct tm tm;
    gmtime_r(&t, &tm);
    strftime(buf, 32, "%Y-%m-%dT%H:%M:%SZ", &tm);
}

static saw_table_consts attrs_consts(const saw_sweep_attrs *a)
{
    return (saw_table_consts){a->S_m2, a->b_m, a->Ixx_kgm2, a->rho_kg_m3, a->mass_kg};
}

/* Read the closed temporary back, stamp its user block (header + SHA-256 of everything
 * else) and write that block in place. The read is capped as the loader's is, so a table
 * too large for the loader is refused here, not at load. */
static int stamp_file(const char *path, const char *tmp, saw_error *err)
{
    char *buf = NULL;
    size_t len = 0;
    int rc = saw_io_read(tmp, SAW_IO_TABLE_MAX, 0, &buf, &len, err);
    if (rc != SAW_OK) {
        char why[SAW_ERROR_MSG_MAX];
        snprintf(why, sizeof why, "%s", err->msg);
        return saw_error_set(err, rc, "%s: cannot read the written table back (%s)", path, why);
    }
    rc = saw_table_stamp((unsigned char *)buf, len, err);
    if (rc != SAW_OK) {
        free(buf);
        return saw_error_prefix(err, "%s", path);
    }
    int fd = open(tmp, O_WRONLY | O_NOFOLLOW | O_CLOEXEC);
    ssize_t put = fd >= 0 ? pwrite(fd, buf, SAW_TABLE_USERBLOCK, 0) : -1;
    int e = errno;
    if (fd >= 0 && close(fd) != 0 && put == SAW_TABLE_USERBLOCK)
        put = -1, e = errno;
    free(buf);
    if (put != SAW_TABLE_USERBLOCK)
        return saw_error_set(err, SAW_E_IO, "%s: cannot write the integrity header: %s", path,
                             strerror(put < 0 ? e : EIO));
    return SAW_OK;
}

/* Root attribute k of saw_table_root_attrs(), of the type that list gives it: a linear walk
 * of the schema (one case per attribute), kept in one piece so that it reads as the list. */
static int put_root_attr(hid_t r, int k, const saw_sweep_grid *g, const saw_sweep_attrs *a,
                         const char *created_utc)
{
    const saw_table_attr_def *d = &saw_table_root_attrs()[k];
    const char *str = NULL;
    double num = 0.0;
    int integer = 0;
    switch (k) {
    case SAW_TA_SCHEMA_VERSION:
        integer = SAW_TABLE_SCHEMA_VERSION;
        break;
    case SAW_TA_GENERATOR_VERSION:
        str = a->generator_version;
        break;
    case SAW_TA_CONFIG_TEXT:
        str = a->config_text;
        break;
    case SAW_TA_CONFIG_SHA256:
        str = a->config_sha256;
        break;
    case SAW_TA_SOLVER_METHOD:
        str = a->solver_method;
        break;
    case SAW_TA_SOLVER_TOL:
        num = a->solver_tol;
        break;
    case SAW_TA_SOLVER_MAX_ITER:
        integer = a->solver_max_iter;
        break;
    case SAW_TA_SOLVER_PANELS:
        integer = a->solver_panels;
        break;
    case SAW_TA_AERO_MODEL:
        str = a->aero_model == SAW_AERO_MODEL_VLM ? "vlm" : "strip";
        break;
    case SAW_TA_VLM_STRIPS:
        integer = a->vlm_strips;
        break;
    case SAW_TA_VLM_CHORD_PANELS:
        integer = a->vlm_chord_panels;
        break;
    case SAW_TA_WARM_START:
        integer = a->warm_start;
        break;
    case SAW_TA_GRID_TEF:
        str = g->spec[SAW_AX_TEF];
        break;
    case SAW_TA_GRID_LEF:
        str = g->spec[SAW_AX_LEF];
        break;
    case SAW_TA_GRID_ALPHA:
        str = g->spec[SAW_AX_ALPHA];
        break;
    case SAW_TA_GRID_SPEED:
        str = g->spec[SAW_AX_SPEED];
        break;
    case SAW_TA_CREATED_UTC:
        str = created_utc;
        break;
    case SAW_TA_THREADS:
        integer = a->threads;
        break;
    case SAW_TA_WALL_TIME:
        num = a->wall_time_s;
        break;
    case SAW_TA_S:
        num = a->S_m2;
        break;
    case SAW_TA_B:
        num = a->b_m;
        break;
    case SAW_TA_IXX:
        num = a->Ixx_kgm2;
        break;
    case SAW_TA_RHO:
        num = a->rho_kg_m3;
        break;
    case SAW_TA_MASS:
        num = a->mass_kg;
        break;
    case SAW_TA_FLUTTER_SPEED:
        num = a->flutter_speed_m_s;
        break;
    case SAW_TA_FLUTTER_FREQUENCY:
        num = a->flutter_frequency_hz;
        break;
    case SAW_TA_FLUTTER_MODE:
        integer = a->flutter_mode;
        break;
    case SAW_TA_FLUTTER_MODES:
        integer = a->flutter_modes;
        break;
    case SAW_TA_FLUTTER_V_MAX:
        num = a->flutter_v_max_m_s;
        break;
    default:
        assert(0 && "an attribute of the list without a value");
        return -1;
    }
    switch (d->type) {
    case SAW_TABLE_ATTR_STRING:
        return saw_h5_attr_str(r, d->name, str);
    case SAW_TABLE_ATTR_INT:
        return saw_h5_attr_int32(r, d->name, integer);
    default:
        return saw_h5_attr_double(r, d->name, num);
    }
}

/* The whole file body; on return every id is closed except w->file. */
static int write_body(writer *w, const char *path, const saw_sweep_grid *g, const double *data,
                      const int32_t *status, const int32_t *iterations, const saw_sweep_attrs *a,
                      saw_error *err)
{
    int rc = SAW_OK;
    size_t nn = 1;
    hsize_t dims[4];
    for (int k = 0; k < SAW_TABLE_NAXES; k++) {
        dims[k] = (hsize_t)g->n[k];
        nn *= (size_t)g->n[k];
    }

    /* Axes: 1-D datasets made dimension scales. */
    for (int k = 0; k < SAW_TABLE_NAXES; k++) {
        hsize_t n = (hsize_t)g->n[k];
        hid_t d = saw_h5_dataset(w->file, saw_table_axis_names[k], 1, &n, H5T_IEEE_F64LE,
                                 H5T_NATIVE_DOUBLE, H5P_DEFAULT, g->v[k]);
        w->axis[k] = d;
        if (d < 0 || saw_h5_attr_str(d, "units", saw_table_axis_units[k]) != 0 ||
            saw_h5_attr_str(d, "description", axis_desc[k]) != 0 ||
            H5DSset_scale(d, saw_table_axis_names[k]) < 0)
            return saw_error_set(err, SAW_E_HDF5, "%s: cannot write axis '%s': %s", path,
                                 saw_table_axis_names[k], saw_h5_reason(w->why));
    }

    /* Outputs: the node-major records transposed into columns in one pass, blocks of
     * records that stay in cache (gathering one column at a time read every record's line
     * once per column: 18 passes over the whole table). */
    double *col = malloc(nn * SAW_TABLE_NOUT * sizeof *col);
    if (!col)
        return saw_error_set(err, SAW_E_NOMEM, "%s: out of memory (%zu points)", path, nn);
    enum { TRANSPOSE_BLOCK = 512 };
    for (size_t i0 = 0; i0 < nn; i0 += TRANSPOSE_BLOCK) {
        const size_t i1 = nn - i0 < TRANSPOSE_BLOCK ? nn : i0 + TRANSPOSE_BLOCK;
        for (size_t k = 0; k < SAW_TABLE_NOUT; k++)
            for (size_t i = i0; i < i1; i++)
                col[k * nn + i] = data[i * SAW_TABLE_NOUT + k];
    }
    const saw_table_column *cols = saw_table_columns();
    for (int k = 0; k < SAW_TABLE_NOUT && rc == SAW_OK; k++)
        rc = put_4d(w, dims, cols[k].name, cols[k].units, cols[k].description, H5T_IEEE_F64LE,
                    H5T_NATIVE_DOUBLE, col + (size_t)k * nn, err, path);
    free(col);
    if (rc == SAW_OK)
        rc = put_4d(w, dims, "iterations", "1", "solver iterations at the point", H5T_STD_I32LE,
                    H5T_NATIVE_INT32, iterations, err, path);
    if (rc == SAW_OK)
        rc = put_4d(w, dims, "status", "1",
                    "solver status: 0 converged, 1 not converged (max_iter reached), "
                    "2 diverged (tangent not positive definite), 3 stalled (|Cl| > cl_max); "
                    "values are NaN where status != 0",
                    H5T_STD_I32LE, H5T_NATIVE_INT32, status, err, path);
    if (rc != SAW_OK)
        return rc;

    /* Root attributes. */
    char now[32];
    if (!a->created_utc)
        utc_now(now);
    int bad = 0;
    for (int k = 0; k < SAW_TABLE_NATTR; k++) /* each tried, as h5dump shows them all */
        bad |= put_root_attr(w->file, k, g, a, a->created_utc ? a->created_utc : now);
    if (bad)
        return saw_error_set(err, SAW_E_HDF5, "%s: cannot write root attributes: %s", path,
                             saw_h5_reason(w->why));
    if (H5Fflush(w->file, H5F_SCOPE_GLOBAL) < 0)
        return saw_error_set(err, SAW_E_HDF5, "%s: cannot flush: %s", path, saw_h5_reason(w->why));
    return SAW_OK;
}

int saw_sweep_write(const char *path, const saw_sweep_grid *g, const double *data,
                    const int32_t *status, const int32_t *iterations, const saw_sweep_attrs *a,
                    volatile sig_atomic_t *stop, saw_error *err)
{
    const saw_table_consts c = attrs_consts(a);
    int rc = saw_table_check_grid(path, g->n, g->v, &c, err);
    if (rc == SAW_OK)
        rc = saw_table_check_nodes(path, g->n, g->v, data, status, iterations, err);
    if (rc != SAW_OK)
        return rc;
    /* Failures become saw_error messages (saw_h5_out_begin turns HDF5's printing off). */
    saw_h5_out out;
    rc = saw_h5_out_begin(&out, path, SAW_TABLE_USERBLOCK, err);
    if (rc != SAW_OK) {
        if (out.file < 0 && out.why[0])
            rc = saw_error_set(err, SAW_E_IO, "%s: cannot create: %s (%s)", path, out.why,
                               strerror(out.create_errno));
        return rc;
    }
    const char *tmp = out.io.tmp;
    writer w;
    w.file = out.file;
    for (int k = 0; k < SAW_TABLE_NAXES; k++)
        w.axis[k] = -1;
    rc = write_body(&w, path, g, data, status, iterations, a, err);
    for (int k = 0; k < SAW_TABLE_NAXES; k++)
        if (w.axis[k] >= 0)
            H5Dclose(w.axis[k]);
    if (saw_h5_out_close(&out) < 0 && rc == SAW_OK)
        rc = saw_error_set(err, SAW_E_HDF5, "%s: cannot close: %s", tmp, saw_h5_reason(w.why));
    if (rc == SAW_OK)
        rc = stamp_file(path, tmp, err);

    if (rc == SAW_OK && stop && *stop)
        rc = saw_error_set(err, SAW_E_INTR, "%s: interrupted; earlier file left untouched", path);
    if (rc != SAW_OK) {
        saw_io_out_abort(&out.io);
        return rc;
    }
    return saw_io_out_commit(&out.io, err); /* durable before the name points at it */
}

/* ---------------------------------------------------------------------------------------
 * The sweep
 * ------------------------------------------------------------------------------------- */
void saw_sweep_result_free(saw_sweep_result *res)
{
    if (!res)
        return;
    free(res->data);
    free(res->status);
    free(res->iterations);
    res->data = NULL;
    res->status = NULL;
    res->iterations = NULL;
}

/* Everything one thread owns during the sweep. */
typedef struct sweep_thread {
    saw_aero_solver *solver; /* this thread's workspace */
    double *warm;            /* [ndof] last converged state along the current speed line */
    long err_line;           /* first line that failed (-1 if none) */
    int err_rc;              /* its status */
    saw_error err;           /* its message */
} sweep_thread;

static const saw_axis *wing_axis(const saw_wing *w, int a)
{
    return a == SAW_AX_TEF     ? &w->tef_deg
           : a == SAW_AX_LEF   ? &w->lef_deg
           : a == SAW_AX_ALPHA ? &w->alpha_deg
                               : &w->speed_m_s;
}

/* The wing's flutter speed for the table's attributes: the same analysis as saw-gen
 * flutter and saw-gen speeds (p-k, mode count converged). A failed analysis leaves it
 * unknown (NaN), which the runtime reports as "not checked"; it never fails the table. */
static void flutter_stage(const saw_wing *wing, saw_sweep_result *res)
{
    saw_flutter_options fo;
    saw_flutter_options_default(&fo);
    fo.v1_m_s = wing->v_max_m_s;
    saw_flutter *fl = NULL;
    saw_flutter_result fr;
    saw_flutter_convergence fc;
    saw_error e;
    memset(&fr, 0, sizeof fr);
    res->flutter_m_s = res->flutter_hz = NAN;
    res->flutter_mode = res->flutter_modes = 0;
    res->flutter_v_max_m_s = fo.v1_m_s;
    if (saw_flutter_wing_converged(wing, -1, &fo, SAW_FLUTTER_CONV_TOL, &fl, &fr, &fc, &e) ==
        SAW_OK) {
        res->flutter_modes = fc.modes[fc.n_steps - 1];
        if (fr.flutter_branch >= 0) {
            res->flutter_m_s = fr.flutter_m_s;
            res->flutter_hz = fr.flutter_hz;
            res->flutter_mode = fr.flutter_branch + 1;
        } else {
            res->flutter_m_s = INFINITY;
        }
    }
    saw_flutter_result_free(&fr);
    saw_flutter_free(fl);
}

/* The grid from the wing's axes into res, checked as the loader will check it, and the
 * config hash. */
static int sweep_grid(const saw_wing *wing, saw_sweep_result *res, saw_error *err)
{
    long np = 1;
    for (int a = 0; a < SAW_TABLE_NAXES; a++) {
        const saw_axis *ax = wing_axis(wing, a);
        if (ax->n < 1)
            return saw_error_set(err, SAW_E_INVAL, "sweep: grid axis %s is empty",
                                 saw_table_axis_names[a]);
        res->grid.n[a] = ax->n;
        res->grid.v[a] = ax->v;
        res->grid.spec[a] = ax->spec;
        np *= ax->n;
    }
    res->n_points = np;
    /* The loader's grid and constant checks, before anything is solved. */
    const saw_table_consts consts = {wing->S_m2, wing->b_m, wing->Ixx_kgm2, wing->rho_kg_m3,
                                     wing->mass_kg};
    int rc = saw_table_check_grid(wing->path[0] ? wing->path : "sweep", res->grid.n, res->grid.v,
                                  &consts, err);
    if (rc != SAW_OK)
        return rc;
    return saw_config_hash(wing, res->config_sha256, err);
}

/* Threads of the sweep: the option (<= 0: the OpenMP default), at most one per task (and
 * at least one, also for a part without lines). */
static int sweep_threads(const saw_sweep_options *o, long ntask)
{
    int nth = o->threads;
#ifdef _OPENMP
    if (nth <= 0)
        nth = omp_get_max_threads();
#else
    nth = 1;
#endif
    if (nth > ntask)
        nth = (int)ntask;
    if (nth < 1)
        nth = 1;
    return nth;
}

/* This part's lines (all of them for one part), in increasing order, and its tasks: task k
 * is own[task0[k] .. task0[k + 1]) -- one line each when the sections are shared, else the
 * part's lines of one (tef, lef) pair (consecutive line numbers, na per pair). */
typedef struct sweep_work {
    long *own, n_own;
    long *task0, ntask;
    double *pt_te, *pt_le; /* [deg] the (tef, lef) pairs of the part's lines, increasing */
    int npair;
} sweep_work;

static int sweep_owned(const saw_sweep_options *o, long line)
{
    const long block = o->block > 0 ? o->block : 1;
    return o->parts <= 1 || (line / block) % o->parts == o->part;
}

static int plan_work(sweep_work *wk, const saw_sweep_options *o, const saw_sweep_grid *g,
                     saw_error *err)
{
    const int nl = g->n[1], na = g->n[2];
    const long lines = (long)g->n[0] * nl * na;
    memset(wk, 0, sizeof *wk);
    wk->own = malloc((size_t)lines * sizeof *wk->own);
    wk->task0 = malloc((size_t)(lines + 1) * sizeof *wk->task0);
    wk->pt_te = malloc((size_t)g->n[0] * (size_t)nl * sizeof *wk->pt_te);
    wk->pt_le = malloc((size_t)g->n[0] * (size_t)nl * sizeof *wk->pt_le);
    if (!wk->own || !wk->task0 || !wk->pt_te || !wk->pt_le)
        return saw_error_set(err, SAW_E_NOMEM, "sweep: out of memory (%ld lines)", lines);
    long last_pair = -1;
    for (long line = 0; line < lines; line++) {
        if (!sweep_owned(o, line))
            continue;
        const long pair = line / na;
        if (pair != last_pair) {
            wk->pt_te[wk->npair] = g->v[0][pair / nl];
            wk->pt_le[wk->npair++] = g->v[1][pair % nl];
        }
        if (o->shared_prepare || pair != last_pair)
            wk->task0[wk->ntask++] = wk->n_own;
        wk->own[wk->n_own++] = line;
        last_pair = pair;
    }
    wk->task0[wk->ntask] = wk->n_own;
    return SAW_OK;
}

static void work_free(sweep_work *wk)
{
    free(wk->own);
    free(wk->task0);
    free(wk->pt_te);
    free(wk->pt_le);
}

/* Pairs per saw_aero_model_prepare call: a stop request is seen between calls (~0.5 s of
 * factoring on 2 cores at 160 panels), and a call is long enough that its chains of
 * geometries along tef (aero_sections.c) reuse each other's panel matrices. */
#define PREPARE_CHUNK 512

typedef struct pair_key {
    double te, le;
} pair_key;

static int pair_le_cmp(const void *a, const void *b)
{
    const pair_key *x = a, *y = b;
    if (x->le != y->le)
        return x->le < y->le ? -1 : 1;
    return (x->te > y->te) - (x->te < y->te);
}

/* The part's (tef, lef) pairs' sections factored by saw_aero_model_prepare (itself
 * OpenMP-parallel, with the sweep's nth threads), PREPARE_CHUNK pairs at a time in (lef,
 * tef) order: the order of the section cache's chains, so that a chunk holds whole runs
 * of one lef. The factored sections do not depend on the order or the chunks. */
static int prepare_shared(saw_aero_model *model, const saw_sweep_options *o, int nth,
                          const sweep_work *wk, saw_error *err)
{
    int rc = SAW_OK;
    const int np = wk->npair;
    pair_key *pk = malloc(((size_t)np + 1) * sizeof *pk);
    double *te = malloc(((size_t)np + 1) * sizeof *te), *le = malloc(((size_t)np + 1) * sizeof *le);
    if (!pk || !te || !le) {
        free(pk), free(te), free(le);
        return saw_error_set(err, SAW_E_NOMEM, "sweep: out of memory (%d pairs)", np);
    }
    for (int i = 0; i < np; i++)
        pk[i] = (pair_key){wk->pt_te[i], wk->pt_le[i]};
    qsort(pk, (size_t)np, sizeof *pk, pair_le_cmp);
    for (int i = 0; i < np; i++)
        te[i] = pk[i].te, le[i] = pk[i].le;
    free(pk);
#ifdef _OPENMP
    int team = omp_get_max_threads();
    omp_set_num_threads(nth);
#else
    (void)nth;
#endif
    for (int i = 0; i < np && rc == SAW_OK && !(o->stop && *o->stop); i += PREPARE_CHUNK) {
        const int n = np - i < PREPARE_CHUNK ? np - i : PREPARE_CHUNK;
        rc = saw_aero_model_prepare(model, n, te + i, le + i, err);
    }
#ifdef _OPENMP
    omp_set_num_threads(team);
#endif
    free(te);
    free(le);
    if (rc != SAW_OK)
        return rc;
    if (o->stop && *o->stop)
        return saw_error_set(err, SAW_E_INTR, "sweep: interrupted while factoring sections");
    return SAW_OK;
}

/* What every thread of the solve stage reads (and the output arrays, disjoint per line). */
typedef struct sweep_shared {
    const saw_sweep_options *opt;
    const double *v[SAW_TABLE_NAXES]; /* the axes */
    int nl, na, nv, ndof;             /* lef, alpha, speed counts; solver dofs */
    double rho, S, b, Ixx;            /* [kg/m^3, m^2, m, kg m^2] for the derived columns */
    double *data;                     /* node-major records */
    int32_t *status, *iters;          /* per node */
} sweep_shared;

/* Walk one (tef, lef, alpha) speed line in speed order: cold at its first speed, then warm
 * from the previous converged speed, so its values do not depend on the thread. Returns 0,
 * or -1 after a real error (recorded in me; *abort_all set). */
static int sweep_line(const sweep_shared *sh, sweep_thread *me, long line, int *abort_all)
{
    const int na = sh->na, nl = sh->nl, nv = sh->nv;
    const int ia = (int)(line % na), il = (int)((line / na) % nl),
              it = (int)(line / ((long)na * nl));
    int have_warm = 0;
    for (int iv = 0; iv < nv; iv++) {
        saw_aero_point pt = {sh->v[0][it], sh->v[1][il], sh->v[2][ia], sh->v[3][iv], 0.0, 0.0};
        saw_aero_result r;
        int src = saw_aero_solve(me->solver, &pt,
                                 sh->opt->warm_start && have_warm ? me->warm : NULL, &r, &me->err);
        if (src != SAW_OK) {
            /* A real error (not non-convergence): stop the sweep, keep the lowest line's
             * message so the report does not depend on scheduling. */
            if (me->err_line < 0 || line < me->err_line) {
                me->err_line = line;
                me->err_rc = src;
                saw_error_prefix(&me->err, "sweep at tef %g, lef %g, alpha %g deg, V %g m/s",
                                 pt.tef_deg, pt.lef_deg, pt.alpha_deg, pt.speed_m_s);
            }
#pragma omp atomic write
            *abort_all = 1;
            return -1;
        }
        const long node = line * nv + iv;
        sh->status[node] = r.status;
        sh->iters[node] = r.iterations;
        saw_sweep_record(&r, pt.speed_m_s, sh->rho, sh->S, sh->b, sh->Ixx,
                         sh->data + node * SAW_TABLE_NOUT);
        /* A stalled point is still an equilibrium: a good starting guess. */
        have_warm = r.status == SAW_AERO_CONVERGED || r.status == SAW_AERO_STALLED;
        if (have_warm)
            memcpy(me->warm, saw_aero_solver_state(me->solver), (size_t)sh->ndof * sizeof(double));
    }
    return 0;
}

/* The solvers' cost split, summed over the threads in thread order. */
static void sum_timing(const sweep_thread *th, int nth, saw_aero_timing *t)
{
    for (int k = 0; k < nth; k++) {
        saw_aero_timing tk;
        saw_aero_solver_get_timing(th[k].solver, &tk);
        t->section_s += tk.section_s;
        t->assembly_s += tk.assembly_s;
        t->factor_s += tk.factor_s;
        t->n_eval += tk.n_eval;
        t->n_factor += tk.n_factor;
    }
}

/* The solve stage: the part's tasks (wk), dynamically scheduled over nth threads (th[k] is
 * thread k's). With flutter_wing, the table's flutter analysis (flutter_stage, into fres)
 * is one more task: the first thread free takes it while the others start on the lines, so
 * that it does not run alone after them (its own parallel loops run on that one thread,
 * and their results do not depend on the thread count). Returns the points done (all np
 * of the part unless a thread failed or a stop was requested). */
static long solve_lines(sweep_thread *th, int nth, const sweep_shared *sh, const sweep_work *wk,
                        long np, const saw_wing *flutter_wing, saw_sweep_result *fres)
{
    const saw_sweep_options opt = *sh->opt;
    const int nv = sh->nv;
    const long ntask = wk->ntask, *own = wk->own, *task0 = wk->task0;
    long done = 0;
    int abort_all = 0;
#pragma omp parallel num_threads(nth) default(none) shared(th, sh, done, abort_all, opt)           \
    firstprivate(nv, ntask, own, task0, np, flutter_wing, fres)
    {
        int tid = 0;
#ifdef _OPENMP
        tid = omp_get_thread_num();
#endif
        sweep_thread *me = &th[tid];
        if (flutter_wing) {
#pragma omp single nowait
            flutter_stage(flutter_wing, fres);
        }
#pragma omp for schedule(dynamic, 1)
        for (long task = 0; task < ntask; task++) {
            for (long k = task0[task]; k < task0[task + 1]; k++) {
                int stop_now;
#pragma omp atomic read
                stop_now = abort_all;
                if (stop_now || (opt.stop && *opt.stop) || sweep_line(sh, me, own[k], &abort_all))
                    break;
                long d;
#pragma omp atomic capture
                d = done += nv;
                if (tid == 0 && opt.progress)
                    opt.progress(d, np, opt.progress_ctx);
            }
        }
    }
    return done;
}

/* One solver workspace (with timing as asked) and warm-start vector per thread. */
static int threads_create(sweep_thread *th, int nth, const saw_aero_model *model, int timing,
                          saw_error *err)
{
    const int ndof = saw_aero_model_ndof(model);
    for (int k = 0; k < nth; k++) {
        th[k].err_line = -1;
        int rc = saw_aero_solver_create(&th[k].solver, model, err);
        if (rc != SAW_OK)
            return rc;
        saw_aero_solver_set_timing(th[k].solver, timing);
        th[k].warm = malloc((size_t)ndof * sizeof(double));
        if (!th[k].warm)
            return saw_error_set(err, SAW_E_NOMEM, "sweep: out of memory");
    }
    return SAW_OK;
}

/* The failure of the lowest line over the threads, into err; SAW_OK if none failed. */
static int first_failure(const sweep_thread *th, int nth, saw_error *err)
{
    long bad_line = -1;
    int rc = SAW_OK;
    for (int k = 0; k < nth; k++)
        if (th[k].err_line >= 0 && (bad_line < 0 || th[k].err_line < bad_line)) {
            bad_line = th[k].err_line;
            *err = th[k].err;
            rc = th[k].err_rc;
        }
    return rc;
}

/* The part's nodes not yet solved: NaN, status -1 (refused by the writer until filled). */
static void mark_unowned(const saw_sweep_options *o, saw_sweep_result *res, long lines, int nv)
{
    for (long line = 0; line < lines; line++) {
        if (sweep_owned(o, line))
            continue;
        for (long node = line * nv; node < (line + 1) * nv; node++) {
            res->status[node] = -1;
            res->iterations[node] = 0;
            for (int k = 0; k < SAW_TABLE_NOUT; k++)
                res->data[node * SAW_TABLE_NOUT + k] = NAN;
        }
    }
}

int saw_sweep_run(const saw_wing *wing, const saw_sweep_options *o, saw_sweep_result *res,
                  saw_error *err)
{
    saw_sweep_options def;
    if (!o) {
        saw_sweep_options_default(&def);
        o = &def;
    }
    memset(res, 0, sizeof *res);
    if (o->parts > 1 && (o->part < 0 || o->part >= o->parts))
        return saw_error_set(err, SAW_E_INVAL, "sweep: part %d of %d", o->part, o->parts);
    int rc = sweep_grid(wing, res, err);
    if (rc != SAW_OK)
        return rc;
    const long np = res->n_points;

    const int nl = res->grid.n[1], na = res->grid.n[2], nv = res->grid.n[3];
    const long lines = (long)res->grid.n[0] * nl * na; /* (tef, lef, alpha) speed lines */
    sweep_work wk;
    if ((rc = plan_work(&wk, o, &res->grid, err)) != SAW_OK) {
        work_free(&wk);
        return rc;
    }
    const long np_own = wk.n_own * nv;
    const int nth = sweep_threads(o, wk.ntask);
    res->threads = nth;

    /* each point's small factorizations run single-threaded (saw/clock.h) */
    saw_clock_blas_single_thread();

    double t0 = saw_clock_now();
    saw_aero_model *model = NULL;
    rc = saw_aero_model_create(&model, wing, err);
    if (rc != SAW_OK) {
        work_free(&wk);
        return rc;
    }
    double t1 = saw_clock_now();

    sweep_thread *th = calloc((size_t)nth, sizeof *th);
    res->data = malloc((size_t)np * SAW_TABLE_NOUT * sizeof *res->data);
    res->status = malloc((size_t)np * sizeof *res->status);
    res->iterations = malloc((size_t)np * sizeof *res->iterations);
    if (!th || !res->data || !res->status || !res->iterations) {
        rc = saw_error_set(err, SAW_E_NOMEM, "sweep: out of memory (%ld points)", np);
        goto out;
    }
    mark_unowned(o, res, lines, nv);
    /* Shared (default): the part's (tef, lef) pairs' sections factored here, before the
     * sweep, by saw_aero_model_prepare (itself OpenMP-parallel, given the sweep's thread
     * count), and read by all threads. Otherwise each pair is swept whole by one thread,
     * whose workspace factors the pair's sections on first use: also once per pair and in
     * parallel, without the separate stage. */
    if (o->shared_prepare && (rc = prepare_shared(model, o, nth, &wk, err)) != SAW_OK)
        goto out;
    const int ndof = saw_aero_model_ndof(model);
    if ((rc = threads_create(th, nth, model, o->timing, err)) != SAW_OK)
        goto out;
    double t2 = saw_clock_now();

    const saw_sweep_options opt = *o;
    const sweep_shared sh = {.opt = &opt,
                             .v = {res->grid.v[0], res->grid.v[1], res->grid.v[2], res->grid.v[3]},
                             .nl = nl,
                             .na = na,
                             .nv = nv,
                             .ndof = ndof,
                             .rho = wing->rho_kg_m3,
                             .S = wing->S_m2,
                             .b = wing->b_m,
                             .Ixx = wing->Ixx_kgm2,
                             .data = res->data,
                             .status = res->status,
                             .iters = res->iterations};
    const int32_t *status = res->status;

    /* Lines are independent; inside a line the speed walk is sequential, so each point's
     * warm-start chain (cold at the line's first speed, then the previous converged speed)
     * does not depend on which thread -- or which part -- runs the line: values are
     * bit-identical whatever nth and parts. */
    res->flutter_m_s = res->flutter_hz = NAN;
    res->flutter_v_max_m_s = wing->v_max_m_s;
    const long done = solve_lines(th, nth, &sh, &wk, np_own, o->flutter ? wing : NULL, res);
    double t3 = saw_clock_now();
    sum_timing(th, nth, &res->aero);

    if ((rc = first_failure(th, nth, err)) != SAW_OK)
        goto out;
    if (o->stop && *o->stop) {
        rc = saw_error_set(err, SAW_E_INTR, "sweep: interrupted after %ld of %ld points", done,
                           np_own);
        goto out;
    }
    for (long i = 0; i < np; i++)
        if (status[i] >= 0 && status[i] <= 3)
            res->count[status[i]]++;
    if (o->progress)
        o->progress(np_own, np_own, o->progress_ctx);
    res->stage_s[SAW_SWEEP_STAGE_MODEL] = t1 - t0;
    res->stage_s[SAW_SWEEP_STAGE_PREPARE] = t2 - t1;
    res->stage_s[SAW_SWEEP_STAGE_SOLVE] = t3 - t2;
    res->wall_time_s = t3 - t0;
    res->warm_start = o->warm_start;
    res->wall_time_s = saw_clock_now() - t0;
    rc = SAW_OK;
out:
    if (th) {
        for (int k = 0; k < nth; k++) {
            saw_aero_solver_free(th[k].solver);
            free(th[k].warm);
        }
    }
    free(th);
    work_free(&wk);
    saw_aero_model_free(model);
    if (rc != SAW_OK)
        saw_sweep_result_free(res);
    return rc;
}

int saw_sweep_write_result(const char *path, const saw_wing *wing, saw_sweep_result *res,
                           volatile sig_atomic_t *stop, saw_error *err)
{
    saw_sweep_attrs a;
    memset(&a, 0, sizeof a);
    a.generator_version = saw_sweep_version();
    a.config_text = wing->text;
    a.config_sha256 = res->config_sha256;
    a.solver_method = wing->method == SAW_METHOD_FIXED_POINT ? "fixed-point" : "newton";
    a.solver_tol = wing->tol;
    a.solver_max_iter = wing->max_iter;
    a.solver_panels = wing->panels;
    /* the lattice's size only with the lattice, as in the canonical text */
    a.aero_model = wing->aero_model;
    const int vlm = wing->aero_model == SAW_AERO_MODEL_VLM;
    a.vlm_strips = vlm ? wing->vlm_strips : 0;
    a.vlm_chord_panels = vlm ? wing->vlm_chord_panels : 0;
    a.warm_start = res->warm_start;
    a.created_utc = NULL;
    a.threads = res->threads;
    a.wall_time_s = res->wall_time_s;
    a.S_m2 = wing->S_m2;
    a.b_m = wing->b_m;
    a.Ixx_kgm2 = wing->Ixx_kgm2;
    a.rho_kg_m3 = wing->rho_kg_m3;
    a.mass_kg = wing->mass_kg;
    a.flutter_speed_m_s = res->flutter_m_s;
    a.flutter_frequency_hz = res->flutter_hz;
    a.flutter_mode = res->flutter_mode;
    a.flutter_modes = res->flutter_modes;
    a.flutter_v_max_m_s = res->flutter_v_max_m_s;
    double t0 = saw_clock_now();
    int rc =
        saw_sweep_write(path, &res->grid, res->data, res->status, res->iterations, &a, stop, err);
    res->stage_s[SAW_SWEEP_STAGE_WRITE] = saw_clock_now() - t0;
    return rc;
}
