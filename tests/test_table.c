/* test_table.c -- the table loader and multilinear interpolation (runtime/table.c), on
 * synthetic tables written by the generator's writer (saw_sweep_write). */
#include <criterion/criterion.h>
#include <hdf5.h>
#include <hdf5_hl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <dirent.h>
#include <sys/wait.h>

#include "saw/sweep.h"
#include "saw/table.h"

/* A scratch folder per test process. */
static char dir[256];

static void setup(void)
{
    snprintf(dir, sizeof dir, "build/test_table.%ld", (long)getpid());
    char cmd[300];
    snprintf(cmd, sizeof cmd, "mkdir -p %s", dir);
    cr_assert_eq(system(cmd), 0);
}

static void teardown(void)
{
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    (void)!system(cmd);
}

static const char *pathf(const char *name)
{
    static char p[4][400];
    static int k;
    k = (k + 1) & 3;
    snprintf(p[k], sizeof p[k], "%s/%s", dir, name);
    return p[k];
}

/* Axes: TE uniform, LE uniform (2 points), alpha NON-uniform, V uniform. */
static const double ax_tef[] = {-10, -5, 0, 5, 10};
static const double ax_lef[] = {-4, 4};
static const double ax_alpha[] = {-4, -1, 0, 0.5, 3, 10};
static const double ax_v[] = {20, 30, 40, 50};

static saw_sweep_grid grid(void)
{
    saw_sweep_grid g = {{5, 2, 6, 4},
                        {ax_tef, ax_lef, ax_alpha, ax_v},
                        {"-10:5:10", "-4:8:4", "-4, -1, 0, 0.5, 3, 10", "20:10:50"}};
    return g;
}

/* A multilinear function per output k: every product of the 4 coordinates with its own
 * coefficient, so multilinear interpolation must reproduce it exactly (to round-off). */
static double mlin(int k, const double x[4])
{
    double f = 0;
    for (int m = 0; m < 16; m++) {
        double term = 1.0 + 0.37 * k + 0.11 * m - 0.05 * k * ((m * 7) % 5);
        for (int a = 0; a < 4; a++)
            if (m & (1 << a))
                term *= x[a] / (a == 3 ? 30.0 : 5.0);
        f += term;
    }
    return f;
}

static void attrs_default(saw_sweep_attrs *a, const char *hash)
{
    memset(a, 0, sizeof *a);
    a->generator_version = "test";
    a->config_text = "[grid]\n";
    a->config_sha256 = hash;
    a->solver_method = "newton";
    a->solver_tol = 1e-10;
    a->solver_max_iter = 50;
    a->solver_panels = 160;
    a->warm_start = 1;
    a->threads = 1;
    a->wall_time_s = 0.5;
    a->S_m2 = 1.0;
    a->b_m = 3.0;
    a->Ixx_kgm2 = 2.0;
    a->rho_kg_m3 = 1.225;
    a->mass_kg = 10;
}

#define HASH "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef"

/* The derived columns (L_*, Cl_*) the lookup forms from the moments at speed V, and which
 * the writer's record must therefore hold at each node: those of saw_sweep_record with
 * attrs_default's aircraft constants. */
static int is_derived(int k)
{
    return k >= SAW_T_L_DTEF;
}

static void derive(double rec[SAW_TABLE_NOUT], double V)
{
    saw_sweep_attrs a;
    attrs_default(&a, HASH);
    saw_aero_result r;
    memset(&r, 0, sizeof r);
    r.status = SAW_AERO_CONVERGED;
    r.lift_N = rec[SAW_T_LIFT], r.M_Nm = rec[SAW_T_M], r.pitch_Nm = rec[SAW_T_PITCH];
    r.tip_w_m = rec[SAW_T_TIP_W], r.tip_twist_deg = rec[SAW_T_TIP_TWIST];
    r.dM_dtef = rec[SAW_T_DM_DTEF], r.dM_dlef = rec[SAW_T_DM_DLEF], r.dM_dp = rec[SAW_T_DM_DP];
    r.dlift_dalpha = rec[SAW_T_DLIFT_DALPHA], r.dM_dalpha = rec[SAW_T_DM_DALPHA];
    r.dlift_dtef = rec[SAW_T_DLIFT_DTEF], r.dlift_dlef = rec[SAW_T_DLIFT_DLEF];
    saw_sweep_record(&r, V, a.rho_kg_m3, a.S_m2, a.b_m, a.Ixx_kgm2, rec);
}

/* Output k at x of the synthetic tables: mlin for the stored columns, the derived ones
 * from mlin's moments at x. */
static double mlin_out(int k, const double x[4])
{
    if (!is_derived(k))
        return mlin(k, x);
    double rec[SAW_TABLE_NOUT];
    for (int j = 0; j < SAW_TABLE_NOUT; j++)
        rec[j] = mlin(j, x);
    derive(rec, x[3]);
    return rec[k];
}

/* Write a synthetic table: values mlin() (or random if rnd), status converged except
 * where bad_node >= 0. Returns the data (caller frees). */
