/* test_table.c -- the table loader and multilinear interpolation (runtime/table.c), on
 * synthetic tables written by the generator's writer (saw_sweep_write); the integrity
 * header and the structural refusals of docs/tables.md, each with the one line it prints;
 * a short mutation test of a real table (tests/mutate.h; `make mutate` runs the long one);
 * h5dump and h5py on a written table. */
#include <criterion/criterion.h>
#include <hdf5.h>
#include <hdf5_hl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <dirent.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include "mutate.h"
#include "saw/io.h"
#include "saw/sweep.h"
#include "saw/table.h"
#include "table_restamp.h"
#include "common.h"

/* A scratch folder per test process. */
static char dir[256];

static void setup(void)
{
    scratch_make(dir, sizeof dir, "test_table");
}

static void teardown(void)
{
    scratch_remove(dir);
}

static const char *pathf(const char *name)
{
    static char p[4][400];
    static int k;
    k = (k + 1) & 3;
    snprintf(p[k], sizeof p[k], "%s/%s", dir, name);
    return p[k];
}

/* The whole file (caller frees). */
static unsigned char *file_bytes(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    cr_assert_not_null(f, "%s", path);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = malloc((size_t)n + 1);
    cr_assert_eq(fread(b, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    *len = (size_t)n;
    return b;
}

static void put_bytes(const char *path, const unsigned char *b, size_t len)
{
    FILE *f = fopen(path, "wb");
    cr_assert_not_null(f, "%s", path);
    cr_assert_eq(fwrite(b, 1, len, f), len);
    cr_assert_eq(fclose(f), 0);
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
            cr_assert_lt(fabs(out[k] - r), 1e-14 * 16, "q %d k %d: %.17g vs %.17g", q, k, out[k],
                         r);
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
                cr_assert_lt(fabs(out[k] - ref_interp(data, &g, xc, k)), 1e-14 * 16, "%s q %d k %d",
                             names[n], q, k);
        }
    }
    saw_error e;
    cr_assert_eq(saw_table_set_kernel(t, "mmx", &e), SAW_E_INVAL);
    cr_assert_geq(tried, 1);
    free(data);
    saw_table_free(t);
}

/* saw_table_interp_pair is two saw_table_interp calls, bit for bit: flags, the pair
 * columns and the cursors, on every kernel, for pairs that share alpha and speed (a
 * simulation's two wings) or not, inside, outside (clamped or refused) and NaN, with
 * cursors of either policy and one cursor for both queries, and a cell with a
 * non-converged corner. */
Test(table, pair_is_two_single_queries_bit_for_bit)
{
    const char *p = pathf("pair.h5");
    long bad = ((2 * 2 + 0) * 6 + 3) * 4 + 1;
    free(make_table(p, 1, bad, SAW_AERO_DIVERGED));
    saw_table *t = load_ok(p, NULL);
    const char *names[3] = {"sse2", "avx2", "avx512f"};
    int tried = 0;
    for (int n = 0; n < 3; n++) {
        saw_error e;
        if (saw_table_set_kernel(t, names[n], &e) != SAW_OK)
            continue;
        tried++;
        saw_table_cursor pc[2], rc_[2];
        srand(11);
        int shared = 0, refused = 0, clamped = 0, badcell = 0;
        for (int q = 0; q < 6000; q++) {
            if (q % 500 == 0) /* new cursors: both policies, mixed */
                for (int i = 0; i < 2; i++) {
                    int refuse = (q / 500 + i) % 3 == 0;
                    saw_table_cursor_init(&pc[i], refuse);
                    saw_table_cursor_init(&rc_[i], refuse);
                }
            double x[2][4];
            for (int i = 0; i < 2; i++) {
                x[i][0] = -12 + 24.0 * rand() / RAND_MAX;
                x[i][1] = -5 + 10.0 * rand() / RAND_MAX;
                x[i][2] = -5 + 16.0 * rand() / RAND_MAX;
                x[i][3] = 18 + 34.0 * rand() / RAND_MAX;
            }
            if (rand() % 4) { /* the wings' case: the same alpha and speed */
                x[1][2] = x[0][2];
                x[1][3] = x[0][3];
            }
            if (rand() % 50 == 0)
                x[rand() % 2][rand() % 4] = NAN;
            if (rand() % 20 == 0) /* into the bad cell */
                x[0][0] = 2, x[0][1] = -3, x[0][2] = 1, x[0][3] = 35;
            const int same = q % 7 == 0; /* one cursor for both queries */
            saw_table_cursor *c[2] = {&pc[0], same ? &pc[0] : &pc[1]};
            double out[2][SAW_TABLE_NOUT], ref[2][SAW_TABLE_NOUT];
            int rc[2], want[2];
            saw_table_interp_pair(t, c, (const double(*)[4])x, out, rc);
            want[0] = saw_table_interp(t, &rc_[0], x[0], ref[0]);
            want[1] = saw_table_interp(t, same ? &rc_[0] : &rc_[1], x[1], ref[1]);
            for (int i = 0; i < 2; i++) {
                cr_assert_eq(rc[i], want[i], "%s q %d point %d", names[n], q, i);
                for (int j = 0; j < SAW_TABLE_NPAIR; j++) {
                    const int k = saw_table_pair_columns()[j];
                    cr_assert(memcmp(&out[i][k], &ref[i][k], sizeof(double)) == 0,
                              "%s q %d point %d output %d: %a, not %a", names[n], q, i, k,
                              out[i][k], ref[i][k]);
                }
                refused += want[i] < 0;
                clamped += want[i] > 0 && (want[i] & 0xf);
                badcell += want[i] > 0 && (want[i] & SAW_TABLE_BADCELL);
            }
            shared += !memcmp(&x[0][2], &x[1][2], 2 * sizeof(double));
            cr_assert(memcmp(pc, rc_, sizeof pc) == 0, "%s q %d: cursors differ", names[n], q);
        }
        cr_expect(shared > 3000 && refused > 100 && clamped > 1000 && badcell > 50,
                  "%s: %d shared, %d refused, %d clamped, %d bad cell", names[n], shared, refused,
                  clamped, badcell);
    }
    cr_assert_geq(tried, 1);
    saw_table_free(t);
}

/* A cursor's remembered cells are hints only: cells of another (larger) table, or any
 * garbage, give the bits a fresh cursor gives, with every kernel, inside and at the upper
 * edge of the grid, and the cursor then holds this table's cells. */
