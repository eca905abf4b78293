/*
 * sweep.c -- the table generator (DESIGN.md §6, issue 5): the OpenMP sweep of the static
 * aeroelastic solver over TEF x LEF x alpha x V, the Table I derived columns, and the
 * atomic HDF5 writer of the schema in saw/table.h.
 *
 * Threading: HDF5 is called only from saw_sweep_write, which runs serially. The sweep's
 * parallel region touches only its own solver workspace and disjoint output slots.
 */
#include "saw/sweep.h"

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

#include "saw/cli.h"

#ifndef SAW_VERSION
#define SAW_VERSION "unknown"
#endif

const char *saw_sweep_version(void) { return SAW_VERSION; }

void saw_sweep_options_default(saw_sweep_options *o)
{
    memset(o, 0, sizeof *o);
    o->threads = 0;
    o->warm_start = 1;
}

/* ---------------------------------------------------------------------------------------
 * Node record: semi-wing outputs + Table I aircraft derivatives.
 *
 * Antisymmetric deflection about the point (DESIGN.md §2): the left surface at +delta, the
 * right at -delta; the left wing is the right wing's mirror, so M_left(delta) = M(delta) and
 * M_right = M(-delta), and L = M_left - M_right gives dL/ddelta = 2 dM/ddelta.
 * A roll rate p > 0 raises the right wing's angle by p y / V and lowers the left's by the
 * same, so M_right = M(p), M_left = M(-p) and dL/dp = -2 dM/dp (damping: dM/dp > 0).
 * Paper Table I: L_delta = rho V^2 S b Cl_delta / (2 Ixx) = (dL/ddelta) / Ixx, so
 *   L_dtef = 2 dM_dtef / Ixx [1/s^2],  Cl_dtef = 2 dM_dtef / (q S b);
 *   L_p = -2 dM_dp / Ixx [1/s],        Cl_p = (dL/dp) (2V/b) / (q S b)  (per p b / (2V)).
 * ------------------------------------------------------------------------------------- */
void saw_sweep_record(const saw_aero_result *r, double speed_m_s, double rho_kg_m3,
                      double S_m2, double b_m, double Ixx_kgm2, double rec[SAW_TABLE_NOUT])
{
    if (r->status != SAW_AERO_CONVERGED) {
        for (int k = 0; k < SAW_TABLE_NOUT; k++)
            rec[k] = NAN;
        return;
    }
    double q = 0.5 * rho_kg_m3 * speed_m_s * speed_m_s; /* [Pa] dynamic pressure */
    double qSb = q * S_m2 * b_m;                         /* [N m] */
    double dL_dtef = 2.0 * r->dM_dtef;                   /* [N m/rad] aircraft */
    double dL_dlef = 2.0 * r->dM_dlef;                   /* [N m/rad] */
    double dL_dp = -2.0 * r->dM_dp;                      /* [N m s/rad] */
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
    rec[SAW_T_L_DTEF] = dL_dtef / Ixx_kgm2;                          /* Table I L_delta */
    rec[SAW_T_L_DLEF] = dL_dlef / Ixx_kgm2;
    rec[SAW_T_L_P] = dL_dp / Ixx_kgm2;                               /* Table I L_p */
    rec[SAW_T_CL_DTEF] = dL_dtef / qSb;
    rec[SAW_T_CL_DLEF] = dL_dlef / qSb;
    rec[SAW_T_CL_P] = dL_dp * (2.0 * speed_m_s / b_m) / qSb;
}

/* ---------------------------------------------------------------------------------------
 * HDF5 writer
 * ------------------------------------------------------------------------------------- */

/* Innermost message of HDF5's error stack (its most specific reason), then clear it. */
static herr_t h5_walk_first(unsigned n, const H5E_error2_t *e, void *ctx)
{
    char *buf = ctx;
    if (n == 0 && e->desc)
        snprintf(buf, 160, "%s", e->desc);
    return 0;
}

static const char *h5_reason(char buf[160])
{
    buf[0] = '\0';
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, h5_walk_first, buf);
    H5Eclear2(H5E_DEFAULT);
    if (!buf[0])
        snprintf(buf, 160, "HDF5 error");
    return buf;
}

/* Scalar variable-length UTF-8 string attribute (h5py reads it as str, MATLAB h5readatt as
 * char). */
static int put_str_attr(hid_t obj, const char *name, const char *value)
{
    const char *v = value ? value : "";
    hid_t t = H5Tcopy(H5T_C_S1);
    if (t < 0)
        return -1;
    int rc = -1;
    hid_t s = -1, a = -1;
    if (H5Tset_size(t, H5T_VARIABLE) < 0 || H5Tset_cset(t, H5T_CSET_UTF8) < 0)
        goto out;
    if ((s = H5Screate(H5S_SCALAR)) < 0)
        goto out;
    if ((a = H5Acreate2(obj, name, t, s, H5P_DEFAULT, H5P_DEFAULT)) < 0)
        goto out;
    if (H5Awrite(a, t, &v) < 0)
        goto out;
    rc = 0;
out:
    if (a >= 0)
        H5Aclose(a);
    if (s >= 0)
        H5Sclose(s);
    H5Tclose(t);
    return rc;
}

