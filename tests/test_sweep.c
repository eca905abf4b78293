/* test_sweep.c -- the table generator (generator/sweep.c, saw-gen sweep): values at grid
 * points against direct solves, thread-count independence, the file's schema, recorded
 * non-convergence, interruption (flag and a real SIGINT to the program), bad grids. */
#include <criterion/criterion.h>
#include <dirent.h>
#include <hdf5.h>
#include <hdf5_hl.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "saw/aero.h"
#include "saw/config.h"
#include "saw/sweep.h"
#include "saw/flutter.h"
#include "saw/table.h"
#include "common.h"

static char dir[256];

static void setup(void)
{
    scratch_make(dir, sizeof dir, "test_sweep");
}

static void teardown(void)
{
    scratch_remove(dir);
}

/* The default wing with its [grid] replaced by `grid`, and the text `from` (if not NULL)
 * replaced by `to`. */
static char *config_text(const char *grid, const char *from, const char *to)
{
    char *base = slurp_text("tables/default.ini");
    char *g = strstr(base, "\n[grid]");
    cr_assert_not_null(g);
    *g = '\0';
    const char *cut = from ? strstr(base, from) : NULL;
    if (from)
        cr_assert_not_null(cut, "'%s' not in tables/default.ini", from);
    size_t n = strlen(base) + strlen(grid) + (to ? strlen(to) : 0) + 64;
    char *out = malloc(n);
    if (cut)
        snprintf(out, n, "%.*s%s%s\n[grid]\n%s\n", (int)(cut - base), base, to, cut + strlen(from),
                 grid);
    else
        snprintf(out, n, "%s\n[grid]\n%s\n", base, grid);
    free(base);
    return out;
}

static const char *SMALL = "tef_deg = -6:6:6\nlef_deg = -4, 4\nalpha_deg = 0, 3, 6\n"
                           "speed_m_s = 20:20:80\n";

static void load_wing(saw_wing *w, const char *grid, const char *from, const char *to)
{
    char *text = config_text(grid, from, to);
    saw_error e;
    int rc = saw_config_parse(w, text, "small.ini", &e);
    free(text);
    cr_assert_eq(rc, SAW_OK, "config: %s", e.msg);
}

static void run(const saw_wing *w, int threads, int warm, int shared, saw_sweep_result *res)
{
    saw_sweep_options o;
    saw_sweep_options_default(&o);
    o.threads = threads;
    o.warm_start = warm;
    o.shared_prepare = shared;
    saw_error e;
    int rc = saw_sweep_run(w, &o, res, &e);
    cr_assert_eq(rc, SAW_OK, "sweep: %s", e.msg);
}

/* Compare one node record against a direct solve, bit for bit. */
static void expect_node(const saw_wing *w, const saw_sweep_result *r, long node,
                        const saw_aero_result *direct, double V)
{
    double rec[SAW_TABLE_NOUT];
    saw_sweep_record(direct, V, w->rho_kg_m3, w->S_m2, w->b_m, w->Ixx_kgm2, rec);
    cr_assert_eq(r->status[node], direct->status, "node %ld status", node);
    cr_assert_eq(r->iterations[node], direct->iterations, "node %ld iterations", node);
    for (int k = 0; k < SAW_TABLE_NOUT; k++) {
        double a = r->data[node * SAW_TABLE_NOUT + k];
        cr_assert(a == rec[k] || (isnan(a) && isnan(rec[k])), "node %ld %s: %.17g vs %.17g", node,
                  saw_table_columns()[k].name, a, rec[k]);
    }
}

TestSuite(sweep, .init = setup, .fini = teardown, .timeout = 120);

/* Without warm starts every node is exactly a cold direct solve (what saw-gen solve does);
 * with them, exactly the direct solve warm-started along the same speed line, and equal to
 * the cold solve to the solver's tolerance. */
