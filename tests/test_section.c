/* test_section.c -- section geometry and the linear-vorticity panel method.
 *
 * Order: analytic cases (NACA equations, Karman-Trefftz exact flow, thin-airfoil theory),
 * convergence order, symmetry and sanity, superposition against fresh solves, geometry of
 * the deflected surfaces, bad input, and the saw-gen section command. */
#include <complex.h>
#include <criterion/criterion.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "saw/section.h"
#include "common.h"

#define PI 3.14159265358979323846
#include "saw/units.h" /* DEG */
#define DATA  "tests/data/airfoils/"
#define XDATA "tests/data/xfoil/"

static saw_airfoil load(const char *spec)
{
    saw_airfoil af;
    saw_error e;
    int rc = saw_airfoil_load(&af, spec, &e);
    cr_assert_eq(rc, SAW_OK, "%s: %s", spec, e.msg);
    return af;
}

static saw_section *make(const saw_airfoil *af, const saw_section_options *o)
{
    saw_section *s = NULL;
    saw_error e;
    int rc = saw_section_create(&s, af, o, &e);
    cr_assert_eq(rc, SAW_OK, "%s", e.msg);
    return s;
}

static saw_section_coef coef_of(const saw_section *s, double alpha_deg, double xref)
{
    saw_section_coef c;
    saw_section_eval(s, alpha_deg * DEG, xref, &c);
    return c;
}

static saw_section_options opts(int panels)
{
    saw_section_options o;
    saw_section_options_default(&o);
    o.panels = panels;
    return o;
}

/* Cl and Cm_c4 of `spec` at alpha with options o. */
static saw_section_coef solve_at(const char *spec, const saw_section_options *o, double alpha_deg)
{
    saw_airfoil af = load(spec);
    saw_section *s = make(&af, o);
    saw_section_coef c = coef_of(s, alpha_deg, 0.25);
    saw_section_free(s);
    saw_airfoil_free(&af);
    return c;
}

/* ------------------------------------------------------------------ NACA equations */

Test(section, naca4_thickness_equation)
{
    /* Abbott & von Doenhoff: yt(0.3) = 5 t (0.2969 sqrt .3 - .126 .3 - .3516 .09 + .2843 .027
     * - 0.1015 .0081) = 0.060025 for t = 0.12; sharp TE closes, blunt TE gap = 2*5t*0.0021. */
    saw_airfoil sharp = load("NACA0012"), blunt = load("NACA0012-blunt");
    cr_assert_eq(sharp.n, 2 * SAW_AIRFOIL_NACA_NSIDE - 1);
    cr_assert_eq(sharp.x[0], 1.0);
    cr_assert_eq(sharp.y[0], 0.0);
    cr_assert_eq(sharp.y[sharp.n - 1], 0.0);
    cr_assert_float_eq(blunt.y[0] - blunt.y[blunt.n - 1], 2 * 5 * 0.12 * 0.0021, 1e-12);
    double ymax = 0;
    for (int i = 0; i < blunt.n; i++)
        ymax = fmax(ymax, blunt.y[i]);
    /* the densest node near x = 0.3 carries the maximum to well within 1e-5 */
    cr_assert_float_eq(ymax, 0.060025, 2e-5, "max half-thickness %g", ymax);
    saw_airfoil_free(&sharp);
    saw_airfoil_free(&blunt);
}

Test(section, naca4_mean_line_equation)
{
    /* NACA 2412: max camber m = 0.02 at p = 0.4, yc(0) = yc(1) = 0 */
    double yc, dyc;
    saw_error e;
    cr_assert_eq(saw_airfoil_naca_camber("2412", 0.4, &yc, &dyc, &e), SAW_OK);
    cr_assert_float_eq(yc, 0.02, 1e-15);
    cr_assert_float_eq(dyc, 0.0, 1e-15);
    saw_airfoil_naca_camber("2412", 0.0, &yc, &dyc, &e);
    cr_assert_float_eq(yc, 0.0, 1e-15);
    cr_assert_float_eq(dyc, 2 * 0.02 / 0.4, 1e-15);
    saw_airfoil_naca_camber("2412", 1.0, &yc, &dyc, &e);
    cr_assert_float_eq(yc, 0.0, 1e-15);
}

/* Thin-airfoil Fourier coefficients of a NACA mean line (Abbott & von Doenhoff §4.3):
 * A_k = (2/pi) int_0^pi dyc/dx cos(k th) dth, A_0 without the factor 2, x = (1 - cos th)/2. */
static void mean_line_fourier(const char *digits, double *A0, double *A1, double *A2)
{
    int n = 20000;
    double s0 = 0, s1 = 0, s2 = 0;
    saw_error e;
    for (int k = 0; k < n; k++) {
        double th = PI * (k + 0.5) / n, yc, dyc;
        cr_assert_eq(saw_airfoil_naca_camber(digits, 0.5 * (1 - cos(th)), &yc, &dyc, &e), SAW_OK);
        s0 += dyc, s1 += dyc * cos(th), s2 += dyc * cos(2 * th);
    }
    *A0 = -s0 / n; /* at alpha = 0: A0 = alpha - (1/pi) int dyc dth */
    *A1 = 2 * s1 / n;
    *A2 = 2 * s2 / n;
}

Test(section, naca5_mean_lines_design_lift_and_reflex)
{
    /* Non-reflexed 210..250: the mean line's ideal lift (at A0 = 0) Cl_i = pi A1 is the
     * design Cl 0.15 L = 0.3, and the maximum camber sits at p = P/20. Reflexed 221..251:
     * the same design lift and zero Cm about c/4, Cm_c4 = (pi/4)(A2 - A1) = 0 -- the point of
     * the reflex. The tabulated constants reproduce this to 0.7% (220-250: 0.3000-0.3019,
     * reflexed 0.3006-0.3050) except 210, whose 5%-chord camber peak the 1935 tables fit to
     * 0.3084: tolerance 3%; |Cm_c4| of the reflexed lines is < 1.4e-3, tolerance 2e-3. */
    const char *plain[] = {"21012", "22012", "23012", "24012", "25012"};
    for (int P = 1; P <= 5; P++) {
        double A0, A1, A2, yc, dyc;
        saw_error e;
        mean_line_fourier(plain[P - 1], &A0, &A1, &A2);
        cr_assert_float_eq(PI * A1, 0.3, 0.009, "%s: ideal Cl %g", plain[P - 1], PI * A1);
        saw_airfoil_naca_camber(plain[P - 1], P / 20.0, &yc, &dyc, &e);
        cr_assert(fabs(dyc) < 2e-3, "%s: slope at p = %g is %g", plain[P - 1], P / 20.0, dyc);
    }
    const char *reflex[] = {"22112", "23112", "24112", "25112"};
    for (int k = 0; k < 4; k++) {
        double A0, A1, A2;
        mean_line_fourier(reflex[k], &A0, &A1, &A2);
        cr_assert_float_eq(PI * A1, 0.3, 0.009, "%s: ideal Cl %g", reflex[k], PI * A1);
        cr_assert(fabs(PI / 4 * (A2 - A1)) < 2e-3, "%s: Cm_c4 %g", reflex[k], PI / 4 * (A2 - A1));
    }
    /* the design-lift digit scales the mean line: L = 4 designs for Cl_i = 0.15 * 4 = 0.6 */
    double A0, A1, A2;
    mean_line_fourier("43012", &A0, &A1, &A2);
    cr_assert_float_eq(PI * A1, 0.6, 0.002);
}

/* ------------------------------------------------------------------ re-panelling */

/* Distance from (px, py) to the polyline (x, y) of n nodes. */
static double dist_polyline(int n, const double *x, const double *y, double px, double py)
{
    double best = INFINITY;
    for (int i = 0; i + 1 < n; i++) {
        double ex = x[i + 1] - x[i], ey = y[i + 1] - y[i];
        double t = ((px - x[i]) * ex + (py - y[i]) * ey) / (ex * ex + ey * ey);
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        best = fmin(best, hypot(x[i] + t * ex - px, y[i] + t * ey - py));
    }
    return best;
}

Test(section, repanel_nodes_lie_on_the_naca_surface_and_cluster)
{
    /* Spline through the generated 401 nodes, re-panelled to 160: every node within 5e-7 c
     * (measured 8e-8) of a 6001-node-per-side rendering of the equations (whose own chord
     * sagitta is < 1e-8), and
     * the LE and TE panels at most a fifth of the mid-chord ones. */
    saw_airfoil base = load("NACA2412"), fine, out;
    saw_error e;
    cr_assert_eq(saw_airfoil_naca(&fine, "2412", 0, 6001, &e), SAW_OK);
    cr_assert_eq(saw_airfoil_repanel(&base, 160, &out, &e), SAW_OK, "%s", e.msg);
    cr_assert_eq(out.n, 160);
    double worst = 0;
    for (int i = 0; i < out.n; i++)
        worst = fmax(worst, dist_polyline(fine.n, fine.x, fine.y, out.x[i], out.y[i]));
    cr_assert(worst < 5e-7, "worst distance %g", worst);
    double lte = hypot(out.x[1] - out.x[0], out.y[1] - out.y[0]);
    int m = out.n / 2;
    double lle = hypot(out.x[m] - out.x[m - 1], out.y[m] - out.y[m - 1]);
    double lmid = hypot(out.x[m / 2 + 1] - out.x[m / 2], out.y[m / 2 + 1] - out.y[m / 2]);
    cr_assert(lte < 0.2 * lmid && lle < 0.2 * lmid, "TE %g LE %g mid %g", lte, lle, lmid);
    saw_airfoil_free(&base);
    saw_airfoil_free(&fine);
    saw_airfoil_free(&out);
}