static int put_num_attr(hid_t obj, const char *name, hid_t file_type, hid_t mem_type,
                        const void *value)
{
    hid_t s = H5Screate(H5S_SCALAR);
    if (s < 0)
        return -1;
    int rc = -1;
    hid_t a = H5Acreate2(obj, name, file_type, s, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0 && H5Awrite(a, mem_type, value) >= 0)
        rc = 0;
    if (a >= 0)
        H5Aclose(a);
    H5Sclose(s);
    return rc;
}

static int put_double_attr(hid_t obj, const char *name, double v)
{
    return put_num_attr(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v);
}

static int put_int_attr(hid_t obj, const char *name, int v)
{
    int32_t x = (int32_t)v;
    return put_num_attr(obj, name, H5T_STD_I32LE, H5T_NATIVE_INT32, &x);
}

static const char *const axis_units[SAW_TABLE_NAXES] = {"deg", "deg", "deg", "m/s"};
static const char *const axis_desc[SAW_TABLE_NAXES] = {
    "trailing-edge surface deflection, > 0 trailing edge down",
    "leading-edge surface deflection, > 0 leading edge down (droop)",
    "rigid (root) streamwise angle of attack",
    "airspeed V",
};
static const char *const grid_attr[SAW_TABLE_NAXES] = {"grid_tef_deg", "grid_lef_deg",
                                                         "grid_alpha_deg", "grid_speed_m_s"};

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
    hid_t s = H5Screate_simple(4, dims, NULL);
    hid_t d = s >= 0 ? H5Dcreate2(w->file, name, file_type, s, H5P_DEFAULT, H5P_DEFAULT,
                                  H5P_DEFAULT)
                     : -1;
    int ok = d >= 0 && H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0 &&
             put_str_attr(d, "units", units) == 0 && put_str_attr(d, "description", desc) == 0;
    for (unsigned a = 0; ok && a < SAW_TABLE_NAXES; a++)
        ok = H5DSattach_scale(d, w->axis[a], a) >= 0;
    if (!ok)
        saw_error_set(err, SAW_E_HDF5, "%s: cannot write dataset '%s': %s", path, name,
                      h5_reason(w->why));
    if (d >= 0)
        H5Dclose(d);
    if (s >= 0)
        H5Sclose(s);
    return ok ? SAW_OK : SAW_E_HDF5;
}

static void utc_now(char buf[32])
{
    time_t t = time(NULL);
    struct tm tm;
    gmtime_r(&t, &tm);
    strftime(buf, 32, "%Y-%m-%dT%H:%M:%SZ", &tm);
}