Test(sweep, grid_values_equal_direct_solves)
{
    saw_wing w;
    load_wing(&w, SMALL, NULL, NULL);
    saw_sweep_result cold, warm;
    run(&w, 2, 0, 0, &cold);
    run(&w, 2, 1, 0, &warm);
    cr_assert_eq(cold.n_points, 3 * 2 * 3 * 4);
    cr_assert_eq(cold.count[SAW_AERO_CONVERGED], cold.n_points);

    saw_aero_model *m;
    saw_aero_solver *s;
    saw_error e;
    cr_assert_eq(saw_aero_model_create(&m, &w, &e), SAW_OK, "%s", e.msg);
    cr_assert_eq(saw_aero_solver_create(&s, m, &e), SAW_OK, "%s", e.msg);
    int nd = saw_aero_model_ndof(m);
    double *prev = malloc((size_t)nd * sizeof *prev);
    long node = 0;
    double worst = 0;
    for (int it = 0; it < w.tef_deg.n; it++)
        for (int il = 0; il < w.lef_deg.n; il++)
            for (int ia = 0; ia < w.alpha_deg.n; ia++) {
                int have = 0;
                for (int iv = 0; iv < w.speed_m_s.n; iv++, node++) {
                    saw_aero_point pt = {w.tef_deg.v[it],
                                         w.lef_deg.v[il],
                                         w.alpha_deg.v[ia],
                                         w.speed_m_s.v[iv],
                                         0,
                                         0};
                    saw_aero_result rc_, rw;
                    cr_assert_eq(saw_aero_solve(s, &pt, NULL, &rc_, &e), SAW_OK, "%s", e.msg);
                    expect_node(&w, &cold, node, &rc_, pt.speed_m_s);
                    cr_assert_eq(saw_aero_solve(s, &pt, have ? prev : NULL, &rw, &e), SAW_OK);
                    memcpy(prev, saw_aero_solver_state(s), (size_t)nd * sizeof *prev);
                    have = rw.status == SAW_AERO_CONVERGED || rw.status == SAW_AERO_STALLED;
                    expect_node(&w, &warm, node, &rw, pt.speed_m_s);
                    for (int k = 0; k < SAW_TABLE_NOUT; k++) {
                        double a = cold.data[node * SAW_TABLE_NOUT + k],
                               b = warm.data[node * SAW_TABLE_NOUT + k];
                        double d = fabs(a - b) / (fabs(a) + 1e-6);
                        if (d > worst)
                            worst = d;
                    }
                }
            }
    /* Newton converged to tol 1e-10 from two starts: the answers agree to about that. */
    cr_assert_lt(worst, 1e-7, "warm vs cold relative difference %g", worst);
    free(prev);
    saw_aero_solver_free(s);
    saw_aero_model_free(m);
    saw_sweep_result_free(&cold);
    saw_sweep_result_free(&warm);
    saw_config_free(&w);
}

/* 1 thread, 2 threads, 3 threads, shared or per-pair section factoring: the same bits. */
Test(sweep, values_identical_for_any_thread_count)
{
    saw_wing w;
    load_wing(&w, SMALL, NULL, NULL);
    saw_sweep_result r1, r2, r3, rs;
    run(&w, 1, 1, 0, &r1);
    run(&w, 2, 1, 0, &r2);
    run(&w, 3, 1, 0, &r3);
    run(&w, 2, 1, 1, &rs);
    size_t nb = (size_t)r1.n_points * SAW_TABLE_NOUT * sizeof(double);
    size_t ni = (size_t)r1.n_points * sizeof(int32_t);
    saw_sweep_result *o[3] = {&r2, &r3, &rs};
    for (int k = 0; k < 3; k++) {
        cr_assert_eq(memcmp(r1.data, o[k]->data, nb), 0, "data differs (%d)", k);
        cr_assert_eq(memcmp(r1.status, o[k]->status, ni), 0);
        cr_assert_eq(memcmp(r1.iterations, o[k]->iterations, ni), 0);
    }
    cr_assert_eq(r1.threads, 1);
    cr_assert_eq(r2.threads, 2);
    saw_sweep_result_free(&r1);
    saw_sweep_result_free(&r2);
    saw_sweep_result_free(&r3);
    saw_sweep_result_free(&rs);
    saw_config_free(&w);
}