Test(section, panels_zero_keeps_the_file_points)
{
    saw_airfoil af = load(DATA "naca0012.dat");
    saw_section_options o;
    saw_section_options_default(&o);
    o.panels = 0;
    saw_section *s = make(&af, &o);
    cr_assert_eq(saw_section_npanels(s) + 1, af.n);
    const double *x = saw_section_x(s), *y = saw_section_y(s);
    /* the file is already chord-normalised: untouched bit for bit */
    FILE *f = fopen(DATA "naca0012.dat", "r");
    char line[256];
    cr_assert(fgets(line, sizeof line, f));
    for (int i = 0; i < af.n; i++) {
        double a, b;
        cr_assert_eq(fscanf(f, "%lf %lf", &a, &b), 2);
        cr_assert(x[i] == a && y[i] == b, "node %d: (%g, %g) vs file (%g, %g)", i, x[i], y[i], a,
                  b);
    }
    fclose(f);
    saw_section_free(s);
    saw_airfoil_free(&af);
}

Test(section, naca4412_file_matches_the_generator)
{
    /* an independent (Python) rendering of the NACA 4412 equations, standard open TE, 100
     * points per side, 7 decimals: same Cl and Cm as the generated NACA4412-blunt to the
     * discretisation level (1e-4); its x dips to -3e-4 ahead of the (0, 0) LE point, which
     * must not tilt the chord (that would shift Cl by ~0.02) */
    saw_section_options o = opts(160);
    saw_section_coef f = solve_at(DATA "naca4412.dat", &o, 4),
                     g = solve_at("NACA4412-blunt", &o, 4);
    cr_assert_float_eq(f.cl, g.cl, 1e-4, "file %g generated %g", f.cl, g.cl);
    cr_assert_float_eq(f.cm_c4, g.cm_c4, 1e-4, "file %g generated %g", f.cm_c4, g.cm_c4);
}

Test(section, file_is_normalised_to_unit_chord)
{
    /* the same section at chord 2, shifted: same nodes to round-off, so the same Cl */
    saw_airfoil a = load(DATA "naca0012.dat"), b = load(DATA "naca0012_scaled.dat");
    cr_assert_eq(a.n, b.n);
    for (int i = 0; i < a.n; i++) {
        cr_assert_float_eq(a.x[i], b.x[i], 1e-6);
        cr_assert_float_eq(a.y[i], b.y[i], 1e-6);
    }
    saw_airfoil_free(&a);
    saw_airfoil_free(&b);
}

/* ------------------------------------------------------------------ frames and XFOIL */

/* Write a mirror-symmetric NACA 0012 node set of n nodes (odd: a node at the LE; even: the
 * two middle nodes straddle it), shifted by (dx, dy) and scaled by k: exactly symmetric
 * about the line y = dy, not in a chord frame. */
static void write_symmetric(const char *path, int n, double dx, double dy, double k)
{
    FILE *f = fopen(path, "w");
    cr_assert_not_null(f);
    fprintf(f, "symmetric NACA 0012, %d nodes\n", n);
    const int m = n / 2; /* nodes per side, the LE node apart */
    double *x = malloc(sizeof *x * (m + 1)), *y = malloc(sizeof *y * (m + 1));
    for (int j = 0; j <= m; j++) { /* j = 0 the TE; half-integer steps when n is even */
        const double beta = PI * (n % 2 ? (double)j / m : j / (m - 0.5));
        const double xx = 0.5 * (1 + cos(beta));
        x[j] = xx;
        y[j] = 0.6 *
               (0.2969 * sqrt(xx) + xx * (-0.1260 + xx * (-0.3516 + xx * (0.2843 - 0.1036 * xx))));
    }
    for (int j = 0; j < m; j++)
        fprintf(f, "%.17g %.17g\n", dx + k * x[j], dy + k * y[j]);
    if (n % 2)
        fprintf(f, "%.17g %.17g\n", dx, dy);
    for (int j = m - 1; j >= 0; j--)
        fprintf(f, "%.17g %.17g\n", dx + k * x[j], dy - k * y[j]);
    fclose(f);
    free(x);
    free(y);
}

Test(section, symmetric_file_any_node_count_has_no_lift_at_zero_alpha)
{
    /* A symmetric file out of any chord frame (shifted, scaled): its own x-axis is the
     * symmetry line, so Cl(0) = Cm(0) = 0 to round-off, with an odd or an even node count
     * (no node at the LE), re-panelled or not. Rotating the chord onto the node farthest
     * from the TE (one of the two middle nodes when n is even) tilted it. */
    char path[64];
    const int ns[2] = {121, 120};
    for (int i = 0; i < 2; i++) {
        snprintf(path, sizeof path, "/tmp/saw_sym_%d_%d.dat", (int)getpid(), ns[i]);
        write_symmetric(path, ns[i], 0.3, -0.1, 2.0);
        const int panels[2] = {0, 160};
        for (int k = 0; k < 2; k++) {
            saw_section_options o = opts(panels[k]);
            saw_section_coef c = solve_at(path, &o, 0);
            cr_assert(fabs(c.cl) < 1e-12 && fabs(c.cm_c4) < 1e-12,
                      "%d nodes, panels %d: Cl %g Cm %g", ns[i], panels[k], c.cl, c.cm_c4);
            o.tef_deg = 0;
            saw_section_coef a = solve_at(path, &o, 4);
            cr_assert(a.cl > 0.45, "and a lifting case is not trivial: %g", a.cl);
        }
        remove(path);
    }
    /* XFOIL's own PANE output of NACA 0012 (written to 7 digits, no node at (0, 0)) */
    saw_section_options o = opts(160);
    saw_section_coef c = solve_at(XDATA "naca0012_xfoil_pane.dat", &o, 0);
    cr_assert(fabs(c.cl) < 1e-5, "XFOIL's NACA 0012 file: Cl(0) = %g (the rotation gave -0.0063)",
              c.cl);
}

/* Write the generated contour g turned by rot [rad] (+ nose up) about its LE, then scaled
 * by k and shifted by (dx, dy). */
static void write_turned(const char *path, const saw_airfoil *g, double rot, double k, double dx,
                         double dy)
{
    FILE *f = fopen(path, "w");
    cr_assert_not_null(f);
    fprintf(f, "%s turned %g deg\n", g->name, rot / DEG);
    const double r = -rot; /* nose up: the TE goes down */
    for (int i = 0; i < g->n; i++)
        fprintf(f, "%.17g %.17g\n", dx + k * (g->x[i] * cos(r) - g->y[i] * sin(r)),
                dy + k * (g->x[i] * sin(r) + g->y[i] * cos(r)));
    fclose(f);
}

Test(section, frame_of_a_file_is_its_own_x_axis_or_the_spline_chord_line)
{
    /* The generated NACA 2412 turned 3 deg nose up, scaled and shifted. By default alpha is
     * measured from the file's x-axis, so the section sits at +3 deg: Cl(0) = Cl(3) of the
     * built-in (per the chord projected on x: cos 3 deg = 0.9986). With the chord frame the
     * LE is the spline point whose tangent is normal to the chord (XFOIL's LEFIND), which
     * for a cambered section is not the defining (0, 0): the frame is that of the same
     * contour untouched in the chord frame, to round-off, and it lies 0.08 deg from the
     * defining chord. */
    saw_airfoil g = load("NACA2412");
    char p0[64], p3[64];
    snprintf(p0, sizeof p0, "/tmp/saw_rot0_%d.dat", (int)getpid());
    snprintf(p3, sizeof p3, "/tmp/saw_rot3_%d.dat", (int)getpid());
    write_turned(p0, &g, 0.0, 1.0, 0.0, 1e-3); /* shifted by 1e-3: not a chord frame */
    write_turned(p3, &g, 3 * DEG, 1.7, 0.1, 0.2);
    saw_section_options o = opts(160);
    saw_section_coef ref3 = solve_at("NACA2412", &o, 3), file0 = solve_at(p3, &o, 0);
    cr_assert(fabs(file0.cl * cos(3 * DEG) / ref3.cl - 1) < 2e-4,
              "file frame: Cl(0) %g (x cos 3 deg) vs "
              "built-in Cl(3) %g",
              file0.cl * cos(3 * DEG), ref3.cl);
    saw_airfoil a, b;
    saw_error e;
    cr_assert_eq(saw_airfoil_load_frame(&a, p0, SAW_AIRFOIL_FRAME_CHORD, &e), SAW_OK, "%s", e.msg);
    cr_assert_eq(saw_airfoil_load_frame(&b, p3, SAW_AIRFOIL_FRAME_CHORD, &e), SAW_OK, "%s", e.msg);
    cr_assert(strstr(b.frame, "chord line"), "%s", b.frame);
    double worst = 0;
    for (int i = 0; i < a.n; i++)
        worst = fmax(worst, hypot(a.x[i] - b.x[i], a.y[i] - b.y[i]));
    cr_assert(worst < 1e-12, "chord frames of the turned and untouched contour differ by %g",
              worst);
    /* the LEFIND chord of NACA 2412 against its defining chord, from the image of the
     * defining LE node (0, 0) (the middle node) and of the TE mid-point, now (1, 0) */
    const int mid = a.n / 2;
    cr_assert(g.x[mid] == 0 && g.y[mid] == 0);
    const double tilt = atan2(-a.y[mid], 1.0 - a.x[mid]) / DEG;
    cr_log_info("NACA 2412: LEFIND chord vs defining chord %.4f deg (%s)", tilt, a.frame);
    cr_assert(fabs(tilt) > 0.01 && fabs(tilt) < 0.3, "tilt %g deg", tilt);
    saw_airfoil_free(&a);
    saw_airfoil_free(&b);
    saw_airfoil_free(&g);
    remove(p0);
    remove(p3);
}