static double *make_table(const char *path, int rnd, long bad_node, int32_t bad_status)
{
    saw_sweep_grid g = grid();
    size_t nn = (size_t)g.n[0] * g.n[1] * g.n[2] * g.n[3];
    double *data = malloc(nn * SAW_TABLE_NOUT * sizeof *data);
    int32_t *st = calloc(nn, sizeof *st), *it = calloc(nn, sizeof *it);
    srand(7);
    size_t node = 0;
    for (int i0 = 0; i0 < g.n[0]; i0++)
        for (int i1 = 0; i1 < g.n[1]; i1++)
            for (int i2 = 0; i2 < g.n[2]; i2++)
                for (int i3 = 0; i3 < g.n[3]; i3++, node++) {
                    double x[4] = {g.v[0][i0], g.v[1][i1], g.v[2][i2], g.v[3][i3]};
                    for (int k = 0; k < SAW_TABLE_NOUT; k++)
                        data[node * SAW_TABLE_NOUT + k] =
                            rnd ? (double)rand() / RAND_MAX - 0.5 : mlin(k, x);
                    derive(data + node * SAW_TABLE_NOUT, x[3]);
                    it[node] = 3 + (int)(node % 4);
                }
    if (bad_node >= 0) {
        st[bad_node] = bad_status;
        for (int k = 0; k < SAW_TABLE_NOUT; k++)
            data[bad_node * SAW_TABLE_NOUT + k] = NAN;
    }
    saw_sweep_attrs a;
    attrs_default(&a, HASH);
    saw_error e;
    saw_error_clear(&e);
    int rc = saw_sweep_write(path, &g, data, st, it, &a, NULL, &e);
    cr_assert_eq(rc, SAW_OK, "write: %s", e.msg);
    free(st);
    free(it);
    return data;
}

static saw_table *load_ok(const char *path, const char *hash)
{
    saw_table *t = NULL;
    saw_error e;
    saw_error_clear(&e);
    saw_table_load_options o = {hash};
    int rc = saw_table_load(&t, path, &o, &e);
    cr_assert_eq(rc, SAW_OK, "load: %s", e.msg);
    return t;
}

static int load_err(const char *path, const char *hash, saw_error *e)
{
    saw_table *t = NULL;
    saw_error_clear(e);
    saw_table_load_options o = {hash};
    int rc = saw_table_load(&t, path, &o, e);
    cr_assert_null(t);
    return rc;
}

TestSuite(table, .init = setup, .fini = teardown);

/* f(x) multilinear => the multilinear interpolant is f itself, inside every cell. */
Test(table, multilinear_function_reproduced_exactly)
{
    const char *p = pathf("ml.h5");
    free(make_table(p, 0, -1, 0));
    saw_table *t = load_ok(p, HASH);
    saw_table_cursor c;
    saw_table_cursor_init(&c, 1);
    srand(11);
    double maxerr = 0;
    for (int q = 0; q < 20000; q++) {
        double x[4] = {-10 + 20.0 * rand() / RAND_MAX, -4 + 8.0 * rand() / RAND_MAX,
                       -4 + 14.0 * rand() / RAND_MAX, 20 + 30.0 * rand() / RAND_MAX};
        double out[SAW_TABLE_NOUT];
        int f = saw_table_interp(t, &c, x, out);
        cr_assert_eq(f, 0);
        for (int k = 0; k < SAW_TABLE_NOUT; k++) {
            double ref = mlin_out(k, x);
            double e = fabs(out[k] - ref) / (1 + fabs(ref));
            if (e > maxerr)
                maxerr = e;
        }
    }
    cr_assert_lt(maxerr, 1e-13, "max relative error %g", maxerr);
    cr_assert_eq(c.queries, 20000);
    saw_table_free(t);
}

/* At every grid node the interpolant returns the stored value bit for bit. */
Test(table, equal_at_grid_nodes)
{
    const char *p = pathf("nodes.h5");
    double *data = make_table(p, 1, -1, 0);
    saw_table *t = load_ok(p, NULL);
    saw_table_cursor c;
    saw_table_cursor_init(&c, 1);
    saw_sweep_grid g = grid();
    size_t node = 0;
    for (int i0 = 0; i0 < g.n[0]; i0++)
        for (int i1 = 0; i1 < g.n[1]; i1++)
            for (int i2 = 0; i2 < g.n[2]; i2++)
                for (int i3 = 0; i3 < g.n[3]; i3++, node++) {
                    double x[4] = {g.v[0][i0], g.v[1][i1], g.v[2][i2], g.v[3][i3]};
                    double out[SAW_TABLE_NOUT];
                    cr_assert_eq(saw_table_interp(t, &c, x, out), 0);
                    for (int k = 0; k < SAW_TABLE_NOUT; k++)
                        cr_assert_eq(out[k], data[node * SAW_TABLE_NOUT + k],
                                     "node %zu output %d: %.17g vs %.17g", node, k, out[k],
                                     data[node * SAW_TABLE_NOUT + k]);
                }
    /* The in-memory layout is the documented node-major one. */
    cr_assert_eq(memcmp(saw_table_data(t), data, node * SAW_TABLE_NOUT * sizeof(double)), 0);
    free(data);
    saw_table_free(t);
}

/* An independent interpolator (recursive 1-D lerps, axis by axis, located by linear search)
 * on random data: both must agree to round-off, whatever the cursor's history. */