Test(table, remembered_cells_are_hints_only)
{
    const char *p = pathf("hint.h5");
    free(make_table(p, 1, -1, 0));
    saw_table *t = load_ok(p, NULL);
    saw_sweep_grid g = grid();
    const char *names[3] = {"sse2", "avx2", "avx512f"};
    static const int junk[][4] = {
        {1000, -5, 7, 99999}, {-1, -1, -1, -1}, {4, 1, 5, 3}, {0x7fffffff, 3, -0x7fffffff - 1, 2}};
    srand(23);
    for (int n = 0; n < 3; n++) {
        saw_error e;
        if (saw_table_set_kernel(t, names[n], &e) != SAW_OK)
            continue;
        for (int q = 0; q < 400; q++) {
            double x[4];
            for (int a = 0; a < 4; a++)
                x[a] = q % 5 == 0
                           ? g.v[a][g.n[a] - 1]
                           : g.v[a][0] + (g.v[a][g.n[a] - 1] - g.v[a][0]) * rand() / RAND_MAX;
            saw_table_cursor fresh, c;
            saw_table_cursor_init(&fresh, 0);
            saw_table_cursor_init(&c, 0);
            memcpy(c.cell, junk[q % 4], sizeof c.cell);
            double ref[SAW_TABLE_NOUT], out[SAW_TABLE_NOUT];
            cr_assert_eq(saw_table_interp(t, &fresh, x, ref), 0);
            cr_assert_eq(saw_table_interp(t, &c, x, out), 0);
            cr_assert(memcmp(out, ref, sizeof out) == 0, "%s q %d: a stale cell changed the result",
                      names[n], q);
            cr_assert(memcmp(c.cell, fresh.cell, sizeof c.cell) == 0, "%s q %d: cells", names[n],
                      q);
            for (int a = 0; a < 4; a++)
                cr_assert(c.cell[a] >= 0 && c.cell[a] < g.n[a] - 1);
        }
    }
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
    cr_assert_str_eq(saw_table_attr(t, "aero_model"), "strip");
    cr_assert_str_eq(saw_table_aero_model(t), "strip");
    cr_assert_eq(saw_table_attr_num(t, "vlm_strips"), 0);
    cr_assert_eq(saw_table_attr_num(t, "vlm_chord_panels"), 0);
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
    const char *root[] = {
        "schema_version",  "generator_version", "config_text",  "config_sha256",  "solver_tol",
        "solver_max_iter", "grid_tef_deg",      "grid_lef_deg", "grid_alpha_deg", "grid_speed_m_s",
        "created_utc",     "threads",           "wall_time_s",  "S_m2",           "b_m",
        "Ixx_kgm2",        "rho_kg_m3",         "mass_kg",      "aero_model",     "vlm_strips",
        "vlm_chord_panels"};
    for (size_t i = 0; i < sizeof root / sizeof root[0]; i++)
        cr_assert_gt(H5Aexists(f, root[i]), 0, "%s", root[i]);
    for (int a = 0; a < 4; a++)
        H5Dclose(ax[a]);
    H5Fclose(f);
}

/* The lattice model and its size round trip as the writer was given them. */
Test(table, aero_model_and_lattice_recorded)
{
    const char *p = pathf("vlm.h5");
    saw_sweep_grid g = grid();
    size_t nn = 5 * 2 * 6 * 4;
    double *data = calloc(nn * SAW_TABLE_NOUT, sizeof *data);
    int32_t *st = calloc(nn, sizeof *st);
    saw_sweep_attrs a;
    attrs_default(&a, HASH);
    a.aero_model = SAW_AERO_MODEL_VLM;
    a.vlm_strips = 5;
    a.vlm_chord_panels = 7;
    saw_error e;
    cr_assert_eq(saw_sweep_write(p, &g, data, st, st, &a, NULL, &e), SAW_OK, "%s", e.msg);
    saw_table *t = load_ok(p, HASH);
    cr_assert_str_eq(saw_table_attr(t, "aero_model"), "vlm");
    cr_assert_str_eq(saw_table_aero_model(t), "vlm");
    cr_assert_eq(saw_table_attr_num(t, "vlm_strips"), 5);
    cr_assert_eq(saw_table_attr_num(t, "vlm_chord_panels"), 7);
    saw_table_free(t);
    free(data);
    free(st);
}