/* One row of tests/data/xfoil/refs.csv. */
typedef struct xref {
    char airfoil[32], surface[8];
    double delta, alpha, cl, cm;
} xref;

static int read_refs(xref *r, int cap)
{
    FILE *f = fopen(XDATA "refs.csv", "r");
    cr_assert_not_null(f, "tests/data/xfoil/refs.csv (make_refs.py writes it)");
    char line[256];
    int n = 0;
    while (fgets(line, sizeof line, f) && n < cap) {
        if (line[0] == '#' || !strncmp(line, "airfoil", 7))
            continue;
        char *a = strtok(line, ","), *sf = strtok(NULL, ",");
        cr_assert(a && sf);
        snprintf(r[n].airfoil, sizeof r[n].airfoil, "%s", a);
        snprintf(r[n].surface, sizeof r[n].surface, "%s", sf);
        r[n].delta = atof(strtok(NULL, ","));
        r[n].alpha = atof(strtok(NULL, ","));
        r[n].cl = atof(strtok(NULL, ","));
        r[n].cm = atof(strtok(NULL, ","));
        n++;
    }
    fclose(f);
    return n;
}

Test(section, naca_built_ins_agree_with_xfoil_inviscid)
{
    /* XFOIL 6.99 (PANE, 350 nodes) on the Abbott & von Doenhoff contours that the built-ins
     * generate, clean and with hinged TE (0.75) and LE (0.15) surfaces of +-10 deg, alpha
     * -4..8: within 0.5 % in Cl (0.003 where |Cl| < 0.6) and 0.002 in Cm (XFOIL prints four
     * decimals). saw at its default 160 nodes. */
    static xref r[400];
    const int n = read_refs(r, 400);
    cr_assert_geq(n, 7 * 15);
    double worst_cl = 0, worst_cm = 0;
    for (int i = 0; i < n; i++) {
        saw_section_options o = opts(160);
        o.te_shape = o.le_shape = SAW_SECTION_HINGED;
        if (!strcmp(r[i].surface, "te"))
            o.tef_deg = r[i].delta;
        else if (!strcmp(r[i].surface, "le"))
            o.lef_deg = r[i].delta;
        saw_section_coef c = solve_at(r[i].airfoil, &o, r[i].alpha);
        const double dcl = fabs(c.cl - r[i].cl), dcm = fabs(c.cm_c4 - r[i].cm);
        const double tol = fmax(0.005 * fabs(r[i].cl), 0.003);
        worst_cl = fmax(worst_cl, dcl / tol);
        worst_cm = fmax(worst_cm, dcm / 0.002);
        cr_assert(dcl <= tol && dcm <= 0.002,
                  "%s %s %g deg, alpha %g: Cl %.5f vs XFOIL %.4f, Cm %.5f vs %.4f", r[i].airfoil,
                  r[i].surface, r[i].delta, r[i].alpha, c.cl, r[i].cl, c.cm_c4, r[i].cm);
    }
    cr_log_info("%d XFOIL points: worst Cl error %.2f of its tolerance, Cm %.2f", n, worst_cl,
                worst_cm);
}

Test(section, xfoil_flap_file_matches_the_hinged_surface)
{
    /* XFOIL's FLAP geometry (NACA 0012, aft 25 % turned -10 deg about (0.75, 0)) read as a
     * file keeps its frame: Cl and Cm agree with saw's own hinged surface on the clean
     * section. The file frame scales by the projected chord x_TE - x_LE (0.99619 here, the
     * turned TE): coefficients per that chord times it, and times its square for Cm about
     * the same physical point (0.25, 0), are those per the undeflected chord. */
    saw_airfoil af = load(XDATA "naca0012_flap_te-10.dat");
    cr_assert(strstr(af.frame, "file x-axis"), "%s", af.frame);
    FILE *f = fopen(XDATA "naca0012_flap_te-10.dat", "r");
    char line[256];
    double x, y, x_first = NAN, x_last = NAN;
    cr_assert(fgets(line, sizeof line, f));
    while (fscanf(f, "%lf %lf", &x, &y) == 2) {
        if (isnan(x_first))
            x_first = x;
        x_last = x;
    }
    fclose(f);
    /* the projected chord: TE mid-point x (the file's most forward point is at x = 0 to
     * 1e-6, XFOIL's LE) */
    const double c = 0.5 * (x_first + x_last);
    cr_assert(fabs(c - 0.9962) < 1e-3, "projected chord %g", c);
    saw_section_options o = opts(0);
    saw_section *s = make(&af, &o);
    saw_section_options h = opts(160);
    h.te_shape = SAW_SECTION_HINGED;
    h.tef_deg = -10;
    for (int a = -4; a <= 8; a += 6) {
        saw_section_coef fc = coef_of(s, a, 0.25 / c), hc = solve_at("NACA0012", &h, a);
        cr_log_info("alpha %d: file Cl %.5f (x c = %.5f), hinged %.5f", a, fc.cl, fc.cl * c, hc.cl);
        cr_assert(fabs(fc.cl * c - hc.cl) < fmax(0.003 * fabs(hc.cl), 0.002),
                  "alpha %d: file %.5f vs hinged %.5f", a, fc.cl * c, hc.cl);
        cr_assert(fabs(fc.cm_ref * c * c - hc.cm_c4) < 0.002, "alpha %d: Cm %.5f vs %.5f", a,
                  fc.cm_ref * c * c, hc.cm_c4);
    }
    saw_section_free(s);
    saw_airfoil_free(&af);
}

/* ------------------------------------------------------------------ Karman-Trefftz */

/* Karman-Trefftz section (Milne-Thomson §7.5): circle of centre mu through zeta = 1,
 * (z - n)/(z + n) = ((zeta - 1)/(zeta + 1))^n with n = 2 - tau/pi (TE angle tau). Exact flow
 * in the circle plane with the Kutta circulation Gamma = 4 pi a V sin(alpha + beta); the
 * airfoil is rotated and scaled to unit chord (LE = point farthest from the TE). */
typedef struct kt {
    double complex mu;
    double n, a, beta, c, phic;
    double complex zle;
} kt;

static double complex kt_r(const kt *k, double complex zeta)
{
    return cpow((zeta - 1) / (zeta + 1), k->n);
}
static double complex kt_z(const kt *k, double complex zeta)
{
    double complex r = kt_r(k, zeta);
    return k->n * (1 + r) / (1 - r);
}
static double complex kt_dz(const kt *k, double complex zeta)
{
    double complex r = kt_r(k, zeta);
    return 4 * k->n * k->n * r / ((1 - r) * (1 - r) * (zeta * zeta - 1));
}
static double complex kt_point(const kt *k, double th)
{
    return k->mu + k->a * cexp(I * th);
}

static void kt_init(kt *k, double mux, double muy, double tau)
{
    k->mu = mux + I * muy;
    k->n = 2 - tau / PI;
    k->a = cabs(1 - k->mu);
    k->beta = atan2(muy, 1 - mux);
    double complex zte = kt_z(k, 1.0);
    double lo = -k->beta + 0.5 * PI, hi = -k->beta + 1.5 * PI; /* the far side of the circle */
    for (int it = 0; it < 200; it++) { /* golden-free ternary search for the farthest point */
        double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
        if (cabs(kt_z(k, kt_point(k, m1)) - zte) > cabs(kt_z(k, kt_point(k, m2)) - zte))
            hi = m2;
        else
            lo = m1;
    }
    k->zle = kt_z(k, kt_point(k, 0.5 * (lo + hi)));
    k->c = cabs(zte - k->zle);
    k->phic = carg(zte - k->zle);
}

/* Chord-normalised contour point at circle angle th. */
static double complex kt_xy(const kt *k, double th)
{
    return (kt_z(k, kt_point(k, th)) - k->zle) * cexp(-I * k->phic) / k->c;
}

static double kt_cp(const kt *k, double th, double alpha)
{
    double al = alpha + k->phic; /* freestream angle in the mapping's frame */
    double complex zp = k->a * cexp(I * th);
    double G = 4 * PI * k->a * sin(al + k->beta);
    double complex W =
        cexp(-I * al) - k->a * k->a * cexp(I * al) / (zp * zp) + I * G / (2 * PI * zp);
    double q = cabs(W / kt_dz(k, k->mu + zp));
    return 1 - q * q;
}

static double kt_cl(const kt *k, double alpha)
{
    return 8 * PI * k->a * sin(alpha + k->phic + k->beta) / k->c; /* 2 Gamma / (V c) */
}