static double ref_interp_stored(const double *data, const saw_sweep_grid *g, const double x[4],
                                int k)
{
    int lo[4];
    double tt[4];
    for (int a = 0; a < 4; a++) {
        int i = 0;
        while (i < g->n[a] - 2 && x[a] >= g->v[a][i + 1])
            i++;
        lo[a] = i;
        tt[a] = (x[a] - g->v[a][i]) / (g->v[a][i + 1] - g->v[a][i]);
    }
    double v8[8];
    for (int m = 0; m < 8; m++) { /* along speed first */
        int i0 = lo[0] + ((m >> 2) & 1), i1 = lo[1] + ((m >> 1) & 1), i2 = lo[2] + (m & 1);
        size_t n0 = (((size_t)i0 * g->n[1] + i1) * g->n[2] + i2) * g->n[3] + lo[3];
        double a0 = data[n0 * SAW_TABLE_NOUT + k], a1 = data[(n0 + 1) * SAW_TABLE_NOUT + k];
        v8[m] = a0 + tt[3] * (a1 - a0);
    }
    double v4[4], v2[2];
    for (int m = 0; m < 4; m++)
        v4[m] = v8[2 * m] + tt[2] * (v8[2 * m + 1] - v8[2 * m]);
    for (int m = 0; m < 2; m++)
        v2[m] = v4[2 * m] + tt[1] * (v4[2 * m + 1] - v4[2 * m]);
    return v2[0] + tt[0] * (v2[1] - v2[0]);
}

/* The same with the derived columns formed from the interpolated moments at x's speed. */
static double ref_interp(const double *data, const saw_sweep_grid *g, const double x[4], int k)
{
    if (!is_derived(k))
        return ref_interp_stored(data, g, x, k);
    double rec[SAW_TABLE_NOUT];
    for (int j = 0; j < SAW_TABLE_NOUT; j++)
        rec[j] = ref_interp_stored(data, g, x, j);
    derive(rec, x[3]);
    return rec[k];
}

Test(table, agrees_with_independent_interpolator)
{
    const char *p = pathf("rnd.h5");
    double *data = make_table(p, 1, -1, 0);
    saw_table *t = load_ok(p, NULL);
    saw_sweep_grid g = grid();
    saw_table_cursor c, fresh;
    saw_table_cursor_init(&c, 0);
    srand(5);
    double x[4] = {0, 0, 0, 30};
    for (int q = 0; q < 5000; q++) {
        /* half random jumps, half small steps (trajectory: cursor reuse) */
        if (q % 2) {
            x[0] = -10 + 20.0 * rand() / RAND_MAX;
            x[1] = -4 + 8.0 * rand() / RAND_MAX;
            x[2] = -4 + 14.0 * rand() / RAND_MAX;
            x[3] = 20 + 30.0 * rand() / RAND_MAX;
        } else {
            x[2] = fmin(10, fmax(-4, x[2] + 0.3 * ((double)rand() / RAND_MAX - 0.5)));
            x[3] = fmin(50, fmax(20, x[3] + 2.0 * ((double)rand() / RAND_MAX - 0.5)));
        }
        double out[SAW_TABLE_NOUT], out2[SAW_TABLE_NOUT];
        cr_assert_eq(saw_table_interp(t, &c, x, out), 0);
        saw_table_cursor_init(&fresh, 0);
        cr_assert_eq(saw_table_interp(t, &fresh, x, out2), 0);
        for (int k = 0; k < SAW_TABLE_NOUT; k++) {
            double r = ref_interp(data, &g, x, k);
            cr_assert_lt(fabs(out[k] - r), 1e-14 * 16, "q %d k %d: %.17g vs %.17g", q, k,
                         out[k], r);
            cr_assert_eq(out[k], out2[k], "cursor history changed the result");
        }
    }
    free(data);
    saw_table_free(t);
}

/* Every vector kernel the CPU has computes the same interpolant (to round-off; each sums in
 * the same order, the ISA only changes the vector width). */
Test(table, kernels_agree)
{
    const char *p = pathf("kern.h5");
    double *data = make_table(p, 1, -1, 0);
    saw_table *t = load_ok(p, NULL);
    saw_sweep_grid g = grid();
    const char *names[3] = {"sse2", "avx2", "avx512f"};
    int tried = 0;
    for (int n = 0; n < 3; n++) {
        saw_error e;
        if (saw_table_set_kernel(t, names[n], &e) != SAW_OK) {
            cr_assert_neq(n, 0, "sse2 must always be available: %s", e.msg);
            continue;
        }
        cr_assert_str_eq(saw_table_kernel(t), names[n]);
        tried++;
        saw_table_cursor c;
        saw_table_cursor_init(&c, 0);
        srand(3);
        for (int q = 0; q < 2000; q++) {
            double x[4] = {-12 + 24.0 * rand() / RAND_MAX, -5 + 10.0 * rand() / RAND_MAX,
                           -5 + 16.0 * rand() / RAND_MAX, 18 + 34.0 * rand() / RAND_MAX};
            double out[SAW_TABLE_NOUT];
            cr_assert_geq(saw_table_interp(t, &c, x, out), 0);
            double xc[4];
            for (int a = 0; a < 4; a++)
                xc[a] = fmin(fmax(x[a], g.v[a][0]), g.v[a][g.n[a] - 1]);
            for (int k = 0; k < SAW_TABLE_NOUT; k++)
                cr_assert_lt(fabs(out[k] - ref_interp(data, &g, xc, k)), 1e-14 * 16,
                             "%s q %d k %d", names[n], q, k);
        }
    }
    saw_error e;
    cr_assert_eq(saw_table_set_kernel(t, "mmx", &e), SAW_E_INVAL);
    cr_assert_geq(tried, 1);
    free(data);
    saw_table_free(t);
}