/* The writer leaves nothing but the final file; a failed write leaves the earlier file. */
Test(table, writer_is_atomic)
{
    const char *p = pathf("atomic.h5");
    free(make_table(p, 0, -1, 0));
    cr_assert_eq(count_tmp(dir), 0);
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
    cr_assert_eq(count_tmp(dir), 0);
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
    cr_assert(strstr(e.msg, "foreign.h5: not a saw table: no 'saw table' integrity header"), "%s",
              e.msg);

    /* An HDF5 file that is not a saw table: without the header, refused before HDF5 ... */
    const char *q = pathf("other.h5");
    hid_t h = H5Fcreate(q, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t n = 3;
    hid_t s = H5Screate_simple(1, &n, NULL);
    hid_t d = H5Dcreate2(h, "x", H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dclose(d);
    H5Sclose(s);
    H5Fclose(h);
    cr_assert_eq(load_err(q, NULL, &e), SAW_E_HDF5);
    cr_assert(strstr(e.msg, "other.h5: an HDF5 file without the saw integrity header") &&
                  strstr(e.msg, "regenerate with saw-gen sweep"),
              "%s", e.msg);

    /* ... and with a valid header stamped onto it, by what it lacks. */
    const char *r = pathf("stamped.h5");
    hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
    H5Pset_userblock(fcpl, SAW_TABLE_USERBLOCK);
    h = H5Fcreate(r, H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
    s = H5Screate_simple(1, &n, NULL);
    d = H5Dcreate2(h, "x", H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dclose(d);
    H5Sclose(s);
    H5Fclose(h);
    H5Pclose(fcpl);
    size_t len;
    unsigned char *b = file_bytes(r, &len);
    cr_assert_eq(saw_table_stamp(b, len, &e), SAW_OK, "%s", e.msg);
    put_bytes(r, b, len);
    free(b);
    cr_assert_eq(load_err(r, NULL, &e), SAW_E_HDF5);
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
    char want[160];
    snprintf(want, sizeof want,
             "trunc.h5: truncated or extended: its HDF5 superblock records %ld "
             "bytes, the file has %ld; regenerate with saw-gen sweep",
             n, n / 2);
    cr_assert(strstr(e.msg, want), "%s", e.msg);
    cr_assert_eq(truncate(p, 300), 0); /* inside the integrity header */
    cr_assert_lt(load_err(p, NULL, &e), 0);
    cr_assert(strstr(e.msg, "trunc.h5: truncated: 300 bytes"), "%s", e.msg);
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

/* Edit a good file with raw HDF5, give it a valid digest again (as a deliberate editor
 * could: the digest detects corruption, it does not authenticate) and expect the loader's
 * structural reason -- one line naming the file -- with the file left as it was. */
static void edit_and_expect(const char *name, void (*edit)(hid_t), const char *why)
{
    const char *p = pathf(name);
    free(make_table(p, 0, -1, 0));
    hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
    cr_assert_geq(f, 0);
    edit(f);
    cr_assert_geq(H5Fclose(f), 0);
    cr_assert_eq(restamp(p), 0);
    size_t len;
    unsigned char *before = file_bytes(p, &len);
    saw_error e;
    cr_assert_lt(load_err(p, NULL, &e), 0);
    cr_assert(strstr(e.msg, name) && strstr(e.msg, why), "expected '%s' in: %s", why, e.msg);
    cr_assert_null(strchr(e.msg, '\n'), "%s", e.msg);
    mutation none = {0, before[0], before[0]};
    cr_assert(mutate_same(p, before, len, &none), "the loader changed %s", p);
    free(before);
}

static void set_version_99(hid_t f)
{
    hid_t a = H5Aopen(f, "schema_version", H5P_DEFAULT);
    int v = 99;
    H5Awrite(a, H5T_NATIVE_INT, &v);
    H5Aclose(a);
}
static void drop_dataset(hid_t f)
{
    H5Ldelete(f, "dM_dp", H5P_DEFAULT);
}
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
    hid_t d = H5Dcreate2(f, "tip_twist", H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dclose(d);
    H5Sclose(s);
}

Test(table, unknown_schema_refused)
{
    edit_and_expect("v99.h5", set_version_99, "schema version 99");
}
Test(table, missing_dataset_refused)
{
    edit_and_expect("nodp.h5", drop_dataset, "'dM_dp' missing");
}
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
Test(table, bad_status_refused)
{
    edit_and_expect("st.h5", bad_status_code, "not a status code");
}
Test(table, wrong_shape_refused)
{
    edit_and_expect("shape.h5", wrong_shape, "shape 5x2x6x3");
}

/* ---- integrity (docs/tables.md "Integrity") ---- */

/* The user block holds the documented header; the digest agrees with an independent
 * implementation of the documented scheme and with saw_table_stamp. */
Test(table, integrity_header_layout_and_digest)
{
    const char *p = pathf("ub.h5");
    free(make_table(p, 0, -1, 0));
    size_t len;
    unsigned char *b = file_bytes(p, &len);
    cr_assert_eq(memcmp(b, "saw table\nschema 2\nsha256 ", 26), 0, "%.30s", b);
    for (int i = 26; i < 90; i++)
        cr_assert((b[i] >= '0' && b[i] <= '9') || (b[i] >= 'a' && b[i] <= 'f'), "byte %d", i);
    cr_assert_eq(b[90], '\n');
    for (int i = 91; i < SAW_TABLE_USERBLOCK; i++)
        cr_assert_eq(b[i], 0, "padding byte %d", i);
    cr_assert_eq(memcmp(b + SAW_TABLE_USERBLOCK, "\x89HDF\r\n\x1a\n", 8), 0);
    cr_assert_eq(restamp(p), 0);
    size_t len2;
    unsigned char *c = file_bytes(p, &len2);
    cr_assert(len2 == len && memcmp(b, c, len) == 0, "restamp changed a fresh table");
    memset(c, 0xa5, SAW_TABLE_USERBLOCK);
    saw_error e;
    cr_assert_eq(saw_table_stamp(c, len, &e), SAW_OK, "%s", e.msg);
    cr_assert_eq(memcmp(b, c, len), 0, "saw_table_stamp differs from the writer's header");
    cr_assert_eq(saw_table_stamp(c, 600, &e), SAW_E_INVAL);
    free(b);
    free(c);
}

/* One flipped bit anywhere -- every byte of the user block, every 37th byte after it -- is
 * refused, with one line naming the file, the file left as it was. */
Test(table, a_change_anywhere_is_refused_by_the_digest)
{
    const char *p = pathf("flip.h5");
    free(make_table(p, 0, -1, 0));
    size_t len;
    unsigned char *b = file_bytes(p, &len);
    long n = 0;
    for (size_t at = 0; at < len; at += at < SAW_TABLE_USERBLOCK ? 1 : 37, n++) {
        mutation m = {at, b[at], (unsigned char)(b[at] ^ (1u << (at % 8)))};
        cr_assert_eq(mutate_put(p, at, m.now), 0);
        char why[600];
        const char *bad = mutate_load(p, b, len, &m, why);
        cr_assert_null(bad, "bit %zu of byte %zu: %s", at % 8, at, bad);
        cr_assert_eq(mutate_put(p, at, m.was), 0);
    }
    cr_assert_gt(n, 1000);
    free(b);
}

/* The reported case: the top mantissa bit of one lift value (358.14 N -> 486.14 N in the
 * default table) -- a plausible number, and the table is not stale; refused. */
Test(table, flipped_bit_in_lift_refused_though_not_stale)
{
    const char *p = pathf("lift.h5");
    free(make_table(p, 0, -1, 0));
    hid_t f = H5Fopen(p, H5F_ACC_RDONLY, H5P_DEFAULT);
    hid_t d = H5Dopen2(f, "lift", H5P_DEFAULT);
    haddr_t off = H5Dget_offset(d);
    double v[240], w[240];
    cr_assert_geq(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v), 0);
    H5Dclose(d);
    H5Fclose(f);
    size_t len;
    unsigned char *b = file_bytes(p, &len);
    size_t at = (size_t)off + 17 * 8 + 6; /* little endian: byte 6 holds mantissa bits 48-51 */
    b[at] ^= 0x08;                        /* mantissa bit 51: x -> x + 2^(e-1) */
    put_bytes(p, b, len);
    f = H5Fopen(p, H5F_ACC_RDONLY, H5P_DEFAULT);
    d = H5Dopen2(f, "lift", H5P_DEFAULT);
    cr_assert_geq(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, w), 0);
    H5Dclose(d);
    H5Fclose(f);
    int ex;
    frexp(v[17], &ex);
    cr_assert_eq(fabs(w[17] - v[17]), ldexp(1.0, ex - 2), "lift[17] %.17g -> %.17g", v[17], w[17]);
    saw_error e;
    cr_assert_eq(load_err(p, HASH, &e), SAW_E_HDF5);
    cr_assert(strstr(e.msg, "lift.h5: content does not match its SHA-256 digest (corrupted or "
                            "altered after it was written); regenerate with saw-gen sweep"),
              "%s", e.msg);
    free(b);
}

/* A schema-1 table (no user block): refused before HDF5, with what to do. */
Test(table, table_without_integrity_header_refused)
{
    const char *p = pathf("new.h5"), *q = pathf("old.h5");
    free(make_table(p, 0, -1, 0));
    size_t len;
    unsigned char *b = file_bytes(p, &len);
    put_bytes(q, b + SAW_TABLE_USERBLOCK, len - SAW_TABLE_USERBLOCK);
    saw_error e;
    cr_assert_eq(load_err(q, NULL, &e), SAW_E_HDF5);
    cr_assert(strstr(e.msg, "old.h5: an HDF5 file without the saw integrity header (a table of "
                            "schema 1, or not written by saw-gen); regenerate with saw-gen sweep"),
              "%s", e.msg);
    free(b);
}

/* Rewrite bytes [at, at + n) of the file; restamp if asked. */
static void overwrite(const char *path, size_t at, const char *bytes, size_t n, int stamp)
{
    size_t len;
    unsigned char *b = file_bytes(path, &len);
    cr_assert_leq(at + n, len);
    memcpy(b + at, bytes, n);
    put_bytes(path, b, len);
    free(b);
    if (stamp)
        cr_assert_eq(restamp(path), 0);
}

static void header_expect(const char *name, size_t at, const char *bytes, int stamp,
                          const char *why)
{
    const char *p = pathf(name);
    free(make_table(p, 0, -1, 0));
    overwrite(p, at, bytes, strlen(bytes), stamp);
    saw_error e;
    cr_assert_eq(load_err(p, NULL, &e), SAW_E_HDF5);
    cr_assert(strstr(e.msg, name) && strstr(e.msg, why), "expected '%s' in: %s", why, e.msg);
}

/* The header is parsed strictly, even when its digest is valid. */
Test(table, integrity_header_parsed_strictly)
{
    header_expect("schema3.h5", 17, "3", 1,
                  "table schema 3 is not known (this build reads schema 2); regenerate with "
                  "saw-gen sweep");
    header_expect("pad.h5", 300, "x", 1,
                  "integrity header corrupt: byte 300 of the 512-byte user block must be zero");
    header_expect("upper.h5", 26, "ABCDEF", 0, "the digest must be 64 lowercase hex digits");
    header_expect("line2.h5", 10, "schemb", 1, "line 2 is not 'schema N'");
    header_expect("lead0.h5", 17,
                  "02\nsha256 0000000000000000000000000000000000000000000000000000000000000000\n",
                  1, "line 2 is not 'schema N'"); /* "schema 02": one schema, one spelling */
    header_expect("line3.h5", 19, "sha257", 0, "line 3 is not 'sha256' and the digest");
    header_expect("nl.h5", 90, " ", 1, "no newline after the digest");
}

/* Bytes appended to a table, digest made valid: the superblock still pins its length. */
Test(table, superblock_must_match_the_file)
{
    const char *p = pathf("longer.h5");
    free(make_table(p, 0, -1, 0));
    size_t len;
    unsigned char *b = file_bytes(p, &len);
    unsigned char *c = calloc(len + 16, 1);
    memcpy(c, b, len);
    put_bytes(p, c, len + 16);
    cr_assert_eq(restamp(p), 0);
    saw_error e;
    cr_assert_eq(load_err(p, NULL, &e), SAW_E_HDF5);
    char want[200];
    snprintf(want, sizeof want,
             "longer.h5: HDF5 superblock records base address 512 and end of file %zu, expected "
             "512 and the file's %zu bytes",
             len, len + 16);
    cr_assert(strstr(e.msg, want), "%s", e.msg);
    free(b);
    free(c);
}

/* ---- structural refusals behind a valid digest ---- */

static void external_link(hid_t f)
{
    H5Ldelete(f, "lift", H5P_DEFAULT);
    cr_assert_geq(H5Lcreate_external("elsewhere.h5", "/lift", f, "lift", H5P_DEFAULT, H5P_DEFAULT),
                  0);
}
static void soft_link(hid_t f)
{
    H5Ldelete(f, "lift", H5P_DEFAULT);
    cr_assert_geq(H5Lcreate_soft("/rolling_moment", f, "lift", H5P_DEFAULT, H5P_DEFAULT), 0);
}
Test(table, links_refused)
{
    edit_and_expect("elink.h5", external_link,
                    "'lift' is an external link: a saw table holds only hard links");
    edit_and_expect("slink.h5", soft_link, "'lift' is a soft link");
}

/* Replace 'lift' by a dataset of the same shape made with dcpl (values written unless
 * write is 0). */
static void replace_lift(hid_t f, hid_t dcpl, int write)
{
    H5Ldelete(f, "lift", H5P_DEFAULT);
    hsize_t dims[4] = {5, 2, 6, 4};
    hid_t s = H5Screate_simple(4, dims, NULL);
    hid_t d = H5Dcreate2(f, "lift", H5T_IEEE_F64LE, s, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    cr_assert_geq(d, 0);
    if (write) {
        double v[240];
        for (int i = 0; i < 240; i++)
            v[i] = i;
        cr_assert_geq(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v), 0);
    }
    H5Dclose(d);
    H5Sclose(s);
}
static char external_target[400];
static void external_storage(hid_t f)
{
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    cr_assert_geq(H5Pset_external(dcpl, external_target, 0, 240 * 8), 0);
    replace_lift(f, dcpl, 0);
    H5Pclose(dcpl);
}
static void never_written(hid_t f)
{
    replace_lift(f, H5P_DEFAULT, 0);
}
static void chunked_deflate(hid_t f)
{
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    hsize_t chunk[4] = {5, 2, 6, 4};
    H5Pset_chunk(dcpl, 4, chunk);
    H5Pset_deflate(dcpl, 6);
    replace_lift(f, dcpl, 1);
    H5Pclose(dcpl);
}
static void virtual_lift(hid_t f)
{
    hsize_t dims[4] = {5, 2, 6, 4};
    hid_t vs = H5Screate_simple(4, dims, NULL), ss = H5Screate_simple(4, dims, NULL);
    hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    cr_assert_geq(H5Pset_virtual(dcpl, vs, "elsewhere.h5", "/lift", ss), 0);
    replace_lift(f, dcpl, 0);
    H5Pclose(dcpl);
    H5Sclose(vs);
    H5Sclose(ss);
}

/* External raw storage on /dev/zero read as lift = 0 (and was accepted); on a FIFO the
 * read hung. Both are refused before any value is read. */
Test(table, external_storage_refused_without_reading_it)
{
    alarm(20); /* a read of the FIFO would hang: SIGALRM fails the test instead (Criterion's
                  per-test .timeout leaks in its runner under ASan with --jobs 2) */
    snprintf(external_target, sizeof external_target, "/dev/zero");
    edit_and_expect("zero.h5", external_storage,
                    "dataset 'lift' keeps its values in external files: a saw table holds its "
                    "values inside the file");
    snprintf(external_target, sizeof external_target, "%s/fifo", dir);
    cr_assert_eq(mkfifo(external_target, 0600), 0);
    edit_and_expect("fifo.h5", external_storage, "dataset 'lift' keeps its values in external");
}

Test(table, storage_saw_gen_does_not_write_refused)
{
    edit_and_expect("unwritten.h5", never_written,
                    "dataset 'lift': 0 bytes of values stored for 240 points of 8 bytes: never "
                    "written or cut short");
    edit_and_expect("chunked.h5", chunked_deflate,
                    "dataset 'lift': chunked layout with 1 filters; saw tables store datasets "
                    "contiguously, unfiltered");
    edit_and_expect("virtual.h5", virtual_lift, "dataset 'lift': virtual layout");
}

/* A small file declaring a huge grid (datasets never written read as zeros, "converged"):
 * refused before the values are allocated. */
static void long_speed_axis(hid_t f)
{
    H5Ldelete(f, "speed_m_s", H5P_DEFAULT);
    hsize_t n = 100000;
    double *v = malloc(n * sizeof *v);
    for (hsize_t i = 0; i < n; i++)
        v[i] = 20 + 0.001 * (double)i;
    hid_t s = H5Screate_simple(1, &n, NULL);
    hid_t d = H5Dcreate2(f, "speed_m_s", H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
    H5DSset_scale(d, "speed_m_s");
    H5Dclose(d);
    H5Sclose(s);
    free(v);
}
Test(table, grid_larger_than_its_file_refused_before_allocation)
{
    edit_and_expect("huge.h5", long_speed_axis,
                    "grid of 6000000 nodes needs 912000000 bytes of values, more than the file's");
}

/* ---- bounded attributes ---- */

static void put_str(hid_t obj, const char *name, const char *v)
{
    if (H5Aexists(obj, name) > 0)
        H5Adelete(obj, name);
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(obj, name, t, s, H5P_DEFAULT, H5P_DEFAULT);
    cr_assert_geq(a, 0, "%s", name);
    cr_assert_geq(H5Awrite(a, t, &v), 0);
    H5Aclose(a);
    H5Sclose(s);
    H5Tclose(t);
}
static void put_double(hid_t obj, const char *name, double v)
{
    if (H5Aexists(obj, name) > 0)
        H5Adelete(obj, name);
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(obj, name, H5T_IEEE_F64LE, s, H5P_DEFAULT, H5P_DEFAULT);
    cr_assert_geq(a, 0, "%s", name);
    cr_assert_geq(H5Awrite(a, H5T_NATIVE_DOUBLE, &v), 0);
    H5Aclose(a);
    H5Sclose(s);
}
static void many_attributes(hid_t f)
{
    char nm[32];
    hid_t s = H5Screate(H5S_SCALAR);
    for (int i = 0; i < 2000; i++) {
        snprintf(nm, sizeof nm, "extra_%05d", i);
        hid_t a = H5Acreate2(f, nm, H5T_STD_I8LE, s, H5P_DEFAULT, H5P_DEFAULT);
        cr_assert_geq(a, 0);
        H5Aclose(a);
    }
    H5Sclose(s);
}
static void big_fixed_string(hid_t f)
{
    size_t n = 40000; /* an object header message holds at most 64 KiB */
    char *v = malloc(n);
    memset(v, 'x', n);
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, n);
    hid_t s = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(f, "big", t, s, H5P_DEFAULT, H5P_DEFAULT);
    cr_assert_geq(a, 0);
    H5Awrite(a, t, v);
    H5Aclose(a);
    H5Sclose(s);
    H5Tclose(t);
    free(v);
}
static void string_of(hid_t f, const char *name, size_t n)
{
    char *v = malloc(n + 1);
    memset(v, 'v', n);
    v[n] = '\0';
    put_str(f, name, v);
    free(v);
}
static void long_version(hid_t f)
{
    string_of(f, "generator_version", 5000);
}
static void huge_string(hid_t f)
{
    string_of(f, "created_utc", 20000000);
}
static void long_config(hid_t f)
{
    string_of(f, "config_text", SAW_IO_TEXT_MAX + 1);
}
static void long_name(hid_t f)
{
    char nm[301];
    memset(nm, 'n', 300);
    nm[300] = '\0';
    put_double(f, nm, 1);
}
Test(table, attributes_bounded_before_they_are_read)
{
    edit_and_expect("many.h5", many_attributes,
                    "attributes, more than the 64 a saw table may have");
    edit_and_expect("big.h5", big_fixed_string,
                    "root group: attribute 'big': 40000 bytes of stored values, more than the "
                    "16384 a saw table attribute may hold");
    edit_and_expect("name.h5", long_name, "300-byte name");
    /* Variable-length strings: bounded from the header before HDF5 reads (allocates) them. */
    edit_and_expect("huge.h5", huge_string,
                    "root group: attribute 'created_utc': variable-length values of 20000000 "
                    "bytes, more than the 16384 a saw table attribute may hold");
    edit_and_expect("config.h5", long_config,
                    "attribute 'config_text': variable-length values of 16777217 bytes, more "
                    "than the 16777216");
    edit_and_expect("long.h5", long_version,
                    "root attribute 'generator_version': a string of 5000 bytes, more than the "
                    "4096 a saw table attribute may hold");
}

/* The length recorded beside a variable-length value: HDF5 1.10 allocates (and zeroes) what
 * it says -- 3.75 GiB for this one -- so it is checked against the heap object first. */
Test(table, recorded_string_length_checked_before_hdf5_reads_it)
{
    const char *p = pathf("vlen.h5");
    free(make_table(p, 0, -1, 0));
    size_t len;
    unsigned char *b = file_bytes(p, &len);
    const char key[] = "generator_version"; /* value "test": 4 bytes */
    unsigned char *at = NULL;
    for (size_t i = 0; !at && i + sizeof key <= len; i++)
        if (memcmp(b + i, key, sizeof key) == 0)
            at = b + i;
    cr_assert_not_null(at);
    /* version 1 message: name (18 -> 24 bytes), datatype (20 -> 24), dataspace (8), data */
    unsigned char *v = at + 24 + 24 + 8;
    cr_assert_eq(memcmp(v, "\x04\0\0\0", 4), 0, "no length 4 at the value");
    memcpy(v, "\0\0\0\xf0", 4); /* 0xf0000000 */
    put_bytes(p, b, len);
    cr_assert_eq(restamp(p), 0);
    saw_error e;
    cr_assert_eq(load_err(p, NULL, &e), SAW_E_HDF5);
    cr_assert(strstr(e.msg, "vlen.h5: root group: attribute 'generator_version': "
                            "variable-length values of 4026531840 bytes, more than the 16384"),
              "%s", e.msg);
    /* Shorter than its heap object: H5HG_read would write past the buffer. */
    memcpy(v, "\x02\0\0\0", 4);
    put_bytes(p, b, len);
    cr_assert_eq(restamp(p), 0);
    cr_assert_eq(load_err(p, NULL, &e), SAW_E_HDF5);
    cr_assert(strstr(e.msg, "attribute 'generator_version': a variable-length value records 2 "
                            "bytes but its heap object holds 4"),
              "%s", e.msg);
    free(b);
}

/* ---- values reported as what they are ---- */

static void schema_not_integer(hid_t f)
{
    put_double(f, "schema_version", 1.0000000001);
}
Test(table, non_integer_schema_version_reported_as_it_is)
{
    edit_and_expect("v1e.h5", schema_not_integer,
                    "root attribute 'schema_version' = 1.0000000001 is not an integer (this build "
                    "reads schema 2)");
}

/* Any other model than the two is refused: saw_table_aero_model always names one. */
static void unknown_model(hid_t f)
{
    put_str(f, "aero_model", "lifting-line");
}
static void numeric_model(hid_t f)
{
    put_double(f, "aero_model", 1);
}
Test(table, unknown_aero_model_refused)
{
    edit_and_expect("model.h5", unknown_model,
                    "root attribute 'aero_model' names no known model: a saw table's model is "
                    "strip or vlm");
    edit_and_expect("model1.h5", numeric_model,
                    "root attribute 'aero_model' is a number: a saw table's model is strip or vlm");
}

static void ixx_zero(hid_t f)
{
    put_double(f, "Ixx_kgm2", 0);
}
static void no_mass(hid_t f)
{
    H5Adelete(f, "mass_kg");
}
static void tiny_speed(hid_t f)
{
    hid_t d = H5Dopen2(f, "speed_m_s", H5P_DEFAULT);
    double v[4] = {1e-200, 30, 40, 50};
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
    H5Dclose(d);
}
#define IXX_WHY                                                                                    \
    "aircraft constant Ixx_kgm2 = 0 is present but non-physical: the roll inertia must be a "      \
    "finite number > 0 [kg m^2]"
#define SPEED_WHY                                                                                  \
    "axis 'speed_m_s'[0] = 1e-200 m/s: the Cl columns divide by 1/2 rho V^2 S b = 0 N m, "         \
    "which must lie in [1e-100, 1e100]"

/* The loader's physical checks are the writer's (saw_table_check_grid, _nodes): what one
 * refuses the other refuses, with the same reason. */
Test(table, writer_and_loader_refuse_the_same)
{
    edit_and_expect("ixx.h5", ixx_zero, IXX_WHY);
    edit_and_expect("mass.h5", no_mass, "root attribute 'mass_kg' missing");
    edit_and_expect("slow.h5", tiny_speed, SPEED_WHY);

    const char *p = pathf("refused.h5");
    saw_sweep_grid g = grid();
    size_t nn = 5 * 2 * 6 * 4;
    double *data = calloc(nn * SAW_TABLE_NOUT, sizeof *data);
    int32_t *st = calloc(nn, sizeof *st);
    saw_sweep_attrs a;
    attrs_default(&a, HASH);
    saw_error e;
    a.Ixx_kgm2 = 0;
    cr_assert_eq(saw_sweep_write(p, &g, data, st, st, &a, NULL, &e), SAW_E_INVAL);
    cr_assert(strstr(e.msg, "refused.h5: " IXX_WHY), "%s", e.msg);
    attrs_default(&a, HASH);
    const double slow[4] = {1e-200, 30, 40, 50};
    g.v[3] = slow;
    cr_assert_eq(saw_sweep_write(p, &g, data, st, st, &a, NULL, &e), SAW_E_INVAL);
    cr_assert(strstr(e.msg, "refused.h5: " SPEED_WHY), "%s", e.msg);
    g = grid();
    data[17 * SAW_TABLE_NOUT + SAW_T_CL_P] = NAN;
    cr_assert_eq(saw_sweep_write(p, &g, data, st, st, &a, NULL, &e), SAW_E_INVAL);
    cr_assert(strstr(e.msg, "refused.h5: dataset 'Cl_p' at tef -10, lef -4, alpha 3 deg, V 30 "
                            "m/s: nan but status says converged"),
              "%s", e.msg);
    data[17 * SAW_TABLE_NOUT + SAW_T_CL_P] = 0;
    st[3] = 7;
    cr_assert_eq(saw_sweep_write(p, &g, data, st, st, &a, NULL, &e), SAW_E_INVAL);
    cr_assert(strstr(e.msg, "7 is not a status code"), "%s", e.msg);
    cr_assert_neq(access(p, F_OK), 0, "a refused table was written");
    free(data);
    free(st);
}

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

/* Run cmdline with its stdout and stderr in dir/out.txt and dir/err.txt. */
static int sh_logged(const char *cmdline)
{
    return sh("%s >%s/out.txt 2>%s/err.txt", cmdline, dir, dir);
}

/* Every command of both programs refuses an unknown option or a missing value with the
 * same single line (getopt's own message is off), exit 2. */
Test(table, every_command_refuses_a_bad_option_on_one_line)
{
    static const char *const cmds[] = {
        "saw-sim info",    "saw-sim lookup", "saw-sim run",     "saw-sim mc",    "saw-sim validate",
        "saw-sim tune",    "saw-gen modes",  "saw-gen section", "saw-gen solve", "saw-gen speeds",
        "saw-gen flutter", "saw-gen curves", "saw-gen sweep"};
    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
        char out[1024], want[256];
        cr_expect_eq(run_capture(out, sizeof out, "%s/%s --bogus 2>&1 </dev/null", bin(), cmds[i]),
                     2, "%s: %s", cmds[i], out);
        snprintf(want, sizeof want, "%s: unknown option '--bogus' (see %s --help)\n", cmds[i],
                 cmds[i]);
        cr_expect_str_eq(out, want);
    }
    char out[1024];
    cr_expect_eq(run_capture(out, sizeof out, "%s/saw-sim info --config 2>&1", bin()), 2);
    cr_expect_str_eq(out, "saw-sim info: --config: needs a value (see saw-sim info --help)\n");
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
    snprintf(
        cmd, sizeof cmd,
        "printf 'tef_deg,lef_deg,alpha_deg,speed_m_s\\n1,2,3,25\\n# comment\\n\\n12,0,0,30\\n' "
        "| %s/saw-sim lookup %s",
        bin(), p);
    cr_assert_eq(sh_logged(cmd), 0, "%s", read_text("err.txt"));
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
    cr_assert_eq(sh_logged(cmd), 2);
    cr_assert(strstr(read_text("err.txt"), "<stdin>:2: expected 4 numbers"), "%s",
              read_text("err.txt"));
    snprintf(cmd, sizeof cmd, "printf '12,2,3,25\\n' | %s/saw-sim lookup --refuse %s", bin(), p);
    cr_assert_eq(sh_logged(cmd), 1);
    cr_assert(strstr(read_text("err.txt"), "<stdin>:1: point (12, 2, 3, 25) is outside the grid"),
              "%s", read_text("err.txt"));
    snprintf(cmd, sizeof cmd, "%s/saw-sim lookup %s/nope.h5 </dev/null", bin(), dir);
    cr_assert_eq(sh_logged(cmd), 2);
}

Test(table, info_program_describes_the_table)
{
    const char *p = pathf("info.h5");
    free(make_table(p, 0, 17, SAW_AERO_NOT_CONVERGED));
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "%s/saw-sim info %s", bin(), p);
    cr_assert_eq(sh_logged(cmd), 0, "%s", read_text("err.txt"));
    char *out = read_text("out.txt");
    cr_assert(strstr(out, "alpha_deg     6 points  -4 .. 10 deg  non-uniform"), "%s", out);
    cr_assert(strstr(out, "status: 239 converged, 1 not converged, 0 diverged, 0 stalled"), "%s",
              out);
    cr_assert(strstr(out, "Cl_p             [1/rad]"), "%s", out);
    cr_assert(strstr(out, "config_sha256      " HASH), "%s", out);
    cr_assert(strstr(out,
                     "\n  solver_panels      160\n  aero_model         strip\n"
                     "  vlm_strips         0\n  vlm_chord_panels   0\n  warm_start         1\n"),
              "%s", out);
    snprintf(cmd, sizeof cmd, "%s/saw-sim info --json %s", bin(), p);
    cr_assert_eq(sh_logged(cmd), 0);
    out = read_text("out.txt");
    cr_assert(strstr(out, "\"aero_model\": \"strip\", \"axes\""), "%s", out);
    cr_assert(strstr(out, "\"aero_model\": \"strip\", \"b_m\""), "%s", out);
    cr_assert(strstr(out, "\"status\": {\"converged\": 239, \"not_converged\": 1"), "%s", out);
    cr_assert(strstr(out, "\"name\": \"L_p\", \"units\": \"1/s\""), "%s", out);
    snprintf(cmd, sizeof cmd, "%s/saw-sim info --help", bin());
    cr_assert_eq(sh_logged(cmd), 0);
    snprintf(cmd, sizeof cmd, "%s/saw-sim info", bin());
    cr_assert_eq(sh_logged(cmd), 2);
}

/* A table written before the model could be chosen has none of the three attributes: it
 * loads, and it is a strip table, for the library and for saw-sim info. */
static void drop_aero_model(hid_t f)
{
    cr_assert_geq(H5Adelete(f, "aero_model"), 0);
    cr_assert_geq(H5Adelete(f, "vlm_strips"), 0);
    cr_assert_geq(H5Adelete(f, "vlm_chord_panels"), 0);
}
Test(table, table_without_the_model_is_strip)
{
    const char *p = pathf("old.h5");
    free(make_table(p, 0, -1, 0));
    hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
    cr_assert_geq(f, 0);
    drop_aero_model(f);
    cr_assert_geq(H5Fclose(f), 0);
    cr_assert_eq(restamp(p), 0);
    saw_table *t = load_ok(p, HASH);
    cr_assert_null(saw_table_attr(t, "aero_model"));
    cr_assert(isnan(saw_table_attr_num(t, "vlm_strips")));
    cr_assert_str_eq(saw_table_aero_model(t), "strip");
    cr_assert_eq(saw_table_attr_count(t), SAW_TABLE_NATTR - 3);
    saw_table_free(t);
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "%s/saw-sim info %s", bin(), p);
    cr_assert_eq(sh_logged(cmd), 0, "%s", read_text("err.txt"));
    char *out = read_text("out.txt");
    cr_assert(strstr(out, "\n  aero_model         strip (not recorded: the table predates the "
                          "choice)\n  warm_start "),
              "%s", out);
    cr_assert_null(strstr(out, "vlm_strips"), "%s", out);
    snprintf(cmd, sizeof cmd, "%s/saw-sim info --json %s", bin(), p);
    cr_assert_eq(sh_logged(cmd), 0, "%s", read_text("err.txt"));
    out = read_text("out.txt");
    cr_assert(strstr(out, "\"nodes\": 240, \"aero_model\": \"strip\", \"axes\""), "%s", out);
    cr_assert_null(strstr(out, "\"vlm_strips\""), "%s", out);
}