/* Nodes at uniform circle angle from the TE (counter-clockwise: upper TE first). */
static saw_airfoil kt_airfoil(const kt *k, int n)
{
    saw_airfoil af = {0};
    af.n = n;
    af.x = malloc(n * sizeof *af.x);
    af.y = malloc(n * sizeof *af.y);
    for (int i = 0; i < n; i++) {
        double complex z = kt_xy(k, -k->beta + 2 * PI * i / (n - 1));
        af.x[i] = creal(z), af.y[i] = cimag(z);
    }
    af.x[n - 1] = af.x[0], af.y[n - 1] = af.y[0];
    snprintf(af.name, sizeof af.name, "Karman-Trefftz");
    return af;
}

Test(section, karman_trefftz_cl_and_cp_converge_at_second_order)
{
    /* A cambered 10-deg-TE Karman-Trefftz section (~12% thick), nodes exactly on the exact
     * contour (panels = 0). Linear vorticity on straight panels is a second-order method:
     * Cl error and the max Cp error (mid-points, x < 0.95 -- the wedge TE's r^0.03 velocity
     * singularity is not resolved by any polynomial panel) must fall 4x per doubling of N.
     * Asserted: observed order >= 1.8 on each of the last two doublings. */
    kt k;
    kt_init(&k, -0.1, 0.1, 10 * DEG);
    const double alphas[] = {0.0, 4.0, 8.0};
    for (int ia = 0; ia < 3; ia++) {
        double al = alphas[ia] * DEG, ecl[4], ecp[4];
        for (int l = 0; l < 4; l++) {
            int n = 40 << l;
            saw_airfoil af = kt_airfoil(&k, n);
            saw_section_options o;
            saw_section_options_default(&o);
            o.panels = 0;
            saw_section *s = make(&af, &o);
            saw_section_coef c = coef_of(s, alphas[ia], 0.25);
            int np = saw_section_npanels(s);
            double *xm = malloc(np * sizeof *xm), *cp = malloc(np * sizeof *cp);
            saw_section_cp(s, al, xm, NULL, cp);
            ecp[l] = 0;
            for (int j = 0; j < np; j++)
                if (xm[j] < 0.95)
                    ecp[l] =
                        fmax(ecp[l],
                             fabs(cp[j] - kt_cp(&k, -k.beta + 2 * PI * (j + 0.5) / (n - 1), al)));
            ecl[l] = fabs(c.cl - kt_cl(&k, al));
            free(xm), free(cp);
            saw_section_free(s);
            saw_airfoil_free(&af);
        }
        for (int l = 2; l < 4; l++) {
            double ocl = log2(ecl[l - 1] / ecl[l]), ocp = log2(ecp[l - 1] / ecp[l]);
            cr_assert(ocl >= 1.8 && ocl < 2.5, "alpha %g: Cl order %g (errors %g %g)", alphas[ia],
                      ocl, ecl[l - 1], ecl[l]);
            cr_assert(ocp >= 1.8, "alpha %g: Cp order %g (errors %g %g)", alphas[ia], ocp,
                      ecp[l - 1], ecp[l]);
        }
        cr_assert(ecl[3] < 2e-4 * fabs(kt_cl(&k, al)) + 2e-4, "alpha %g: Cl error %g at N = 320",
                  alphas[ia], ecl[3]);
    }
}

/* ------------------------------------------------------------------ thin-airfoil theory */

Test(section, thin_airfoil_lift_slope_2pi_plus_thickness)
{
    /* Thin-airfoil theory: dCl/da = 2 pi; thickness raises it linearly, 2 pi (1 + k t/c)
     * (k = 4/(3 sqrt 3) = 0.77 for Joukowski sections, ~0.8 for NACA 00xx). Asserted for
     * t = 3% and 6%: k in [0.6, 1.0] and the two k within 0.1 of each other -- i.e. the slope
     * tends to 2 pi linearly in t. Discretisation error at N = 240 is < 1e-4 (the KT test). */
    saw_section_options o = opts(240);
    double k3 = (solve_at("NACA0003", &o, 0).cl_a / (2 * PI) - 1) / 0.03;
    double k6 = (solve_at("NACA0006", &o, 0).cl_a / (2 * PI) - 1) / 0.06;
    cr_assert(k3 > 0.6 && k3 < 1.0, "k(t=0.03) = %g", k3);
    cr_assert(k6 > 0.6 && k6 < 1.0, "k(t=0.06) = %g", k6);
    cr_assert(fabs(k3 - k6) < 0.1, "k3 %g k6 %g", k3, k6);
}

/* Central differences in the deflection of Cl and Cm_c4 at alpha = 0, d = +-1 deg. */
static void flap_derivs(const char *spec, int te, double xh, int shape, int panels, double *cl_d,
                        double *cm_d)
{
    saw_section_options o = opts(panels);
    o.te_shape = o.le_shape = shape;
    if (te)
        o.te_hinge_xc = xh;
    else
        o.le_hinge_xc = xh;
    double h = 1.0;
    if (te)
        o.tef_deg = h;
    else
        o.lef_deg = h;
    saw_section_coef p = solve_at(spec, &o, 0);
    if (te)
        o.tef_deg = -h;
    else
        o.lef_deg = -h;
    saw_section_coef m = solve_at(spec, &o, 0);
    *cl_d = (p.cl - m.cl) / (2 * h * DEG);
    *cm_d = (p.cm_c4 - m.cm_c4) / (2 * h * DEG);
}

/* Glauert's thin-airfoil integrals for a camber-slope change dz/dx per unit deflection:
 * dCl/dd = pi (2 dA0 + dA1), dCm_c4/dd = (pi/4)(dA2 - dA1), A0 = -(1/pi) int dz/dx dth,
 * A_k = (2/pi) int dz/dx cos(k th) dth, x = (1 - cos th)/2 (midpoint rule, 2e5 points). */
typedef struct flap_shape {
    int te, smooth;
    double xh;
} flap_shape;

static double flap_slope(const flap_shape *f, double x)
{
    /* linearised camber-slope change per radian: hinged -1 (TE) / +1 (LE) beyond the
     * hinge; smooth: the parabola's slope -2u/E (TE) / +2u/E (LE), u the distance from
     * the hinge, E the surface chord (section.c's map for small d) */
    double E = f->te ? 1 - f->xh : f->xh, u = f->te ? x - f->xh : f->xh - x;
    if (u <= 0)
        return 0;
    double sgn = f->te ? -1 : 1;
    return sgn * (f->smooth ? 2 * u / E : 1.0);
}

static void glauert(const flap_shape *f, double *cl_d, double *cm_d)
{
    /* integrate only where the slope is nonzero (th_h..pi for TE, 0..th_h for LE), so the
     * midpoint rule sees a smooth integrand */
    double thh = acos(1 - 2 * f->xh), t0 = f->te ? thh : 0.0, t1 = f->te ? PI : thh;
    int n = 200000;
    double s0 = 0, s1 = 0, s2 = 0, h = (t1 - t0) / n;
    for (int k = 0; k < n; k++) {
        double th = t0 + h * (k + 0.5), d = flap_slope(f, 0.5 * (1 - cos(th)));
        s0 += d, s1 += d * cos(th), s2 += d * cos(2 * th);
    }
    double A0 = -s0 * h / PI, A1 = 2 * s1 * h / PI, A2 = 2 * s2 * h / PI;
    *cl_d = PI * (2 * A0 + A1);
    *cm_d = PI / 4 * (A2 - A1);
}

Test(section, thin_airfoil_te_flap_effectiveness_hinged_and_smooth)
{
    /* Thin-airfoil theory (Abbott & von Doenhoff §4.4, Glauert): for a TE flap hinged at
     * x_h, cos th_h = 1 - 2 x_h:  dCl/dd = 2 (pi - th_h + sin th_h),
     * dCm_c4/dd = -(1/2) sin th_h (1 - cos th_h); for the smooth (parabolic) surface the
     * same integrals of its slope -2u/E (3 sqrt 3 and -pi/3 at x_h = 0.75). For NACA 0006
     * the thickness raises the lift derivative by about the same factor as the lift slope
     * (1 + 0.8 t/c = +5%) and the moment a little more; +-1 deg makes the finite-deflection
     * error O(d^2) ~ 1e-4. Tolerances: 8% on dCl/dd, 12% on dCm/dd (2 t/c); and the ratio
     * of the lift derivative to theory within 3% of the lift slope's ratio to 2 pi. */
    saw_section_options o = opts(240);
    double slope_ratio = solve_at("NACA0006", &o, 0).cl_a / (2 * PI);
    const double xhs[] = {0.7, 0.8, 0.75};
    for (int i = 0; i < 3; i++) {
        for (int smooth = 0; smooth < 2; smooth++) {
            double th = acos(1 - 2 * xhs[i]), cl_d, cm_d, cl_th, cm_th;
            flap_shape f = {1, smooth, xhs[i]};
            glauert(&f, &cl_th, &cm_th);
            if (!smooth) { /* the quadrature reproduces the closed forms */
                cr_assert_float_eq(cl_th, 2 * (PI - th + sin(th)), 1e-6);
                cr_assert_float_eq(cm_th, -0.5 * sin(th) * (1 - cos(th)), 1e-6);
            } else if (xhs[i] == 0.75) {
                cr_assert_float_eq(cl_th, 3 * sqrt(3.0), 1e-6);
                cr_assert_float_eq(cm_th, -PI / 3, 1e-6);
            }
            flap_derivs("NACA0006", 1, xhs[i], smooth ? SAW_SECTION_SMOOTH : SAW_SECTION_HINGED,
                        240, &cl_d, &cm_d);
            cr_assert(fabs(cl_d / cl_th - 1) < 0.08, "x_h %g %s: dCl/dd %g, theory %g", xhs[i],
                      smooth ? "smooth" : "hinged", cl_d, cl_th);
            cr_assert(fabs(cm_d / cm_th - 1) < 0.12, "x_h %g %s: dCm/dd %g, theory %g", xhs[i],
                      smooth ? "smooth" : "hinged", cm_d, cm_th);
            cr_assert(fabs(cl_d / cl_th - slope_ratio) < 0.03, "x_h %g: ratio %g vs slope ratio %g",
                      xhs[i], cl_d / cl_th, slope_ratio);
        }
    }
}