/* Out of range: clamp (value at the clamped point, flag, counter per axis) or refuse. */
Test(table, clamping_and_refusing_at_edges)
{
    const char *p = pathf("edge.h5");
    free(make_table(p, 0, -1, 0));
    saw_table *t = load_ok(p, NULL);
    saw_table_cursor c;
    saw_table_cursor_init(&c, 0);
    double out[SAW_TABLE_NOUT], ref[SAW_TABLE_NOUT];
    double x[4] = {12, 0, -7, 35}, xc[4] = {10, 0, -4, 35};
    int f = saw_table_interp(t, &c, x, out);
    cr_assert_eq(f, SAW_TABLE_CLAMPED(SAW_AX_TEF) | SAW_TABLE_CLAMPED(SAW_AX_ALPHA));
    cr_assert_eq(c.clamped[SAW_AX_TEF], 1);
    cr_assert_eq(c.clamped[SAW_AX_LEF], 0);
    cr_assert_eq(c.clamped[SAW_AX_ALPHA], 1);
    cr_assert_eq(c.clamped[SAW_AX_SPEED], 0);
    cr_assert_eq(saw_table_interp(t, &c, xc, ref), 0);
    for (int k = 0; k < SAW_TABLE_NOUT; k++)
        cr_assert_eq(out[k], ref[k]);
    double xs[4] = {0, 0, 0, 1e9};
    cr_assert_eq(saw_table_interp(t, &c, xs, out), SAW_TABLE_CLAMPED(SAW_AX_SPEED));
    cr_assert_eq(c.clamped[SAW_AX_SPEED], 1);
    /* NaN cannot be clamped: refused in either mode. */
    double xn[4] = {0, NAN, 0, 30};
    cr_assert_eq(saw_table_interp(t, &c, xn, out), SAW_E_DOMAIN);
    cr_assert(isnan(out[0]));

    saw_table_cursor r;
    saw_table_cursor_init(&r, 1);
    cr_assert_eq(saw_table_interp(t, &r, x, out), SAW_E_DOMAIN);
    cr_assert_eq(saw_table_interp(t, &r, xs, out), SAW_E_DOMAIN);
    cr_assert_eq(r.clamped[SAW_AX_TEF] + r.clamped[SAW_AX_SPEED], 0);
    /* The edges themselves are inside. */
    double xe[4] = {-10, 4, 10, 50};
    cr_assert_eq(saw_table_interp(t, &r, xe, out), 0);
    cr_assert_float_eq(out[3], mlin(3, xe), 1e-12 * (1 + fabs(out[3])));
    saw_table_free(t);
}

/* A cell with a non-converged corner: every output NaN, flagged and counted; neighbouring
 * cells without that corner unaffected. */
Test(table, non_converged_corner_reported)
{
    const char *p = pathf("bad.h5");
    /* node (tef 2, lef 0, alpha 3, V 1): tef 0, lef -4, alpha 0.5, V 30 */
    long bad = ((2 * 2 + 0) * 6 + 3) * 4 + 1;
    free(make_table(p, 0, bad, SAW_AERO_DIVERGED));
    saw_table *t = load_ok(p, NULL);
    cr_assert_eq(saw_table_status(t)[bad], SAW_AERO_DIVERGED);
    saw_table_cursor c;
    saw_table_cursor_init(&c, 1);
    double out[SAW_TABLE_NOUT];
    double x[4] = {2, -3, 1, 35}; /* cell tef [0,5], lef, alpha [0.5,3], V [30,40] */
    int f = saw_table_interp(t, &c, x, out);
    cr_assert_eq(f, SAW_TABLE_BADCELL);
    for (int k = 0; k < SAW_TABLE_NOUT; k++)
        cr_assert(isnan(out[k]));
    cr_assert_eq(c.bad_cells, 1);
    double y[4] = {2, -3, 1, 45}; /* V [40,50]: no bad corner */
    cr_assert_eq(saw_table_interp(t, &c, y, out), 0);
    cr_assert_float_eq(out[0], mlin(0, y), 1e-12 * fabs(out[0]));
    cr_assert_eq(c.bad_cells, 1);
    saw_table_free(t);
}