/* With the vortex-lattice loads too: each point's base state is solved from rest in the
 * thread that meets it first, so the tables are the same bits for any thread count. */
Test(sweep, vlm_values_identical_for_any_thread_count)
{
    saw_wing w;
    load_wing(&w, SMALL, NULL, NULL);
    w.aero_model = SAW_AERO_MODEL_VLM;
    saw_sweep_result r1, r2, r3;
    run(&w, 1, 1, 1, &r1);
    run(&w, 2, 1, 1, &r2);
    run(&w, 3, 1, 0, &r3);
    size_t nb = (size_t)r1.n_points * SAW_TABLE_NOUT * sizeof(double);
    size_t ni = (size_t)r1.n_points * sizeof(int32_t);
    cr_assert_eq(r1.count[SAW_AERO_CONVERGED], r1.n_points);
    cr_assert_eq(memcmp(r1.data, r2.data, nb), 0, "vlm data differs with 2 threads");
    cr_assert_eq(memcmp(r1.data, r3.data, nb), 0, "vlm data differs with 3 threads");
    cr_assert_eq(memcmp(r1.iterations, r3.iterations, ni), 0);
    saw_sweep_result_free(&r1);
    saw_sweep_result_free(&r2);
    saw_sweep_result_free(&r3);
    saw_config_free(&w);
}

/* Every dataset, dimension scale, unit and attribute; the loader accepts it with the config's
 * hash and returns the sweep's values at the nodes. */