Test(section, thin_airfoil_le_flap_sign_and_size)
{
    /* LE surface ahead of x_h drooped by d (nose down): camber slope dz/dx = +d for
     * th < th_h (cos th_h = 1 - 2 x_h). Glauert: A0 = a - d th_h/pi, A1 = 2 d sin th_h / pi,
     * A2 = d sin 2th_h / pi, so dCl/dd = pi (2 dA0 + dA1)/dd = -2 (th_h - sin th_h) -- small
     * and negative -- and dCm_c4/dd = (pi/4)(A2 - A1)/d = -(1/2) sin th_h (1 - cos th_h).
     * For x_h = 0.15 these are -0.163 and -0.107 per rad (hinged), -0.128 and -0.088
     * (smooth, slope +2u/E). The surface is short (0.15 c) and a 6% section is 0.36 of its
     * chord thick at the hinge, so the size holds to 25% only (measured: 0.81-0.92 of
     * theory); the sign must be right. */
    double xh = 0.15, th = acos(1 - 2 * xh);
    for (int smooth = 0; smooth < 2; smooth++) {
        double cl_d, cm_d, cl_th, cm_th;
        flap_shape f = {0, smooth, xh};
        glauert(&f, &cl_th, &cm_th);
        if (!smooth) {
            cr_assert_float_eq(cl_th, -2 * (th - sin(th)), 1e-6);
            cr_assert_float_eq(cm_th, -0.5 * sin(th) * (1 - cos(th)), 1e-6);
        }
        flap_derivs("NACA0006", 0, xh, smooth ? SAW_SECTION_SMOOTH : SAW_SECTION_HINGED, 240, &cl_d,
                    &cm_d);
        cr_assert(cl_d < 0 && fabs(cl_d / cl_th - 1) < 0.25, "%s: dCl/dd_LE %g, theory %g",
                  smooth ? "smooth" : "hinged", cl_d, cl_th);
        cr_assert(cm_d < 0 && fabs(cm_d / cm_th - 1) < 0.25, "%s: dCm/dd_LE %g, theory %g",
                  smooth ? "smooth" : "hinged", cm_d, cm_th);
    }
}

Test(section, flat_plate_limit_moment_about_quarter_chord)
{
    /* Thin symmetric section: Cm_c4 -> 0 (a.c. at c/4) with an O(t) shift aft; NACA 0003's
     * a.c. within 0.01 c of the quarter chord, hence |Cm_c4| < 0.01 Cl at 5 deg. */
    saw_airfoil af = load("NACA0003");
    saw_section_options o = opts(240);
    saw_section *s = make(&af, &o);
    double ac = saw_section_ac(s);
    cr_assert(fabs(ac - 0.25) < 0.01, "a.c. %g", ac);
    saw_section_coef c = coef_of(s, 5, 0.25);
    cr_assert(fabs(c.cm_c4) < 0.01 * c.cl, "Cm_c4 %g at Cl %g", c.cm_c4, c.cl);
    saw_section_free(s);
    saw_airfoil_free(&af);
}

/* ------------------------------------------------------------------ symmetry and sanity */

Test(section, symmetric_section_at_zero_alpha_has_no_lift)
{
    /* mirror-symmetric nodes (the cosine law is symmetric about the LE) -> Cl = 0 to round-off */
    const int ns[] = {80, 161, 0};
    for (int i = 0; i < 3; i++) {
        saw_section_options o = opts(ns[i]);
        saw_section_coef c = solve_at(ns[i] ? "NACA0012" : DATA "naca0012.dat", &o, 0);
        cr_assert(fabs(c.cl) < 1e-12 && fabs(c.cm_c4) < 1e-12, "N %d: Cl %g Cm %g", ns[i], c.cl,
                  c.cm_c4);
    }
}

Test(section, mirrored_deflections_give_mirrored_loads)
{
    /* NACA 0012 with (d_TE, d_LE, alpha) and (-d_TE, -d_LE, -alpha) are mirror images:
     * Cl and Cm change sign, to round-off, for both shapes. */
    for (int shape = 0; shape < 2; shape++) {
        saw_section_options o = opts(160);
        o.te_shape = o.le_shape = shape;
        o.tef_deg = 7, o.lef_deg = -4;
        saw_section_coef p = solve_at("NACA0012", &o, 3);
        o.tef_deg = -7, o.lef_deg = 4;
        saw_section_coef m = solve_at("NACA0012", &o, -3);
        cr_assert(fabs(p.cl + m.cl) < 1e-11, "shape %d: Cl %.15g %.15g", shape, p.cl, m.cl);
        cr_assert(fabs(p.cm_c4 + m.cm_c4) < 1e-11, "shape %d: Cm %.15g %.15g", shape, p.cm_c4,
                  m.cm_c4);
        cr_assert(fabs(p.cl) > 0.3, "the case is not trivial: Cl %g", p.cl);
    }
}

Test(section, zero_deflection_changes_nothing_whatever_the_shape)
{
    saw_section_options base = opts(160);
    saw_section_coef c0 = solve_at("NACA2412", &base, 4);
    for (int shape = 0; shape < 2; shape++) {
        saw_section_options o = base;
        o.te_shape = o.le_shape = shape;
        o.te_hinge_xc = 0.6, o.le_hinge_xc = 0.2;
        saw_section_coef c = solve_at("NACA2412", &o, 4);
        cr_assert(c.cl == c0.cl && c.cm_c4 == c0.cm_c4, "shape %d", shape);
    }
    /* and the smooth map is continuous at zero: 1e-9 deg moves Cl by O(1e-9 * dCl/dd) */
    saw_section_options o = base;
    o.tef_deg = 1e-9, o.lef_deg = 1e-9;
    saw_section_coef c = solve_at("NACA2412", &o, 4);
    cr_assert(fabs(c.cl - c0.cl) < 1e-9 && fabs(c.cm_c4 - c0.cm_c4) < 1e-9);
}

/* Largest |Cp_{j+1} - Cp_j| between neighbouring upper-surface panels with mid-points in
 * [x0, x1], and the minimum Cp there. */
static double cp_jump(const saw_section *s, double alpha_deg, double x0, double x1, double *cpmin)
{
    int np = saw_section_npanels(s);
    double *xm = malloc(np * sizeof *xm), *ym = malloc(np * sizeof *ym),
           *cp = malloc(np * sizeof *cp);
    saw_section_cp(s, alpha_deg * DEG, xm, ym, cp);
    double jump = 0;
    *cpmin = INFINITY;
    for (int j = 0; j + 1 < np / 2; j++) { /* upper surface: TE to LE */
        if (xm[j] < x0 || xm[j] > x1)
            continue;
        jump = fmax(jump, fabs(cp[j + 1] - cp[j]));
        *cpmin = fmin(*cpmin, cp[j]);
    }
    free(xm), free(ym), free(cp);
    return jump;
}

Test(section, smooth_surface_has_no_hinge_spike)
{
    /* 10 deg TE down on NACA 0012 at 2 deg. The hinged surface's convex corner at x_h on the
     * upper surface is a log singularity of the exact flow: its suction peak deepens by a
     * constant per doubling of N (measured -1.10, -1.22, -1.34 at N = 160, 320, 640) and
     * neighbouring panels' Cp differ by ~0.4 there. The smooth surface has continuous slope:
     * its minimum Cp near the hinge is converged (-0.804, -0.805, -0.806) and the largest
     * panel-to-panel change falls with N (0.057, 0.037, 0.027). Asserted within 0.05 c of
     * the hinge, N = 160 -> 320: hinged peak deepens by > 0.06 and jumps > 0.3; smooth peak
     * moves < 0.01, its jump shrinks and stays < 0.1 of the hinged one. */
    saw_airfoil af = load("NACA0012");
    double jump[2][2], cpmin[2][2]; /* [shape][N] */
    for (int shape = 0; shape < 2; shape++) {
        for (int l = 0; l < 2; l++) {
            saw_section_options o = opts(l ? 320 : 160);
            o.tef_deg = 10;
            o.te_shape = shape;
            saw_section *s = make(&af, &o);
            jump[shape][l] = cp_jump(s, 2, 0.70, 0.80, &cpmin[shape][l]);
            saw_section_free(s);
        }
    }
    const int S = SAW_SECTION_SMOOTH, H = SAW_SECTION_HINGED;
    cr_assert(cpmin[H][1] < cpmin[H][0] - 0.06, "hinged peak %g -> %g", cpmin[H][0], cpmin[H][1]);
    cr_assert(jump[H][0] > 0.3 && jump[H][1] > 0.3, "hinged jumps %g %g", jump[H][0], jump[H][1]);
    cr_assert(fabs(cpmin[S][1] - cpmin[S][0]) < 0.01, "smooth peak %g -> %g", cpmin[S][0],
              cpmin[S][1]);
    cr_assert(jump[S][1] < jump[S][0] && jump[S][1] < 0.1 * jump[H][1], "smooth jumps %g %g",
              jump[S][0], jump[S][1]);
    saw_airfoil_free(&af);
}