/* Root attributes round trip; every dataset has units/description and its scales. */
Test(table, schema_of_written_file)
{
    const char *p = pathf("schema.h5");
    free(make_table(p, 0, -1, 0));
    saw_table *t = load_ok(p, HASH);
    cr_assert_str_eq(saw_table_attr(t, "config_sha256"), HASH);
    cr_assert_str_eq(saw_table_attr(t, "generator_version"), "test");
    cr_assert_str_eq(saw_table_attr(t, "grid_alpha_deg"), "-4, -1, 0, 0.5, 3, 10");
    cr_assert_eq(saw_table_attr_num(t, "schema_version"), SAW_TABLE_SCHEMA_VERSION);
    cr_assert_eq(saw_table_attr_num(t, "Ixx_kgm2"), 2.0);
    cr_assert_eq(saw_table_attr_num(t, "solver_tol"), 1e-10);
    cr_assert(isnan(saw_table_attr_num(t, "no_such")));
    cr_assert_null(saw_table_attr(t, "no_such"));
    cr_assert_not_null(saw_table_attr(t, "created_utc"));
    cr_assert_eq(saw_table_axis_len(t, SAW_AX_ALPHA), 6);
    cr_assert_eq(saw_table_axis(t, SAW_AX_SPEED)[3], 50);
    saw_table_free(t);

    hid_t f = H5Fopen(p, H5F_ACC_RDONLY, H5P_DEFAULT);
    cr_assert_geq(f, 0);
    hid_t ax[4];
    for (int a = 0; a < 4; a++) {
        ax[a] = H5Dopen2(f, saw_table_axis_names[a], H5P_DEFAULT);
        cr_assert_geq(ax[a], 0);
        cr_assert_gt(H5DSis_scale(ax[a]), 0);
        cr_assert_gt(H5Aexists(ax[a], "units"), 0);
    }
    for (int k = 0; k < SAW_TABLE_NOUT + 2; k++) {
        const char *nm = k < SAW_TABLE_NOUT ? saw_table_columns()[k].name
                                            : (k == SAW_TABLE_NOUT ? "status" : "iterations");
        hid_t d = H5Dopen2(f, nm, H5P_DEFAULT);
        cr_assert_geq(d, 0, "%s", nm);
        cr_assert_gt(H5Aexists(d, "units"), 0, "%s", nm);
        cr_assert_gt(H5Aexists(d, "description"), 0, "%s", nm);
        for (unsigned a = 0; a < 4; a++)
            cr_assert_gt(H5DSis_attached(d, ax[a], a), 0, "%s dim %u", nm, a);
        H5Dclose(d);
    }
    const char *root[] = {"schema_version", "generator_version", "config_text", "config_sha256",
                          "solver_tol", "solver_max_iter", "grid_tef_deg", "grid_lef_deg",
                          "grid_alpha_deg", "grid_speed_m_s", "created_utc", "threads",
                          "wall_time_s", "S_m2", "b_m", "Ixx_kgm2", "rho_kg_m3", "mass_kg"};
    for (size_t i = 0; i < sizeof root / sizeof root[0]; i++)
        cr_assert_gt(H5Aexists(f, root[i]), 0, "%s", root[i]);
    for (int a = 0; a < 4; a++)
        H5Dclose(ax[a]);
    H5Fclose(f);
}

/* The writer leaves nothing but the final file; a failed write leaves the earlier file. */
static int count_tmp(void)
{
    DIR *d = opendir(dir);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strstr(e->d_name, ".tmp."))
            n++;
    closedir(d);
    return n;
}

Test(table, writer_is_atomic)
{
    const char *p = pathf("atomic.h5");
    free(make_table(p, 0, -1, 0));
    cr_assert_eq(count_tmp(), 0);
    /* A bad grid is refused before anything is created. */
    saw_sweep_grid g = grid();
    double bad_axis[] = {20, 30, 30, 50};
    g.v[3] = bad_axis;
    saw_sweep_attrs a;
    attrs_default(&a, HASH);
    size_t nn = 5 * 2 * 6 * 4;
    double *data = calloc(nn * SAW_TABLE_NOUT, sizeof *data);
    int32_t *st = calloc(nn, sizeof *st);
    saw_error e;
    saw_error_clear(&e);
    cr_assert_eq(saw_sweep_write(p, &g, data, st, st, &a, NULL, &e), SAW_E_INVAL);
    cr_assert(strstr(e.msg, "speed_m_s") && strstr(e.msg, "strictly increasing"), "%s", e.msg);
    /* An interrupt before the rename removes the temporary; the earlier file stays. */
    volatile sig_atomic_t stop = 1;
    g = grid();
    cr_assert_eq(saw_sweep_write(p, &g, data, st, st, &a, &stop, &e), SAW_E_INTR);
    cr_assert_eq(count_tmp(), 0);
    saw_table *t = load_ok(p, HASH); /* still the mlin table */
    double out[SAW_TABLE_NOUT], x[4] = {1, 1, 1, 31};
    saw_table_cursor c;
    saw_table_cursor_init(&c, 1);
    saw_table_interp(t, &c, x, out);
    cr_assert_float_eq(out[5], mlin(5, x), 1e-12 * fabs(out[5]));
    saw_table_free(t);
    /* An unwritable folder: an IO error naming the temporary. */
    cr_assert_lt(saw_sweep_write("build/no/such/dir/x.h5", &g, data, st, st, &a, NULL, &e), 0);
    cr_assert(strstr(e.msg, "build/no/such/dir/x.h5"), "%s", e.msg);
    free(data);
    free(st);
}

/* ---- refusals ---- */
Test(table, missing_file_refused)
{
    saw_error e;
    cr_assert_eq(load_err(pathf("nope.h5"), NULL, &e), SAW_E_IO);
    cr_assert(strstr(e.msg, "nope.h5") && strstr(e.msg, "No such file"), "%s", e.msg);
}