/* ---- the programs on bad tables ---- */

/* Attributes reach the terminal escaped: an ANSI sequence, a title change, a C1 control
 * (CSI as UTF-8) become \xNN text; printable UTF-8 stays as it is. */
static void hostile_text(hid_t f)
{
    put_str(f, "generator_version",
            "\x1b[2J\x1b]0;pwned\x07 \xc2\x9b"
            "31m caf\xc3\xa9 \xff");
    put_str(f, "grid_tef_deg", "-10:5:10\r\x1b[1A");
}
Test(table, info_escapes_control_characters)
{
    const char *p = pathf("ansi.h5");
    free(make_table(p, 0, -1, 0));
    hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
    hostile_text(f);
    H5Fclose(f);
    cr_assert_eq(restamp(p), 0);
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "%s/saw-sim info %s", bin(), p);
    cr_assert_eq(sh_logged(cmd), 0, "%s", read_text("err.txt"));
    char *out = read_text("out.txt");
    cr_assert_null(strchr(out, '\x1b'), "raw ESC printed");
    cr_assert_null(strchr(out, '\x07'), "raw BEL printed");
    cr_assert_null(strchr(out, '\r'), "raw CR printed");
    cr_assert_null(strstr(out, "\xc2\x9b"), "raw C1 CSI printed");
    cr_assert(strstr(out, "generator_version  \\x1b[2J\\x1b]0;pwned\\x07 \\xc2\\x9b31m caf\xc3\xa9 "
                          "\\xff\n"),
              "%s", out);
    cr_assert(strstr(out, "-10:5:10\\x0d\\x1b[1A\n"), "%s", out);
    snprintf(cmd, sizeof cmd, "%s/saw-sim info --json %s", bin(), p);
    cr_assert_eq(sh_logged(cmd), 0, "%s", read_text("err.txt"));
    out = read_text("out.txt");
    cr_assert_null(strchr(out, '\x1b'), "raw ESC in JSON");
    cr_assert(strstr(out, "\"generator_version\": \"\\u001b[2J\\u001b]0;pwned\\u0007"), "%s", out);
}