/* Reuse of influence coefficients (saw_section_create_reuse): a section whose panel matrix
 * copies the entries of the nodes a deflection does not move equals the one assembled from
 * scratch bit for bit -- geometry, unit solutions and every coefficient -- whether it reuses
 * the clean geometry's matrix or a deflected one's (the central-difference partners of
 * aero.c), for smooth and hinged surfaces (whose node count differs: no reuse) and a
 * reference of another panel count (ignored). */
static void assert_same_section(const saw_section *a, const saw_section *b)
{
    int n = saw_section_npanels(a);
    cr_assert_eq(n, saw_section_npanels(b));
    cr_assert(memcmp(saw_section_x(a), saw_section_x(b), (size_t)(n + 1) * sizeof(double)) == 0);
    cr_assert(memcmp(saw_section_y(a), saw_section_y(b), (size_t)(n + 1) * sizeof(double)) == 0);
    double cpa[400], cpb[400];
    cr_assert(n + 1 <= 400);
    for (double al = -8.0; al <= 8.0; al += 4.0) {
        saw_section_cp_nodes(a, al * DEG, cpa);
        saw_section_cp_nodes(b, al * DEG, cpb);
        cr_assert(memcmp(cpa, cpb, (size_t)(n + 1) * sizeof(double)) == 0, "Cp differs at %g deg",
                  al);
        saw_section_coef ca = coef_of(a, al, 0.3), cb = coef_of(b, al, 0.3);
        cr_assert(memcmp(&ca, &cb, sizeof ca) == 0, "coefficients differ at %g deg", al);
    }
}

Test(section, reused_influence_coefficients_equal_a_fresh_assembly_exactly)
{
    saw_airfoil af = load("NACA2412");
    saw_error e;
    for (int shape = 0; shape < 2; shape++) {
        saw_section_options o = opts(160);
        o.te_shape = o.le_shape = shape;
        saw_section_ref *clean = NULL, *own = NULL, *other = NULL;
        cr_assert_eq(saw_section_ref_create(&clean, &af, &o, NULL, &e), SAW_OK, "%s", e.msg);
        saw_section_options o80 = o;
        o80.panels = 80;
        cr_assert_eq(saw_section_ref_create(&other, &af, &o80, NULL, &e), SAW_OK, "%s", e.msg);
        const double te[4] = {0.0, 7.5, 0.0, -4.25}, le[4] = {0.0, 0.0, -6.0, 3.5};
        for (int k = 0; k < 4; k++) {
            o.tef_deg = te[k];
            o.lef_deg = le[k];
            saw_section *fresh = make(&af, &o), *re = NULL, *part = NULL, *part_fresh;
            cr_assert_eq(saw_section_create_reuse(&re, &af, &o, clean, &own, &e), SAW_OK, "%s",
                         e.msg);
            assert_same_section(fresh, re);
            saw_section_free(re);
            cr_assert_eq(saw_section_create_reuse(&re, &af, &o, other, NULL, &e), SAW_OK, "%s",
                         e.msg);
            assert_same_section(fresh, re);
            /* partners at +-0.5 deg of either surface from the deflected geometry's matrix */
            for (int p = 0; p < 4; p++) {
                saw_section_options op = o;
                op.tef_deg += p == 0 ? 0.5 : p == 1 ? -0.5 : 0.0;
                op.lef_deg += p == 2 ? 0.5 : p == 3 ? -0.5 : 0.0;
                part_fresh = make(&af, &op);
                cr_assert_eq(saw_section_create_reuse(&part, &af, &op, own, NULL, &e), SAW_OK, "%s",
                             e.msg);
                assert_same_section(part_fresh, part);
                saw_section_free(part);
                saw_section_free(part_fresh);
            }
            saw_section_free(re);
            saw_section_free(fresh);
            saw_section_ref_free(own);
            own = NULL;
        }
        saw_section_ref_free(clean);
        saw_section_ref_free(other);
    }
    saw_airfoil_free(&af);
}

/* Several references (saw_section_create_refs), as the aeroelastic solver's chains of
 * geometries use them: one sharing the TE surface's deflection, one sharing the LE's, so
 * that only the entries coupling the two moved surfaces are computed; the section equals
 * the fresh one bit for bit, in either order of the references, with a NULL or a foreign
 * (other panel count) one among them; and saw_section_copy is the section bit for bit. */
Test(section, several_references_equal_a_fresh_assembly_exactly)
{
    saw_airfoil af = load("NACA2412");
    saw_error e;
    for (int shape = 0; shape < 2; shape++) {
        saw_section_options o = opts(160), o80 = opts(80);
        o.te_shape = o.le_shape = shape;
        o80.te_shape = o80.le_shape = shape;
        const double te[3] = {3.0, -7.5, 0.5}, le[3] = {-4.0, 6.0, 2.0};
        for (int k = 0; k < 3; k++) {
            saw_section_options ot = o, ol = o, ob = o;
            ot.tef_deg = te[k], ot.lef_deg = le[k] - 2.0; /* the same TE deflection */
            ol.tef_deg = te[k] - 1.0, ol.lef_deg = le[k]; /* the same LE deflection */
            ob.tef_deg = te[k], ob.lef_deg = le[k];
            o80.tef_deg = te[k];
            saw_section_ref *rt = NULL, *rl = NULL, *r80 = NULL;
            cr_assert_eq(saw_section_ref_create(&rt, &af, &ot, NULL, &e), SAW_OK, "%s", e.msg);
            cr_assert_eq(saw_section_ref_create(&rl, &af, &ol, NULL, &e), SAW_OK, "%s", e.msg);
            cr_assert_eq(saw_section_ref_create(&r80, &af, &o80, NULL, &e), SAW_OK, "%s", e.msg);
            saw_section *fresh = make(&af, &ob);
            const saw_section_ref *orders[3][4] = {
                {rt, rl, NULL, NULL}, {rl, NULL, r80, rt}, {r80, rt, rl, NULL}};
            for (int q = 0; q < 3; q++) {
                saw_section *re = NULL, *copy = NULL;
                cr_assert_eq(saw_section_create_refs(&re, &af, &ob, orders[q], 4, NULL, &e), SAW_OK,
                             "%s", e.msg);
                assert_same_section(fresh, re);
                cr_assert_eq(saw_section_copy(&copy, re, &e), SAW_OK, "%s", e.msg);
                saw_section_free(re);
                assert_same_section(fresh, copy);
                saw_section_free(copy);
            }
            saw_section_free(fresh);
            saw_section_ref_free(rt);
            saw_section_ref_free(rl);
            saw_section_ref_free(r80);
        }
    }
    saw_airfoil_free(&af);
}

/* ------------------------------------------------------------------ superposition, derivatives */

Test(section, superposition_equals_a_fresh_solve)
{
    /* Cl, Cm and their alpha-derivatives from the cached unit solutions equal a new
     * assembly + factorization + solve at that alpha, to round-off (1e-11 allows for the
     * condition number ~1e3 of the system times eps times the sums). */
    saw_airfoil af = load("NACA23012");
    saw_section_options o = opts(160);
    o.tef_deg = 8, o.lef_deg = 5, o.te_shape = SAW_SECTION_HINGED;
    saw_section *s = make(&af, &o);
    const double alphas[] = {-12, -1, 0, 3.7, 17};
    for (int i = 0; i < 5; i++) {
        saw_section_coef a, b;
        saw_error e;
        saw_section_eval(s, alphas[i] * DEG, 0.35, &a);
        cr_assert_eq(saw_section_eval_direct(s, alphas[i] * DEG, 0.35, &b, &e), SAW_OK);
        cr_assert(fabs(a.cl - b.cl) < 1e-11, "alpha %g: cl %.16g %.16g", alphas[i], a.cl, b.cl);
        cr_assert(fabs(a.cl_a - b.cl_a) < 1e-10);
        cr_assert(fabs(a.cm_c4 - b.cm_c4) < 1e-11, "alpha %g: cm %.16g %.16g", alphas[i], a.cm_c4,
                  b.cm_c4);
        cr_assert(fabs(a.cm_ref - b.cm_ref) < 1e-11);
        cr_assert(fabs(a.cm_ref_a - b.cm_ref_a) < 1e-10);
    }
    saw_section_free(s);
    saw_airfoil_free(&af);
}