static int check_grid(const char *path, const saw_sweep_grid *g, saw_error *err)
{
    for (int a = 0; a < SAW_TABLE_NAXES; a++) {
        if (g->n[a] < 1 || !g->v[a])
            return saw_error_set(err, SAW_E_INVAL, "%s: axis %s: empty", path,
                                 saw_table_axis_names[a]);
        for (int i = 0; i < g->n[a]; i++) {
            if (!isfinite(g->v[a][i]))
                return saw_error_set(err, SAW_E_INVAL, "%s: axis %s[%d]: not finite", path,
                                     saw_table_axis_names[a], i);
            if (i > 0 && !(g->v[a][i] > g->v[a][i - 1]))
                return saw_error_set(err, SAW_E_INVAL,
                                     "%s: axis %s: must be strictly increasing, got %.17g "
                                     "after %.17g",
                                     path, saw_table_axis_names[a], g->v[a][i], g->v[a][i - 1]);
        }
    }
    return SAW_OK;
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
        hid_t s = H5Screate_simple(1, &n, NULL);
        hid_t d = s >= 0 ? H5Dcreate2(w->file, saw_table_axis_names[k], H5T_IEEE_F64LE, s,
                                      H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)
                         : -1;
        if (s >= 0)
            H5Sclose(s);
        w->axis[k] = d;
        if (d < 0 || H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, g->v[k]) < 0 ||
            put_str_attr(d, "units", axis_units[k]) != 0 ||
            put_str_attr(d, "description", axis_desc[k]) != 0 ||
            H5DSset_scale(d, saw_table_axis_names[k]) < 0)
            return saw_error_set(err, SAW_E_HDF5, "%s: cannot write axis '%s': %s", path,
                                 saw_table_axis_names[k], h5_reason(w->why));
    }

    /* Outputs: gather each column out of the node-major records. */
    double *col = malloc(nn * sizeof *col);
    if (!col)
        return saw_error_set(err, SAW_E_NOMEM, "%s: out of memory (%zu points)", path, nn);
    const saw_table_column *cols = saw_table_columns();
    for (int k = 0; k < SAW_TABLE_NOUT && rc == SAW_OK; k++) {
        for (size_t i = 0; i < nn; i++)
            col[i] = data[i * SAW_TABLE_NOUT + (size_t)k];
        rc = put_4d(w, dims, cols[k].name, cols[k].units, cols[k].description, H5T_IEEE_F64LE,
                    H5T_NATIVE_DOUBLE, col, err, path);
    }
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
    hid_t r = w->file;
    int bad = 0;
    bad |= put_int_attr(r, "schema_version", SAW_TABLE_SCHEMA_VERSION);
    bad |= put_str_attr(r, "generator_version", a->generator_version);
    bad |= put_str_attr(r, "config_text", a->config_text);
    bad |= put_str_attr(r, "config_sha256", a->config_sha256);
    bad |= put_str_attr(r, "solver_method", a->solver_method);
    bad |= put_double_attr(r, "solver_tol", a->solver_tol);
    bad |= put_int_attr(r, "solver_max_iter", a->solver_max_iter);
    bad |= put_int_attr(r, "solver_panels", a->solver_panels);
    bad |= put_int_attr(r, "warm_start", a->warm_start);
    for (int k = 0; k < SAW_TABLE_NAXES; k++)
        bad |= put_str_attr(r, grid_attr[k], g->spec[k]);
    bad |= put_str_attr(r, "created_utc", a->created_utc ? a->created_utc : now);
    bad |= put_int_attr(r, "threads", a->threads);
    bad |= put_double_attr(r, "wall_time_s", a->wall_time_s);
    bad |= put_double_attr(r, "S_m2", a->S_m2);
    bad |= put_double_attr(r, "b_m", a->b_m);
    bad |= put_double_attr(r, "Ixx_kgm2", a->Ixx_kgm2);
    bad |= put_double_attr(r, "rho_kg_m3", a->rho_kg_m3);
    bad |= put_double_attr(r, "mass_kg", a->mass_kg);
    if (bad)
        return saw_error_set(err, SAW_E_HDF5, "%s: cannot write root attributes: %s", path,
                             h5_reason(w->why));
    if (H5Fflush(w->file, H5F_SCOPE_GLOBAL) < 0)
        return saw_error_set(err, SAW_E_HDF5, "%s: cannot flush: %s", path, h5_reason(w->why));
    return SAW_OK;
}

int saw_sweep_write(const char *path, const saw_sweep_grid *g, const double *data,
                    const int32_t *status, const int32_t *iterations, const saw_sweep_attrs *a,
                    volatile sig_atomic_t *stop, saw_error *err)
{
    int rc = check_grid(path, g, err);
    if (rc != SAW_OK)
        return rc;
    char tmp[1100];
    if (snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid()) >= (int)sizeof tmp)
        return saw_error_set(err, SAW_E_INVAL, "%s: path too long", path);

    /* Failures become saw_error messages; the automatic stack print is process-wide state
     * of the library, so it is set here on every call rather than assumed. */
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    writer w;
    w.file = -1;
    for (int k = 0; k < SAW_TABLE_NAXES; k++)
        w.axis[k] = -1;
    w.file = H5Fcreate(tmp, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (w.file < 0) {
        int e = errno;
        return saw_error_set(err, SAW_E_IO, "%s: cannot create: %s (%s)", tmp, h5_reason(w.why),
                             strerror(e));
    }
    rc = write_body(&w, path, g, data, status, iterations, a, err);
    for (int k = 0; k < SAW_TABLE_NAXES; k++)
        if (w.axis[k] >= 0)
            H5Dclose(w.axis[k]);
    if (H5Fclose(w.file) < 0 && rc == SAW_OK)
        rc = saw_error_set(err, SAW_E_HDF5, "%s: cannot close: %s", tmp, h5_reason(w.why));

    /* Make the bytes durable before the name points at them. */
    if (rc == SAW_OK) {
        int fd = open(tmp, O_RDONLY);
        if (fd < 0 || fsync(fd) != 0)
            rc = saw_error_set(err, SAW_E_IO, "%s: cannot sync: %s", tmp, strerror(errno));
        if (fd >= 0)
            close(fd);
    }
    if (rc == SAW_OK && stop && *stop)
        rc = saw_error_set(err, SAW_E_INTR, "%s: interrupted; earlier file left untouched", path);
    if (rc == SAW_OK && rename(tmp, path) != 0)
        rc = saw_error_set(err, SAW_E_IO, "%s: cannot rename into place: %s", path,
                           strerror(errno));
    if (rc != SAW_OK)
        remove(tmp);
    return rc;
}