/* Edits that make a table bad, and the reason each program must give. */
static void flip_data_byte(const char *p)
{
    size_t len;
    unsigned char *b = file_bytes(p, &len);
    b[len / 2] ^= 0x10;
    put_bytes(p, b, len);
    free(b);
}
static void strip_header(const char *p)
{
    size_t len;
    unsigned char *b = file_bytes(p, &len);
    put_bytes(p, b + SAW_TABLE_USERBLOCK, len - SAW_TABLE_USERBLOCK);
    free(b);
}
static void hdf5_edit(const char *p, void (*edit)(hid_t))
{
    hid_t f = H5Fopen(p, H5F_ACC_RDWR, H5P_DEFAULT);
    cr_assert_geq(f, 0);
    edit(f);
    cr_assert_geq(H5Fclose(f), 0);
    cr_assert_eq(restamp(p), 0);
}

Test(table, programs_refuse_bad_tables_in_one_line)
{
    static const struct {
        const char *name;
        void (*raw)(const char *);
        void (*edit)(hid_t);
        const char *why;
    } cases[] = {
        {"digest.h5", flip_data_byte, NULL, "content does not match its SHA-256 digest"},
        {"schema1.h5", strip_header, NULL, "an HDF5 file without the saw integrity header"},
        {"elink.h5", NULL, external_link, "'lift' is an external link"},
        {"zero.h5", NULL, external_storage, "dataset 'lift' keeps its values in external files"},
        {"unwritten.h5", NULL, never_written, "dataset 'lift': 0 bytes of values stored"},
        {"many.h5", NULL, many_attributes, "attributes, more than the 64 a saw table may have"},
        {"v1e.h5", NULL, schema_not_integer, "'schema_version' = 1.0000000001 is not an integer"},
        {"ixx.h5", NULL, ixx_zero, IXX_WHY},
        {"slow.h5", NULL, tiny_speed, SPEED_WHY},
    };
    snprintf(external_target, sizeof external_target, "/dev/zero");
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *p = pathf(cases[i].name);
        free(make_table(p, 0, -1, 0));
        if (cases[i].raw)
            cases[i].raw(p);
        else
            hdf5_edit(p, cases[i].edit);
        size_t len;
        unsigned char *before = file_bytes(p, &len);
        for (int k = 0; k < 2; k++) {
            const char *prog = k ? "lookup" : "info";
            char cmd[1024], head[600];
            snprintf(cmd, sizeof cmd, "echo 0,0,2,40 | %s/saw-sim %s %s", bin(), prog, p);
            cr_assert_eq(sh_logged(cmd), 2, "%s %s", prog, cases[i].name);
            const char *err = read_text("err.txt");
            snprintf(head, sizeof head, "saw-sim %s: %s: ", prog, p);
            const char *nl = strchr(err, '\n');
            cr_assert(strncmp(err, head, strlen(head)) == 0 && nl && nl[1] == '\0',
                      "%s %s: want one line starting '%s', got '%s'", prog, cases[i].name, head,
                      err);
            cr_assert(strstr(err, cases[i].why), "%s %s: want '%s' in '%s'", prog, cases[i].name,
                      cases[i].why, err);
        }
        mutation none = {0, before[0], before[0]};
        cr_assert(mutate_same(p, before, len, &none), "%s changed", cases[i].name);
        free(before);
    }
}