Test(sweep, file_schema_and_round_trip)
{
    saw_wing w;
    load_wing(&w, SMALL, NULL, NULL);
    saw_sweep_result r;
    run(&w, 2, 1, 0, &r);
    char path[300];
    snprintf(path, sizeof path, "%s/small.h5", dir);
    saw_error e;
    cr_assert_eq(saw_sweep_write_result(path, &w, &r, NULL, &e), SAW_OK, "%s", e.msg);

    hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    cr_assert_geq(f, 0);
    hid_t ax[4];
    const char *units[4] = {"deg", "deg", "deg", "m/s"};
    for (int a = 0; a < 4; a++) {
        ax[a] = H5Dopen2(f, saw_table_axis_names[a], H5P_DEFAULT);
        cr_assert_geq(ax[a], 0, "%s", saw_table_axis_names[a]);
        cr_assert_gt(H5DSis_scale(ax[a]), 0);
        char buf[64];
        cr_assert_gt(H5DSget_scale_name(ax[a], buf, sizeof buf), 0);
        cr_assert_str_eq(buf, saw_table_axis_names[a]);
        hid_t at = H5Aopen(ax[a], "units", H5P_DEFAULT);
        hid_t mt = H5Tcopy(H5T_C_S1);
        H5Tset_size(mt, H5T_VARIABLE);
        H5Tset_cset(mt, H5T_CSET_UTF8);
        char *u = NULL;
        cr_assert_geq(H5Aread(at, mt, &u), 0);
        cr_assert_str_eq(u, units[a]);
        H5free_memory(u);
        H5Tclose(mt);
        H5Aclose(at);
    }
    for (int k = 0; k < SAW_TABLE_NOUT + 2; k++) {
        const char *nm = k < SAW_TABLE_NOUT ? saw_table_columns()[k].name
                                            : (k == SAW_TABLE_NOUT ? "status" : "iterations");
        hid_t d = H5Dopen2(f, nm, H5P_DEFAULT);
        cr_assert_geq(d, 0, "%s", nm);
        hid_t sp = H5Dget_space(d);
        hsize_t dims[4];
        cr_assert_eq(H5Sget_simple_extent_ndims(sp), 4);
        H5Sget_simple_extent_dims(sp, dims, NULL);
        cr_assert(dims[0] == 3 && dims[1] == 2 && dims[2] == 3 && dims[3] == 4, "%s", nm);
        H5Sclose(sp);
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

    char hash[65];
    cr_assert_eq(saw_config_hash(&w, hash, &e), SAW_OK);
    saw_table_load_options lo = {hash};
    saw_table *t = NULL;
    cr_assert_eq(saw_table_load(&t, path, &lo, &e), SAW_OK, "%s", e.msg);
    cr_assert_eq(
        memcmp(saw_table_data(t), r.data, (size_t)r.n_points * SAW_TABLE_NOUT * sizeof(double)), 0);
    cr_assert_str_eq(saw_table_attr(t, "config_text"), w.text);
    cr_assert_str_eq(saw_table_attr(t, "grid_alpha_deg"), w.alpha_deg.spec);
    cr_assert_eq(saw_table_attr_num(t, "Ixx_kgm2"), w.Ixx_kgm2);
    cr_assert_eq(saw_table_attr_num(t, "threads"), 2);
    cr_assert_eq(saw_table_attr_num(t, "solver_tol"), w.tol);
    cr_assert_str_eq(saw_table_attr(t, "aero_model"), "strip");
    cr_assert_eq(saw_table_attr_num(t, "vlm_strips"), 0, "no lattice with strip");
    cr_assert_eq(saw_table_attr_num(t, "vlm_chord_panels"), 0);
    saw_table_free(t);
    saw_sweep_result_free(&r);
    saw_config_free(&w);
}

/* A vlm wing's table records the model and the lattice's size, and its hash is not the strip
 * wing's: a strip table is stale for the vlm config and the other way round. One point. */
Test(sweep, aero_model_recorded_and_in_the_staleness_check)
{
    static const char *POINT = "tef_deg = 0\nlef_deg = 0\nalpha_deg = 3\nspeed_m_s = 40\n";
    char grid[256];
    snprintf(grid, sizeof grid,
             "%s[aerodynamics]\nmodel = vlm\nstrips_per_section = 5\nchord_panels = 7\n", POINT);
    saw_wing w, ws;
    load_wing(&w, grid, NULL, NULL);
    load_wing(&ws, POINT, NULL, NULL);
    cr_assert_eq(w.aero_model, SAW_AERO_MODEL_VLM);
    saw_sweep_result r;
    run(&w, 1, 1, 0, &r);
    char path[300];
    snprintf(path, sizeof path, "%s/vlm.h5", dir);
    saw_error e;
    cr_assert_eq(saw_sweep_write_result(path, &w, &r, NULL, &e), SAW_OK, "%s", e.msg);
    char hash[65], strip_hash[65];
    cr_assert_eq(saw_config_hash(&w, hash, &e), SAW_OK);
    cr_assert_eq(saw_config_hash(&ws, strip_hash, &e), SAW_OK);
    cr_assert_str_neq(hash, strip_hash);
    saw_table_load_options lo = {hash};
    saw_table *t = NULL;
    cr_assert_eq(saw_table_load(&t, path, &lo, &e), SAW_OK, "%s", e.msg);
    cr_assert_str_eq(saw_table_attr(t, "aero_model"), "vlm");
    cr_assert_str_eq(saw_table_aero_model(t), "vlm");
    cr_assert_eq(saw_table_attr_num(t, "vlm_strips"), 5);
    cr_assert_eq(saw_table_attr_num(t, "vlm_chord_panels"), 7);
    saw_table_free(t);
    lo.config_sha256 = strip_hash;
    cr_assert_eq(saw_table_load(&t, path, &lo, &e), SAW_E_INVAL);
    cr_assert(strstr(e.msg, "table is stale"), "%s", e.msg);
    saw_sweep_result_free(&r);
    saw_config_free(&w);
    saw_config_free(&ws);
}

/* max_iter = 1 cannot converge from the undeformed state: every such point is recorded
 * with its status and iteration count, its values NaN, and the sweep completes. */
Test(sweep, non_converged_points_recorded_not_fatal)
{
    saw_wing w;
    load_wing(&w, SMALL, "max_iter  = 50", "max_iter  = 1");
    saw_sweep_result r;
    run(&w, 2, 0, 0, &r);
    cr_assert_gt(r.count[SAW_AERO_NOT_CONVERGED] + r.count[SAW_AERO_DIVERGED], 0);
    long total = 0;
    for (int s = 0; s < 4; s++)
        total += r.count[s];
    cr_assert_eq(total, r.n_points);
    for (long i = 0; i < r.n_points; i++) {
        if (r.status[i] != SAW_AERO_CONVERGED) {
            cr_assert_leq(r.iterations[i], 1);
            for (int k = 0; k < SAW_TABLE_NOUT; k++)
                cr_assert(isnan(r.data[i * SAW_TABLE_NOUT + k]));
        }
    }
    char path[300];
    snprintf(path, sizeof path, "%s/nc.h5", dir);
    saw_error e;
    cr_assert_eq(saw_sweep_write_result(path, &w, &r, NULL, &e), SAW_OK, "%s", e.msg);
    saw_table *t = NULL;
    cr_assert_eq(saw_table_load(&t, path, NULL, &e), SAW_OK, "%s", e.msg);
    saw_table_free(t);
    saw_sweep_result_free(&r);
    saw_config_free(&w);
}

/* The sweep in parts (one MPI rank's each, docs/cluster.md): every split of the lines --
 * cyclic by line, by (tef, lef) pair, contiguous -- and every part's thread count gives, once
 * the parts' lines are put together, the whole sweep's bits; a part leaves the others' nodes
 * NaN with status -1, which the writer refuses; without its flutter stage the flutter is
 * unknown. Nineteen sweeps: ~3 s natively, ~2 min under valgrind's memcheck (tools/valgrind.sh,
 * two tests at a time), hence a suite of its own with a longer timeout (a test-level timeout
 * under a suite's leaks an allocation inside Criterion, which make asan reports). */
TestSuite(sweep_parts, .init = setup, .fini = teardown, .timeout = 400);
Test(sweep_parts, parts_put_together_equal_the_whole_sweep)
{
    saw_wing w;
    load_wing(&w, SMALL, NULL, NULL);
    saw_sweep_result whole;
    run(&w, 2, 1, 1, &whole);
    const int nv = w.speed_m_s.n;
    const long lines = whole.n_points / nv;
    const long blocks[] = {1, w.alpha_deg.n, (lines + 2) / 3};
    saw_error e;
    for (int b = 0; b < 3; b++)
        for (int shared = 0; shared < 2; shared++) {
            const int parts = 3;
            saw_sweep_result r[3];
            for (int k = 0; k < parts; k++) {
                saw_sweep_options o;
                saw_sweep_options_default(&o);
                o.threads = 1 + k % 2;
                o.shared_prepare = shared;
                o.part = k;
                o.parts = parts;
                o.block = blocks[b];
                o.flutter = k == parts - 1;
                cr_assert_eq(saw_sweep_run(&w, &o, &r[k], &e), SAW_OK, "%s", e.msg);
            }
            long counted = 0;
            for (long line = 0; line < lines; line++) {
                const int owner = (int)((line / blocks[b]) % parts);
                for (long node = line * nv; node < (line + 1) * nv; node++) {
                    for (int k = 0; k < parts; k++) {
                        if (k != owner) {
                            cr_assert_eq(r[k].status[node], -1, "node %ld, part %d", node, k);
                            cr_assert(isnan(r[k].data[node * SAW_TABLE_NOUT]));
                        }
                    }
                    const saw_sweep_result *q = &r[owner];
                    cr_assert_eq(q->status[node], whole.status[node], "node %ld", node);
                    cr_assert_eq(q->iterations[node], whole.iterations[node], "node %ld", node);
                    cr_assert_eq(memcmp(q->data + node * SAW_TABLE_NOUT,
                                        whole.data + node * SAW_TABLE_NOUT,
                                        SAW_TABLE_NOUT * sizeof(double)),
                                 0, "node %ld, block %ld, shared %d", node, blocks[b], shared);
                }
            }
            for (int k = 0; k < parts; k++)
                counted += r[k].count[SAW_AERO_CONVERGED];
            cr_assert_eq(counted, whole.count[SAW_AERO_CONVERGED]);
            cr_assert(isnan(r[0].flutter_m_s) && isnan(r[0].flutter_hz));
            cr_assert_eq(r[0].flutter_mode, 0);
            cr_assert_eq(r[parts - 1].flutter_m_s, whole.flutter_m_s);
            cr_assert_eq(r[parts - 1].flutter_mode, whole.flutter_mode);
            if (b == 0 && shared) {
                char path[300];
                snprintf(path, sizeof path, "%s/part.h5", dir);
                cr_assert_eq(saw_sweep_write_result(path, &w, &r[0], NULL, &e), SAW_E_INVAL);
                cr_assert_eq(access(path, F_OK), -1, "a part was written");
            }
            for (int k = 0; k < parts; k++)
                saw_sweep_result_free(&r[k]);
        }
    saw_sweep_options o;
    saw_sweep_options_default(&o);
    o.parts = 2;
    o.part = 2;
    saw_sweep_result bad;
    cr_assert_eq(saw_sweep_run(&w, &o, &bad, &e), SAW_E_INVAL);
    saw_sweep_result_free(&whole);
    saw_config_free(&w);
}

/* The stop flag, already raised: nothing solved, SAW_E_INTR, nothing to free. */
Test(sweep, stop_flag_interrupts)
{
    saw_wing w;
    load_wing(&w, SMALL, NULL, NULL);
    saw_sweep_options o;
    saw_sweep_options_default(&o);
    volatile sig_atomic_t stop = 1;
    o.stop = &stop;
    saw_sweep_result r;
    saw_error e;
    cr_assert_eq(saw_sweep_run(&w, &o, &r, &e), SAW_E_INTR);
    cr_assert(strstr(e.msg, "interrupted"), "%s", e.msg);
    cr_assert_null(r.data);
    saw_sweep_result_free(&r);
    saw_config_free(&w);
}

/* ---- the program ---- */
/* Run saw-gen with args through the shell; returns the exit status, stderr in err_out. */
static int saw_gen(const char *args, char *err_out, size_t n)
{
    char cmd[2048], errf[400];
    snprintf(errf, sizeof errf, "%s/stderr.txt", dir);
    snprintf(cmd, sizeof cmd, "%s/saw-gen %s >%s/stdout.txt 2>%s", bin(), args, dir, errf);
    int st = system(cmd);
    if (err_out) {
        FILE *f = fopen(errf, "r");
        size_t k = f ? fread(err_out, 1, n - 1, f) : 0;
        err_out[k] = '\0';
        if (f)
            fclose(f);
    }
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void write_config(const char *name, const char *grid)
{
    char path[400];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    char *text = config_text(grid, NULL, NULL);
    FILE *f = fopen(path, "w");
    fputs(text, f);
    fclose(f);
    free(text);
}

Test(sweep, program_writes_a_loadable_table)
{
    write_config("small.ini", SMALL);
    char args[1024], err[1024];
    snprintf(args, sizeof args, "sweep --config %s/small.ini -o %s/t.h5 --threads 2", dir, dir);
    cr_assert_eq(saw_gen(args, err, sizeof err), 0, "%s", err);
    char out_path[400];
    snprintf(out_path, sizeof out_path, "%s/stdout.txt", dir);
    char *out = slurp_text(out_path);
    cr_assert(strstr(out, "72 points (72 converged"), "%s", out);
    free(out);
    snprintf(out_path, sizeof out_path, "%s/t.h5", dir);
    saw_table *t = NULL;
    saw_error e;
    cr_assert_eq(saw_table_load(&t, out_path, NULL, &e), SAW_OK, "%s", e.msg);
    saw_table_free(t);
    cr_assert_eq(saw_gen("sweep --help", NULL, 0), 0);
    cr_assert_eq(saw_gen("sweep --config tables/default.ini", err, sizeof err), 2);
    cr_assert(strstr(err, "-o FILE.h5 is required"), "%s", err);
}

/* A bad axis is refused by the config check with its reason, before any solve. */
Test(sweep, bad_axis_refused_with_reason)
{
    struct {
        const char *grid, *why;
    } cases[] = {
        {"tef_deg = 4, 2, 6\n", "tef_deg"},               /* not increasing */
        {"lef_deg = \n", "lef_deg"},                      /* empty */
        {"tef_deg = -20:5:20\n", "TE deflection limits"}, /* outside the limits */
        {"alpha_deg = 0:1:x\n", "alpha_deg"},             /* not a number */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        write_config("bad.ini", cases[i].grid);
        char args[1024], err[1024];
        snprintf(args, sizeof args, "sweep --config %s/bad.ini -o %s/bad.h5", dir, dir);
        cr_assert_eq(saw_gen(args, err, sizeof err), 2, "case %zu: %s", i, err);
        cr_assert(strstr(err, cases[i].why) && strstr(err, "bad.ini"), "case %zu: %s", i, err);
        char p[400];
        snprintf(p, sizeof p, "%s/bad.h5", dir);
        cr_assert_neq(access(p, F_OK), 0, "case %zu wrote a file", i);
    }
}

/* A grid the table loader would refuse (here a speed whose dynamic pressure underflows, so
 * the Cl columns would be 0/0): refused by the loader's own check before any point is
 * solved, by the library and by the program (exit 2, one line, no file). */
static void count_progress(long done, long total, void *ctx)
{
    (void)done, (void)total;
    ++*(long *)ctx;
}

Test(sweep, grid_the_loader_would_refuse_is_refused_before_solving)
{
    const char *grid = "tef_deg = -6:6:6\nlef_deg = -4, 4\nalpha_deg = 0, 3, 6\n"
                       "speed_m_s = 1e-200, 20, 40\n";
    saw_wing w;
    load_wing(&w, grid, NULL, NULL);
    saw_sweep_options o;
    saw_sweep_options_default(&o);
    long calls = 0;
    o.progress = count_progress;
    o.progress_ctx = &calls;
    saw_sweep_result r;
    saw_error e;
    cr_assert_eq(saw_sweep_run(&w, &o, &r, &e), SAW_E_INVAL);
    cr_assert(strstr(e.msg, "axis 'speed_m_s'[0] = 1e-200 m/s: the Cl columns divide by 1/2 rho "
                            "V^2 S b = 0 N m, which must lie in [1e-100, 1e100]"),
              "%s", e.msg);
    cr_assert_eq(calls, 0, "points were solved before the refusal");
    cr_assert_null(r.data);
    saw_config_free(&w);

    write_config("slow.ini", grid);
    char args[1024], err[1024], p[400];
    snprintf(args, sizeof args, "sweep --config %s/slow.ini -o %s/slow.h5", dir, dir);
    cr_assert_eq(saw_gen(args, err, sizeof err), 2, "%s", err);
    const char *nl = strchr(err, '\n');
    cr_assert(nl && nl[1] == '\0', "not one line: %s", err);
    cr_assert(strncmp(err, "saw-gen sweep: ", 15) == 0 && strstr(err, "slow.ini: axis 'speed_m_s'"),
              "%s", err);
    snprintf(p, sizeof p, "%s/slow.h5", dir);
    cr_assert_neq(access(p, F_OK), 0, "a refused table was written");
}

/* SIGINT to a running `saw-gen sweep`: exits non-zero, the earlier file at the target is
 * byte-for-byte what it was, and no temporary is left behind. */
Test(sweep, interrupted_program_leaves_previous_file)
{
    char target[400];
    snprintf(target, sizeof target, "%s/default.h5", dir);
    FILE *f = fopen(target, "w");
    fputs("previous table contents\n", f);
    fclose(f);
    char exe[400];
    snprintf(exe, sizeof exe, "%s/saw-gen", bin());
    pid_t pid = fork();
    cr_assert_geq(pid, 0);
    if (pid == 0) {
        freopen("/dev/null", "w", stdout);
        freopen("/dev/null", "w", stderr);
        execl(exe, "saw-gen", "sweep", "--config", "tables/default.ini", "-o", target, "--threads",
              "1", (char *)NULL);
        _exit(127);
    }
    struct timespec ts = {0, 400 * 1000 * 1000}; /* well inside the multi-second sweep */
    nanosleep(&ts, NULL);
    cr_assert_eq(kill(pid, SIGINT), 0);
    int st;
    cr_assert_eq(waitpid(pid, &st, 0), pid);
    cr_assert(WIFEXITED(st), "killed by signal %d instead of stopping cleanly",
              WIFSIGNALED(st) ? WTERMSIG(st) : 0);
    cr_assert_eq(WEXITSTATUS(st), 1);
    char *now = slurp_text(target);
    cr_assert_str_eq(now, "previous table contents\n");
    free(now);
    cr_assert_eq(count_tmp(dir), 0);
}

/* The table records the wing's flutter speed as saw-gen flutter / speeds compute it (the
 * converged p-k analysis), for the runtime's envelope guard; the same for any thread count. */
Test(sweep, flutter_speed_recorded_in_the_table)
{
    saw_wing w;
    load_wing(&w, SMALL, NULL, NULL);
    saw_sweep_result r1, r2;
    run(&w, 1, 1, 1, &r1);
    run(&w, 2, 1, 1, &r2);
    saw_flutter_options fo;
    saw_flutter_options_default(&fo);
    fo.v1_m_s = w.v_max_m_s;
    saw_flutter *fl = NULL;
    saw_flutter_result fr;
    saw_flutter_convergence fc;
    saw_error e;
    cr_assert_eq(saw_flutter_wing_converged(&w, -1, &fo, SAW_FLUTTER_CONV_TOL, &fl, &fr, &fc, &e),
                 SAW_OK, "%s", e.msg);
    cr_assert_geq(fr.flutter_branch, 0, "the default wing flutters below v_max");
    cr_expect_eq(r1.flutter_m_s, fr.flutter_m_s);
    cr_expect_eq(r1.flutter_hz, fr.flutter_hz);
    cr_expect_eq(r1.flutter_mode, fr.flutter_branch + 1);
    cr_expect_eq(r2.flutter_m_s, r1.flutter_m_s, "thread-independent");
    char path[300];
    snprintf(path, sizeof path, "%s/fl.h5", dir);
    cr_assert_eq(saw_sweep_write_result(path, &w, &r1, NULL, &e), SAW_OK, "%s", e.msg);
    saw_table *t = NULL;
    cr_assert_eq(saw_table_load(&t, path, NULL, &e), SAW_OK, "%s", e.msg);
    cr_expect_eq(saw_table_attr_num(t, "flutter_speed_m_s"), fr.flutter_m_s);
    cr_expect_eq(saw_table_attr_num(t, "flutter_frequency_hz"), fr.flutter_hz);
    cr_expect_eq(saw_table_attr_num(t, "flutter_v_max_m_s"), w.v_max_m_s);
    saw_table_free(t);
    saw_flutter_result_free(&fr);
    saw_flutter_free(fl);
    saw_sweep_result_free(&r1);
    saw_sweep_result_free(&r2);
    saw_config_free(&w);
}