Test(table, foreign_file_refused)
{
    const char *p = pathf("foreign.h5");
    FILE *f = fopen(p, "w");
    fputs("tef_deg,lef_deg\n1,2\n", f);
    fclose(f);
    saw_error e;
    cr_assert_eq(load_err(p, NULL, &e), SAW_E_HDF5);
    cr_assert(strstr(e.msg, "foreign.h5") && strstr(e.msg, "not an HDF5 file"), "%s", e.msg);

    /* An HDF5 file that is not a saw table. */
    const char *q = pathf("other.h5");
    hid_t h = H5Fcreate(q, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t n = 3;
    hid_t s = H5Screate_simple(1, &n, NULL);
    hid_t d = H5Dcreate2(h, "x", H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dclose(d);
    H5Sclose(s);
    H5Fclose(h);
    cr_assert_eq(load_err(q, NULL, &e), SAW_E_HDF5);
    cr_assert(strstr(e.msg, "not a saw table") && strstr(e.msg, "schema_version"), "%s", e.msg);
}

Test(table, truncated_file_refused)
{
    const char *p = pathf("trunc.h5");
    free(make_table(p, 0, -1, 0));
    FILE *f = fopen(p, "r+");
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fclose(f);
    cr_assert_eq(truncate(p, n / 2), 0);
    saw_error e;
    cr_assert_lt(load_err(p, NULL, &e), 0);
    cr_assert(strstr(e.msg, "trunc.h5") && strstr(e.msg, "truncated"), "%s", e.msg);
}

Test(table, stale_table_refused)
{
    const char *p = pathf("stale.h5");
    free(make_table(p, 0, -1, 0));
    saw_error e;
    char other[65];
    memcpy(other, HASH, 65);
    other[0] = 'f';
    cr_assert_eq(load_err(p, other, &e), SAW_E_INVAL);
    cr_assert(strstr(e.msg, "stale.h5: table is stale: config hash differs (regenerate with "
                            "make tables)"),
              "%s", e.msg);
}

/* Edit a good file with raw HDF5 and expect the loader's reason. */
static void edit_and_expect(const char *name, void (*edit)(hid_t), const char *why)
{
    const char *p = pathf(name);
    free(make_table(p, 0, -1, 0));
    hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
    cr_assert_geq(f, 0);
    edit(f);
    H5Fclose(f);
    saw_error e;
    cr_assert_lt(load_err(p, NULL, &e), 0);
    cr_assert(strstr(e.msg, name) && strstr(e.msg, why), "expected '%s' in: %s", why, e.msg);
}

static void set_version_99(hid_t f)
{
    hid_t a = H5Aopen(f, "schema_version", H5P_DEFAULT);
    int v = 99;
    H5Awrite(a, H5T_NATIVE_INT, &v);
    H5Aclose(a);
}
static void drop_dataset(hid_t f) { H5Ldelete(f, "dM_dp", H5P_DEFAULT); }
static void axis_not_increasing(hid_t f)
{
    hid_t d = H5Dopen2(f, "alpha_deg", H5P_DEFAULT);
    double v[6] = {-4, -1, 0, 0, 3, 10};
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
    H5Dclose(d);
}
static void detach_scale(hid_t f)
{
    hid_t d = H5Dopen2(f, "lift", H5P_DEFAULT), s = H5Dopen2(f, "speed_m_s", H5P_DEFAULT);
    H5DSdetach_scale(d, s, 3);
    H5Dclose(s);
    H5Dclose(d);
}
static void nan_in_converged(hid_t f)
{
    hid_t d = H5Dopen2(f, "Cl_p", H5P_DEFAULT);
    double *buf = malloc(240 * sizeof *buf);
    H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
    buf[17] = NAN;
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
    free(buf);
    H5Dclose(d);
}
static void bad_status_code(hid_t f)
{
    hid_t d = H5Dopen2(f, "status", H5P_DEFAULT);
    int32_t buf[240] = {0};
    buf[3] = 7;
    H5Dwrite(d, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
    H5Dclose(d);
}
static void wrong_shape(hid_t f)
{
    H5Ldelete(f, "tip_twist", H5P_DEFAULT);
    hsize_t dims[4] = {5, 2, 6, 3};
    hid_t s = H5Screate_simple(4, dims, NULL);
    hid_t d = H5Dcreate2(f, "tip_twist", H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT,
                         H5P_DEFAULT);
    H5Dclose(d);
    H5Sclose(s);
}

Test(table, unknown_schema_refused) { edit_and_expect("v99.h5", set_version_99, "schema version 99"); }
Test(table, missing_dataset_refused) { edit_and_expect("nodp.h5", drop_dataset, "'dM_dp' missing"); }
Test(table, axis_not_increasing_refused)
{
    edit_and_expect("axis.h5", axis_not_increasing, "'alpha_deg': not strictly increasing");
}
Test(table, unattached_scale_refused)
{
    edit_and_expect("scale.h5", detach_scale, "'lift': dimension 3 has no 'speed_m_s' scale");
}
Test(table, non_finite_converged_value_refused)
{
    edit_and_expect("nan.h5", nan_in_converged, "'Cl_p' at tef -10, lef -4, alpha 3 deg, V 30 m/s");
}
Test(table, bad_status_refused) { edit_and_expect("st.h5", bad_status_code, "not a status code"); }
Test(table, wrong_shape_refused) { edit_and_expect("shape.h5", wrong_shape, "shape 5x2x6x3"); }

/* A single-breakpoint axis (e.g. one speed) is a legal table: no interpolation along it. */
Test(table, single_point_axis)
{
    const char *p = pathf("one.h5");
    static const double v1[] = {40};
    saw_sweep_grid g = grid();
    g.n[3] = 1;
    g.v[3] = v1;
    size_t nn = 5 * 2 * 6;
    double *data = malloc(nn * SAW_TABLE_NOUT * sizeof *data);
    int32_t *st = calloc(nn, sizeof *st);
    size_t node = 0;
    for (int i0 = 0; i0 < 5; i0++)
        for (int i1 = 0; i1 < 2; i1++)
            for (int i2 = 0; i2 < 6; i2++, node++) {
                double x[4] = {ax_tef[i0], ax_lef[i1], ax_alpha[i2], 40};
                for (int k = 0; k < SAW_TABLE_NOUT; k++)
                    data[node * SAW_TABLE_NOUT + k] = mlin(k, x);
            }
    saw_sweep_attrs a;
    attrs_default(&a, HASH);
    saw_error e;
    cr_assert_eq(saw_sweep_write(p, &g, data, st, st, &a, NULL, &e), SAW_OK, "%s", e.msg);
    saw_table *t = load_ok(p, NULL);
    saw_table_cursor c;
    saw_table_cursor_init(&c, 0);
    double x[4] = {3, 1, 2, 40}, out[SAW_TABLE_NOUT];
    cr_assert_eq(saw_table_interp(t, &c, x, out), 0);
    cr_assert_float_eq(out[7], mlin(7, x), 1e-12 * fabs(out[7]));
    x[3] = 45;
    cr_assert_eq(saw_table_interp(t, &c, x, out), SAW_TABLE_CLAMPED(SAW_AX_SPEED));
    saw_table_free(t);
    free(data);
    free(st);
}

/* The Table I record: antisymmetric-deflection derivatives from the semi-wing ones. */
Test(table, table1_record_from_semiwing_derivatives)
{
    saw_aero_result r;
    memset(&r, 0, sizeof r);
    r.status = SAW_AERO_CONVERGED;
    r.dM_dtef = 30.0;  /* N m/rad */
    r.dM_dlef = -12.0; /* N m/rad */
    r.dM_dp = 4.0;     /* N m s/rad */
    double rec[SAW_TABLE_NOUT];
    double V = 40, rho = 1.2, S = 1.0, b = 3.0, Ixx = 2.5;
    saw_sweep_record(&r, V, rho, S, b, Ixx, rec);
    double q = 0.5 * rho * V * V;
    cr_assert_float_eq(rec[SAW_T_L_DTEF], 2 * 30.0 / Ixx, 1e-14);
    cr_assert_float_eq(rec[SAW_T_L_DLEF], -2 * 12.0 / Ixx, 1e-14);
    cr_assert_float_eq(rec[SAW_T_L_P], -2 * 4.0 / Ixx, 1e-14);
    /* Table I: L_delta = rho V^2 S b Cl_delta / (2 Ixx) */
    cr_assert_float_eq(rec[SAW_T_L_DTEF], rho * V * V * S * b * rec[SAW_T_CL_DTEF] / (2 * Ixx),
                       1e-12);
    /* Table I: L_p = rho V^2 S b^2 Clp' / (2 Ixx V) with the paper's Clp' per p b / V,
     * and ours per p b / (2V): Clp' = Cl_p / 2. */
    cr_assert_float_eq(rec[SAW_T_L_P],
                       rho * V * V * S * b * b * (rec[SAW_T_CL_P] / 2) / (2 * Ixx * V), 1e-12);
    cr_assert_float_eq(rec[SAW_T_CL_P], -2 * 4.0 * (2 * V / b) / (q * S * b), 1e-14);
    r.status = SAW_AERO_STALLED;
    saw_sweep_record(&r, V, rho, S, b, Ixx, rec);
    for (int k = 0; k < SAW_TABLE_NOUT; k++)
        cr_assert(isnan(rec[k]));
}

/* What a user computes from the dimensional columns, at every point, relative to 1e-12:
 * L_d = 2 dM_d / Ixx, Cl_d = 2 dM_d / (q S b), L_p = -2 dM_dp / Ixx,
 * Cl_p = -2 dM_dp (2V/b) / (q S b), with the table's own aircraft constants. */
static void check_derived_consistent(const saw_table *t, int nq, unsigned seed)
{
    const double rho = saw_table_attr_num(t, "rho_kg_m3"), S = saw_table_attr_num(t, "S_m2");
    const double b = saw_table_attr_num(t, "b_m"), Ixx = saw_table_attr_num(t, "Ixx_kgm2");
    cr_assert(rho > 0 && S > 0 && b > 0 && Ixx > 0);
    saw_table_cursor c;
    saw_table_cursor_init(&c, 1);
    srand(seed);
    int checked = 0;
    for (int q = 0; q < nq; q++) {
        double x[4];
        for (int a = 0; a < 4; a++) {
            const double *v = saw_table_axis(t, a);
            const int n = saw_table_axis_len(t, a);
            x[a] = v[0] + (v[n - 1] - v[0]) * rand() / RAND_MAX;
        }
        double out[SAW_TABLE_NOUT];
        const int f = saw_table_interp(t, &c, x, out);
        cr_assert_geq(f, 0);
        if (f & SAW_TABLE_BADCELL)
            continue;
        const double qSb = 0.5 * rho * x[3] * x[3] * S * b;
        const double want[6][2] = {
            {out[SAW_T_L_DTEF], 2 * out[SAW_T_DM_DTEF] / Ixx},
            {out[SAW_T_L_DLEF], 2 * out[SAW_T_DM_DLEF] / Ixx},
            {out[SAW_T_L_P], -2 * out[SAW_T_DM_DP] / Ixx},
            {out[SAW_T_CL_DTEF], 2 * out[SAW_T_DM_DTEF] / qSb},
            {out[SAW_T_CL_DLEF], 2 * out[SAW_T_DM_DLEF] / qSb},
            {out[SAW_T_CL_P], -2 * out[SAW_T_DM_DP] * (2 * x[3] / b) / qSb},
        };
        for (int k = 0; k < 6; k++)
            cr_assert(fabs(want[k][0] - want[k][1]) <= 1e-12 * fabs(want[k][1]),
                      "query %d (%g, %g, %g, %g) derived column %d: %.17g vs %.17g", q, x[0], x[1],
                      x[2], x[3], k, want[k][0], want[k][1]);
        checked++;
    }
    cr_assert_gt(checked, nq / 2, "only %d of %d queries in converged cells", checked, nq);
}

Test(table, derived_columns_consistent_off_grid)
{
    /* Random stored columns (the derived ones written consistently at the nodes, as the
     * generator does): off the grid the lookup's derived columns follow the moments. */
    const char *p = pathf("derived.h5");
    free(make_table(p, 1, -1, 0));
    saw_table *t = load_ok(p, NULL);
    check_derived_consistent(t, 20000, 13);
    saw_table_free(t);
    /* and the default wing's generated table, where this used to fail by 5 % */
    const char *def = getenv("SAW_DEFAULT_TABLE");
    cr_assert(def, "SAW_DEFAULT_TABLE: the default table (make test sets it)");
    saw_table *d = load_ok(def, NULL);
    check_derived_consistent(d, 20000, 17);
    saw_table_free(d);
}

/* ---- the programs: saw-sim info / lookup ---- */
static const char *bin(void)
{
    const char *b = getenv("SAW_BIN");
    return b ? b : "build";
}

/* Run a shell command line; returns the exit status, stdout and stderr in files. */
static int sh(const char *cmdline)
{
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "%s >%s/out.txt 2>%s/err.txt", cmdline, dir, dir);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static char *read_text(const char *name)
{
    FILE *f = fopen(pathf(name), "r");
    cr_assert_not_null(f);
    static char buf[1 << 16];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    return buf;
}

Test(table, lookup_program_writes_every_output)
{
    const char *p = pathf("cli.h5");
    free(make_table(p, 0, -1, 0));
    char cmd[1024];
    snprintf(cmd, sizeof cmd,
             "printf 'tef_deg,lef_deg,alpha_deg,speed_m_s\\n1,2,3,25\\n# comment\\n\\n12,0,0,30\\n' "
             "| %s/saw-sim lookup %s",
             bin(), p);
    cr_assert_eq(sh(cmd), 0, "%s", read_text("err.txt"));
    char *out = read_text("out.txt");
    char *line2 = strchr(out, '\n');
    cr_assert_not_null(line2);
    *line2++ = '\0';
    /* header: the inputs, every output by name, flags */
    char expect[2048] = "tef_deg,lef_deg,alpha_deg,speed_m_s";
    for (int k = 0; k < SAW_TABLE_NOUT; k++) {
        strcat(expect, ",");
        strcat(expect, saw_table_columns()[k].name);
    }
    strcat(expect, ",flags");
    cr_assert_str_eq(out, expect);
    double v[4 + SAW_TABLE_NOUT + 1];
    char *s = line2;
    for (int i = 0; i < 4 + SAW_TABLE_NOUT + 1; i++) {
        v[i] = strtod(s, &s);
        s++;
    }
    double x[4] = {1, 2, 3, 25};
    for (int k = 0; k < SAW_TABLE_NOUT; k++)
        cr_assert_float_eq(v[4 + k], mlin_out(k, x), 1e-12 * (1 + fabs(v[4 + k])), "output %d", k);
    cr_assert_eq(v[4 + SAW_TABLE_NOUT], 0);
    /* the clamped row is flagged and reported */
    cr_assert(strstr(read_text("err.txt"), "1 of 2 rows clamped"), "%s", read_text("err.txt"));

    snprintf(cmd, sizeof cmd, "printf '1,2,3,25\\n1,2,three,25\\n' | %s/saw-sim lookup %s", bin(),
             p);
    cr_assert_eq(sh(cmd), 2);
    cr_assert(strstr(read_text("err.txt"), "<stdin>:2: expected 4 numbers"), "%s",
              read_text("err.txt"));
    snprintf(cmd, sizeof cmd, "printf '12,2,3,25\\n' | %s/saw-sim lookup --refuse %s", bin(), p);
    cr_assert_eq(sh(cmd), 1);
    cr_assert(strstr(read_text("err.txt"), "<stdin>:1: point (12, 2, 3, 25) is outside the grid"),
              "%s", read_text("err.txt"));
    snprintf(cmd, sizeof cmd, "%s/saw-sim lookup %s/nope.h5 </dev/null", bin(), dir);
    cr_assert_eq(sh(cmd), 2);
}

Test(table, info_program_describes_the_table)
{
    const char *p = pathf("info.h5");
    free(make_table(p, 0, 17, SAW_AERO_NOT_CONVERGED));
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "%s/saw-sim info %s", bin(), p);
    cr_assert_eq(sh(cmd), 0, "%s", read_text("err.txt"));
    char *out = read_text("out.txt");
    cr_assert(strstr(out, "alpha_deg     6 points  -4 .. 10 deg  non-uniform"), "%s", out);
    cr_assert(strstr(out, "status: 239 converged, 1 not converged, 0 diverged, 0 stalled"), "%s",
              out);
    cr_assert(strstr(out, "Cl_p             [1/rad]"), "%s", out);
    cr_assert(strstr(out, "config_sha256      " HASH), "%s", out);
    snprintf(cmd, sizeof cmd, "%s/saw-sim info --json %s", bin(), p);
    cr_assert_eq(sh(cmd), 0);
    out = read_text("out.txt");
    cr_assert(strstr(out, "\"status\": {\"converged\": 239, \"not_converged\": 1"), "%s", out);
    cr_assert(strstr(out, "\"name\": \"L_p\", \"units\": \"1/s\""), "%s", out);
    snprintf(cmd, sizeof cmd, "%s/saw-sim info --help", bin());
    cr_assert_eq(sh(cmd), 0);
    snprintf(cmd, sizeof cmd, "%s/saw-sim info", bin());
    cr_assert_eq(sh(cmd), 2);
}