/* ---- third-party readers ---- */

/* A real table: the user block is invisible to h5dump and h5py, and the digest is the one
 * docs/tables.md says how to verify. */
Test(table, h5dump_and_h5py_read_a_table_and_its_digest)
{
    const char *p = pathf("real.h5");
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "%s/saw-gen sweep --config tests/fuzz/tiny.ini -o %s --quiet", bin(),
             p);
    cr_assert_eq(sh_logged(cmd), 0, "%s", read_text("err.txt"));
    snprintf(cmd, sizeof cmd, "h5dump -H %s", p);
    cr_assert_eq(sh_logged(cmd), 0, "h5dump: %s", read_text("err.txt"));
    char *out = read_text("out.txt");
    cr_assert(strstr(out, "DATASET \"lift\"") && strstr(out, "ATTRIBUTE \"config_sha256\""), "%s",
              out);
    snprintf(cmd, sizeof cmd, "h5dump -d /speed_m_s %s", p);
    cr_assert_eq(sh_logged(cmd), 0, "h5dump: %s", read_text("err.txt"));
    cr_assert(strstr(read_text("out.txt"), "DATASPACE  SIMPLE { ( 3 ) / ( 3 ) }"), "%s",
              read_text("out.txt"));
    snprintf(cmd, sizeof cmd,
             "/usr/bin/python3 -c '\n"
             "import hashlib, sys, h5py\n"
             "b = open(sys.argv[1], \"rb\").read()\n"
             "assert b[:26] == b\"saw table\\nschema 2\\nsha256 \", b[:26]\n"
             "assert hashlib.sha256(b[:26] + b[90:]).hexdigest() == b[26:90].decode()\n"
             "with h5py.File(sys.argv[1], \"r\") as f:\n"
             "    assert f.userblock_size == 512\n"
             "    assert f.attrs[\"schema_version\"] == 2\n"
             "    assert isinstance(f.attrs[\"config_sha256\"], str)\n"
             "    assert f[\"lift\"].shape == (3, 2, 3, 3)\n"
             "    assert [d.label for d in f[\"lift\"].dims] == [\"tef_deg\", \"lef_deg\", "
             "\"alpha_deg\", \"speed_m_s\"]\n"
             "    print(\"ok\", f[\"lift\"][0, 0, 0, 0] > 0)\n"
             "' %s",
             p);
    cr_assert_eq(sh_logged(cmd), 0, "python3/h5py: %s", read_text("err.txt"));
    cr_assert(strstr(read_text("out.txt"), "ok"), "%s", read_text("out.txt"));
}