Test(section, alpha_derivatives_are_exact)
{
    /* cl_a and cm_ref_a against central differences (h = 1e-4 rad: truncation ~1e-9) */
    saw_airfoil af = load("NACA4412");
    saw_section_options o = opts(120);
    o.tef_deg = -6;
    saw_section *s = make(&af, &o);
    for (double a = -0.2; a < 0.3; a += 0.1) {
        saw_section_coef c, p, m;
        double h = 1e-4;
        saw_section_eval(s, a, 0.4, &c);
        saw_section_eval(s, a + h, 0.4, &p);
        saw_section_eval(s, a - h, 0.4, &m);
        cr_assert_float_eq(c.cl_a, (p.cl - m.cl) / (2 * h), 1e-7);
        cr_assert_float_eq(c.cm_ref_a, (p.cm_ref - m.cm_ref) / (2 * h), 1e-7);
    }
    saw_section_free(s);
    saw_airfoil_free(&af);
}

Test(section, moment_reference_and_aerodynamic_centre)
{
    /* Cm about x_ref = Cm_c4 + (x_ref - 1/4) C_N with C_N ~ Cl cos a (inviscid, no drag):
     * moving the reference aft of the lift makes the moment nose-up. About the a.c.,
     * dCm/da = 0 at a = 0. */
    saw_airfoil af = load("NACA2412");
    saw_section_options o = opts(160);
    saw_section *s = make(&af, &o);
    saw_section_coef c = coef_of(s, 5, 0.25), r = coef_of(s, 5, 0.5);
    cr_assert_eq(c.cm_c4, c.cm_ref);
    cr_assert_float_eq(r.cm_ref - r.cm_c4, 0.25 * c.cl * cos(5 * DEG), 0.01 * 0.25 * c.cl);
    double ac = saw_section_ac(s);
    cr_assert(ac > 0.24 && ac < 0.28, "a.c. %g", ac);
    cr_assert(fabs(coef_of(s, 0, ac).cm_ref_a) < 1e-12);
    saw_section_free(s);
    saw_airfoil_free(&af);
}

Test(section, eval_is_thread_safe_read_only)
{
    /* concurrent evaluations of one section equal serial ones (no hidden mutation) */
    saw_airfoil af = load("NACA0012");
    saw_section_options o = opts(100);
    saw_section *s = make(&af, &o);
    double serial[64], par[64];
    for (int i = 0; i < 64; i++)
        serial[i] = coef_of(s, i * 0.25, 0.3).cm_ref;
#pragma omp parallel for num_threads(4)
    for (int i = 0; i < 64; i++)
        par[i] = coef_of(s, i * 0.25, 0.3).cm_ref;
    for (int i = 0; i < 64; i++)
        cr_assert_eq(serial[i], par[i]);
    saw_section_free(s);
    saw_airfoil_free(&af);
}

Test(section, create_is_reentrant)
{
    /* sections built concurrently (as the aero model prepares them) equal serial builds */
    saw_airfoil af = load("NACA2412");
    double serial[8], par[8];
    for (int pass = 0; pass < 2; pass++) {
        double *out = pass ? par : serial;
#pragma omp parallel for num_threads(pass ? 4 : 1)
        for (int k = 0; k < 8; k++) {
            saw_section_options o = opts(100);
            o.tef_deg = k - 3.0, o.lef_deg = 3.0 - k, o.te_shape = k % 2;
            saw_section *s = NULL;
            saw_error e;
            out[k] =
                saw_section_create(&s, &af, &o, &e) == SAW_OK ? coef_of(s, 2, 0.3).cm_ref : NAN;
            saw_section_free(s);
        }
    }
    for (int k = 0; k < 8; k++)
        cr_assert(serial[k] == par[k], "section %d: %.17g vs %.17g", k, serial[k], par[k]);
    saw_airfoil_free(&af);
}

/* ------------------------------------------------------------------ deflected geometry */

/* Largest turning angle [rad] between neighbouring panels at nodes with |x - xc| < w. */
static double max_turn(const saw_section *s, double xc, double w)
{
    const double *x = saw_section_x(s), *y = saw_section_y(s);
    int n = saw_section_npanels(s);
    double turn = 0;
    for (int i = 1; i < n; i++) {
        if (fabs(x[i] - xc) >= w)
            continue;
        double a1 = atan2(y[i] - y[i - 1], x[i] - x[i - 1]),
               a2 = atan2(y[i + 1] - y[i], x[i + 1] - x[i]);
        turn = fmax(turn, fabs(remainder(a2 - a1, 2 * PI)));
    }
    return turn;
}

Test(section, smooth_and_hinged_surfaces_share_the_deflection_definition)
{
    /* NACA 0012 (camber line = chord): both shapes put the TE at the rigid rotation of
     * (1, 0) about (x_h, 0) by d, and the LE at the rigid rotation of (0, 0) -- the
     * definition of d. Slope continuity: on a smooth contour the turning between
     * neighbouring panels is O(panel length), so it halves when N doubles; at a kink it
     * stays the kink angle (~d for the hinged surface). Asserted near both hinges: smooth
     * ratio (N = 401 / N = 201) < 0.7; hinged ratio > 0.8 and turning > 0.4 d. */
    saw_airfoil af = load("NACA0012");
    double d = 12 * DEG, dl = 9 * DEG, turn[2][2][2]; /* [shape][N][te/le] */
    for (int shape = 0; shape < 2; shape++) {
        for (int l = 0; l < 2; l++) {
            saw_section_options o = opts(l ? 401 : 201); /* odd: a node at the LE */
            o.tef_deg = 12, o.lef_deg = 9, o.te_shape = o.le_shape = shape;
            saw_section *s = make(&af, &o);
            const double *x = saw_section_x(s), *y = saw_section_y(s);
            int n = saw_section_npanels(s);
            double xh = 0.75, E = 0.25, xl = 0.15;
            cr_assert_float_eq(x[0], xh + E * cos(d), 1e-12);
            cr_assert_float_eq(y[0], -E * sin(d), 1e-12);
            cr_assert_float_eq(x[n], x[0], 1e-15);
            cr_assert_float_eq(y[n], y[0], 1e-15);
            /* the LE node (0, 0) maps to (x_l - x_l cos dl, -x_l sin dl) */
            double best = INFINITY;
            for (int i = 0; i <= n; i++)
                best = fmin(best, hypot(x[i] - (xl - xl * cos(dl)), y[i] + xl * sin(dl)));
            cr_assert(best < 1e-12, "shape %d: no node at the rotated LE (%g)", shape, best);
            turn[shape][l][0] = max_turn(s, 0.75, 0.03);
            turn[shape][l][1] = max_turn(s, 0.15, 0.03);
            saw_section_free(s);
        }
    }
    for (int k = 0; k < 2; k++) {
        double ds = turn[SAW_SECTION_SMOOTH][1][k] / turn[SAW_SECTION_SMOOTH][0][k];
        double dh = turn[SAW_SECTION_HINGED][1][k] / turn[SAW_SECTION_HINGED][0][k];
        cr_assert(ds < 0.7, "%s smooth: turning %g -> %g deg", k ? "LE" : "TE", turn[0][0][k] / DEG,
                  turn[0][1][k] / DEG);
        cr_assert(dh > 0.8 && turn[1][1][k] > 0.4 * (k ? dl : d), "%s hinged: turning %g -> %g deg",
                  k ? "LE" : "TE", turn[1][0][k] / DEG, turn[1][1][k] / DEG);
    }
    saw_airfoil_free(&af);
}

Test(section, both_surfaces_together_superpose_at_small_deflection)
{
    /* linear theory: at small d the loads of TE and LE deflections add (to O(d^2)) */
    saw_section_options o = opts(160);
    saw_section_coef c0 = solve_at("NACA2412", &o, 2);
    o.tef_deg = 1;
    saw_section_coef ct = solve_at("NACA2412", &o, 2);
    o.tef_deg = 0, o.lef_deg = 1;
    saw_section_coef cl = solve_at("NACA2412", &o, 2);
    o.tef_deg = 1;
    saw_section_coef cb = solve_at("NACA2412", &o, 2);
    double lin = ct.cl + cl.cl - c0.cl;
    cr_assert(fabs(cb.cl - lin) < 0.02 * fabs(ct.cl - c0.cl), "both %g sum %g", cb.cl, lin);
}

Test(section, pressure_lift_equals_circulation_lift)
{
    /* Cl from Kutta-Joukowski (what eval returns) and from integrating the surface Cp agree
     * to the discretisation error -- also at hinge corners, large deflections and the tiny
     * TE panels of a dense point set, where a spurious TE vortex mode would show up in Cp
     * (~g^2) first (the Neumann variant tried first was off by 50% on case 1). Tolerance
     * 2%: the trapezoid rule on the log-singular Cp of a 45-deg corner (case 1: 1.5%). */
    const struct {
        const char *spec;
        int panels, shape;
        double tef, lef;
    } cases[] = {{"NACA0006", 160, SAW_SECTION_HINGED, 30, 30},
                 {"NACA2412", 0, SAW_SECTION_HINGED, 0, 45},
                 {"NACA2412", 0, SAW_SECTION_SMOOTH, -20, 10},
                 {"NACA0012-blunt", 80, SAW_SECTION_HINGED, 15, -15}};
    for (int k = 0; k < 4; k++) {
        saw_airfoil af = load(cases[k].spec);
        saw_section_options o = opts(cases[k].panels);
        o.te_shape = o.le_shape = cases[k].shape;
        o.tef_deg = cases[k].tef, o.lef_deg = cases[k].lef;
        saw_section *s = make(&af, &o);
        int n = saw_section_npanels(s);
        const double *x = saw_section_x(s), *y = saw_section_y(s);
        double *cp = malloc((n + 1) * sizeof *cp), al = 3 * DEG, cn = 0, ca = 0;
        saw_section_cp_nodes(s, al, cp);
        for (int j = 0; j < n; j++) {
            double f = 0.5 * (cp[j] + cp[j + 1]);
            cn += f * (x[j + 1] - x[j]);
            ca -= f * (y[j + 1] - y[j]);
        }
        double clp = cn * cos(al) - ca * sin(al), cl = coef_of(s, 3, 0.25).cl;
        cr_assert(fabs(clp - cl) < 0.02 * fabs(cl), "%s case %d: Cl %g, from Cp %g", cases[k].spec,
                  k, cl, clp);
        free(cp);
        saw_section_free(s);
        saw_airfoil_free(&af);
    }
}