/* ---- a short mutation test of a real table (`make mutate` runs 10 000 under ASan) ---- */
Test(table, mutated_real_table_always_refused)
{
    const char *p = pathf("tiny.h5"), *m = pathf("mutated.h5"), *errf = pathf("mut-err.txt");
    char cmd[1024], saw_sim[600];
    snprintf(cmd, sizeof cmd, "%s/saw-gen sweep --config tests/fuzz/tiny.ini -o %s --quiet", bin(),
             p);
    cr_assert_eq(sh_logged(cmd), 0, "%s", read_text("err.txt"));
    snprintf(saw_sim, sizeof saw_sim, "%s/saw-sim", bin());
    size_t len;
    unsigned char *orig = file_bytes(p, &len);
    put_bytes(m, orig, len);
    uint64_t state = 1;
    long programs = 0;
    for (int i = 0; i < 200; i++) {
        mutation mu = mutate_pick(orig, len, &state);
        cr_assert_eq(mutate_put(m, mu.at, mu.now), 0);
        char why[600];
        const char *bad = mutate_load(m, orig, len, &mu, why);
        if (!bad && i % 20 == 0) {
            bad = mutate_program(saw_sim, programs++ % 2 ? "lookup" : "info", m, orig, len, &mu,
                                 errf, 5.0, why);
        }
        cr_assert_null(bad, "mutation %d: byte %zu 0x%02x -> 0x%02x: %s", i, mu.at, mu.was, mu.now,
                       bad);
        cr_assert_eq(mutate_put(m, mu.at, mu.was), 0);
    }
    cr_assert_eq(programs, 10);
    free(orig);
}

/* The reported crash: one metadata byte of the default table (b[5425] = 0xea) made libhdf5
 * 1.10 segfault inside `saw-sim info`; now the digest refuses it before HDF5 parses it. */
Test(table, reported_metadata_byte_of_the_default_table_refused)
{
    const char *def = getenv("SAW_DEFAULT_TABLE");
    cr_assert(def && *def, "SAW_DEFAULT_TABLE must name tables/default.h5 (make tables)");
    size_t len;
    unsigned char *b = file_bytes(def, &len);
    cr_assert_gt(len, 5425u);
    cr_assert_neq(b[5425], 0xea);
    b[5425] = 0xea;
    const char *p = pathf("default-5425.h5");
    put_bytes(p, b, len);
    free(b);
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "%s/saw-sim info %s", bin(), p);
    cr_assert_eq(sh_logged(cmd), 2);
    char want[600];
    snprintf(want, sizeof want,
             "saw-sim info: %s: content does not match its SHA-256 digest (corrupted or altered "
             "after it was written); regenerate with saw-gen sweep\n",
             p);
    cr_assert_str_eq(read_text("err.txt"), want);
}

/* Inputs on which libhdf5 itself crashed, leaked or over-read (tests/fuzz/README.md), in
 * schema 2 with a valid digest where they could be carried over: refused by saw's own
 * checks before HDF5 reaches the broken part. */
Test(table, earlier_libhdf5_failures_refused_first)
{
    static const struct {
        const char *path, *why;
    } cases[] = {
        {"tests/fuzz/hdf5-crashes/heap-overflow-H5O__msg_iterate_real-via-H5DSis_attached.h5",
         "an HDF5 file without the saw integrity header"},
        {"tests/fuzz/corpus/table/regress-hdf5-heap-overflow-H5O-msg-iterate-via-H5DSis_attached",
         "dataset 'Cl_dlef': attribute 'description': malformed attribute message"},
        {"tests/fuzz/corpus/table/regress-hdf5-internal-leak-corrupt-header",
         "root group: object header runs past the end of the file"},
        {"tests/fuzz/corpus/table/regress-corrupt-attr-precision-H5T-bit-copy",
         "root attribute 'threads': a 4-byte integer type HDF5 cannot convert safely"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        saw_error e;
        cr_assert_eq(load_err(cases[i].path, NULL, &e), SAW_E_HDF5, "%s", cases[i].path);
        cr_assert(strstr(e.msg, cases[i].path) && strstr(e.msg, cases[i].why),
                  "expected '%s' in: %s", cases[i].why, e.msg);
    }
}