Test(section, deflection_that_folds_the_contour_is_refused)
{
    /* A section 60% thick at 90% chord: bending its last 10% by 45 deg (curvature
     * 2 sin d / E = 14 per chord) folds the lower-side offset (0.1 > 1/14): SAW_E_DOMAIN,
     * not a silently tangled contour. The same section undeflected is fine. */
    int ns = 100;
    saw_airfoil af = {0};
    af.n = 2 * ns - 1;
    af.x = malloc(af.n * sizeof *af.x);
    af.y = malloc(af.n * sizeof *af.y);
    for (int k = 0; k < ns; k++) {
        double x = 0.5 * (1 - cos(PI * k / (ns - 1))), yt = 0.3 * sqrt(sin(PI * x));
        af.x[ns - 1 - k] = x, af.y[ns - 1 - k] = yt;
        af.x[ns - 1 + k] = x, af.y[ns - 1 + k] = -yt;
    }
    snprintf(af.name, sizeof af.name, "blob");
    saw_section_options o = opts(160);
    saw_section *s = make(&af, &o);
    saw_section_free(s);
    o.tef_deg = 45, o.te_hinge_xc = 0.9;
    saw_error e;
    s = NULL;
    int rc = saw_section_create(&s, &af, &o, &e);
    cr_assert_eq(rc, SAW_E_DOMAIN, "rc %d: %s", rc, e.msg);
    cr_assert_null(s);
    cr_assert(strstr(e.msg, "deflected"), "%s", e.msg);
    saw_airfoil_free(&af);
}

/* ------------------------------------------------------------------ bad input */

static void refused(const char *file, int code, const char *needle)
{
    saw_airfoil af;
    saw_error e;
    saw_error_clear(&e);
    int rc = saw_airfoil_load(&af, file, &e);
    cr_assert_eq(rc, code, "%s: rc %d (%s)", file, rc, e.msg);
    cr_assert(strstr(e.msg, needle), "%s: message '%s' lacks '%s'", file, e.msg, needle);
    cr_assert(strncmp(e.msg, file, strlen(file)) == 0, "message '%s' does not start with the file",
              e.msg);
}

Test(section, bad_dat_files_are_refused_with_line_and_reason)
{
    refused(DATA "bad_few.dat", SAW_E_INVAL, ":6: too few points: 5");
    refused(DATA "bad_empty.dat", SAW_E_INVAL, ":1: too few points: 0");
    refused(DATA "bad_nonnumber.dat", SAW_E_INVAL, ":12: expected two numbers");
    refused(DATA "bad_open.dat", SAW_E_INVAL, ":62: not a closed contour");
    refused(DATA "bad_order.dat", SAW_E_INVAL, ":23: points out of order");
    refused(DATA "bad_clockwise.dat", SAW_E_INVAL, "clockwise");
    refused(DATA "bad_cross.dat", SAW_E_INVAL, "contour crosses itself");
    refused(DATA "bad_lednicer.dat", SAW_E_INVAL, ":2: point counts");
    refused(DATA "bad_duplicate.dat", SAW_E_INVAL, ":33: repeats the previous point");
    refused(DATA "no_such_file.dat", SAW_E_IO, "cannot open");
}

Test(section, bad_naca_designations_are_refused)
{
    saw_airfoil af;
    saw_error e;
    cr_assert_eq(saw_airfoil_naca(&af, "0000", 0, 50, &e), SAW_E_INVAL);
    cr_assert(strstr(e.msg, "thickness"));
    cr_assert_eq(saw_airfoil_naca(&af, "2012", 0, 50, &e), SAW_E_INVAL); /* camber, no position */
    cr_assert_eq(saw_airfoil_naca(&af, "26012", 0, 50, &e), SAW_E_INVAL);
    cr_assert_eq(saw_airfoil_naca(&af, "21112", 0, 50, &e), SAW_E_INVAL); /* no reflexed 211 */
    cr_assert_eq(saw_airfoil_naca(&af, "123", 0, 50, &e), SAW_E_INVAL);
    cr_assert(strstr(e.msg, "4 or 5 digits"));
}

Test(section, bad_options_are_refused_before_any_work)
{
    saw_airfoil af = load("NACA0012");
    saw_section *s = (saw_section *)&af; /* must be reset to NULL */
    saw_error e;
    struct {
        const char *field;
        saw_section_options o;
    } cases[8];
    for (int i = 0; i < 8; i++)
        saw_section_options_default(&cases[i].o);
    cases[0].field = "tef_deg", cases[0].o.tef_deg = 50;
    cases[1].field = "lef_deg", cases[1].o.lef_deg = NAN;
    cases[2].field = "te_hinge_xc", cases[2].o.te_hinge_xc = 1.2;
    cases[3].field = "le_hinge_xc", cases[3].o.le_hinge_xc = 0.8;
    cases[4].field = "panels", cases[4].o.panels = 5;
    cases[5].field = "te_shape", cases[5].o.te_shape = 7;
    cases[6].field = "le_shape", cases[6].o.le_shape = -1;
    cases[7].field = "panels", cases[7].o.panels = -3;
    for (int i = 0; i < 8; i++) {
        cr_assert_eq(saw_section_create(&s, &af, &cases[i].o, &e), SAW_E_INVAL, "case %d", i);
        cr_assert_null(s);
        cr_assert(strstr(e.msg, cases[i].field), "case %d: '%s'", i, e.msg);
    }
    saw_airfoil_free(&af);
}

/* ------------------------------------------------------------------ the command */

static int run(const char *args, char *out, size_t cap)
{
    return run_capture(out, cap, "%s/saw-gen section %s 2>&1", bin(), args);
}

Test(section, command_rows_json_cp_and_errors)
{
    static char out[1 << 16];
    cr_assert_eq(run("--airfoil NACA2412 --alpha-deg -2:2:4 --moment-xc 0.4", out, sizeof out), 0,
                 "%s", out);
    int rows = 0;
    for (char *l = strtok(out, "\n"); l; l = strtok(NULL, "\n"))
        if (l[0] != '#')
            rows++;
    cr_assert_eq(rows, 4);
    /* the command agrees with the library */
    cr_assert_eq(
        run("--airfoil NACA2412 --alpha-deg 4 --tef-deg 5 --shape hinged --json", out, sizeof out),
        0);
    saw_section_options o = opts(160);
    o.tef_deg = 5, o.te_shape = o.le_shape = SAW_SECTION_HINGED;
    saw_section_coef c = solve_at("NACA2412", &o, 4);
    char *p = strstr(out, "\"cl\": ");
    cr_assert(p, "%s", out);
    cr_assert_float_eq(strtod(p + 6, NULL), c.cl, 1e-9);
    cr_assert(strstr(out, "\"rows\""));
    const char *csv = "build/test_section_cp.csv";
    remove(csv);
    char args[256];
    snprintf(args, sizeof args, "--airfoil NACA0012 --panels 80 --alpha-deg 0:5:5 --cp %s", csv);
    cr_assert_eq(run(args, out, sizeof out), 0, "%s", out);
    FILE *f = fopen(csv, "r");
    cr_assert(f);
    int lines = 0;
    char buf[256];
    while (fgets(buf, sizeof buf, f))
        lines++;
    fclose(f);
    cr_assert_eq(lines, 1 + 2 * 79);
    remove(csv);
    /* bad input: exit 2 and one line on stderr */
    const char *bad[] = {"--airfoil " DATA "bad_order.dat",
                         "--tef-deg 60",
                         "--shape bent",
                         "--alpha-deg 0:0:3",
                         "--panels x",
                         "--frobnicate"};
    for (int i = 0; i < 6; i++) {
        cr_assert_eq(run(bad[i], out, sizeof out), 2, "%s: %s", bad[i], out);
        cr_assert(strncmp(out, "saw-gen section: ", 17) == 0, "%s", out);
        cr_assert(strchr(out, '\n') == out + strlen(out) - 1, "not one line: %s", out);
    }
    cr_assert_eq(run("--help", out, sizeof out), 0);
    const char *flags[] = {"--airfoil",   "--panels",      "--alpha-deg",   "--tef-deg",
                           "--lef-deg",   "--te-hinge-xc", "--le-hinge-xc", "--shape",
                           "--moment-xc", "--cp",          "--json"};
    for (int i = 0; i < 11; i++)
        cr_assert(strstr(out, flags[i]), "--help lacks %s", flags[i]);
}
