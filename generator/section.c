/*
 * section.c -- 2-D section aerodynamics (see saw/section.h, docs/theory.md §2).
 *
 * Geometry: the base contour is re-panelled (airfoil.c), then the TE and LE surfaces are
 * deflected by a map of the plane (below), then the linear-vorticity panel method in the
 * stream-function form of XFOIL (Drela, "XFOIL: an analysis and design system for low
 * Reynolds number airfoils", 1989, §2; cf. Katz & Plotkin, "Low-Speed Aerodynamics" §11.4)
 * is factored once:
 *
 *   nodes P_0..P_n (upper TE -> LE -> lower TE, counter-clockwise), panels j = P_j P_{j+1};
 *   vortex strength gamma linear on each panel between nodal values g_j (counter-clockwise
 *   positive); the contour is a streamline, psi(P_i) = Psi_0 at every node, with the
 *   unknown constant Psi_0, and the Kutta condition g_0 + g_n = 0: n + 2 equations. At a
 *   sharp TE the equations of nodes 0 and n coincide; node n's is replaced by zero velocity
 *   along the TE bisector just inside the TE (XFOIL's GGCALC). Factored with
 *   LAPACKE_dgetrf and solved for the freestreams (1, 0) and (0, 1):
 *   g = cos a g0 + sin a g90.
 *
 * (A Neumann version -- zero normal velocity at panel mid-points, K&P §11.4 -- was tried
 * first: it converges at the same order on smooth sections but leaves a nearly free
 * g_0 = -g_n mode at the TE that small TE panels and hinge corners excite, spoiling Cm.)
 *
 * With the stream function constant on the closed contour the flow inside the body is at
 * rest, so the outer surface speed along the contour direction is the local vortex
 * strength: Cp_j = 1 - g_j^2 at the nodes. A blunt (open) TE is left open: its base is not
 * a panel (NACA 0012: the 0.25% c blunt TE and the closed one differ in Cl by 0.16%).
 *
 * Loads (per unit chord, chord = 1, V = 1):
 *   Cl   = 2 Gamma_cw = -2 sum_j l_j (g_j + g_{j+1})/2         Kutta-Joukowski, linear in g
 *   C_N, Cm_LE from the pressure integral, Cp linear between nodes on each panel; they are
 *   quadratic in (cos a, sin a):  Q(a) = cos^2 a Q0 + 2 cos a sin a Q1 + sin^2 a Q2.
 *   Cm about (x_ref, 0) = Cm_LE + x_ref C_N (C_N along body +y; Cm + nose up).
 * So evaluation at any alpha is two trig functions and a dozen multiplications.
 *
 * Control surfaces (docs/theory.md, Conventions: TE > 0 trailing edge down, LE > 0 leading edge
 * down). Local coordinates of a surface with hinge H = (x_h, y_c(x_h)) on the camber line: u = dir
 * (x - x_h) >= 0 along the surface away from the hinge (dir = +1 TE, -1 LE), v = y - y_c(x_h); E =
 * the surface's chord fraction (1 - x_h for TE, x_h for LE). hinged:  (u, v) -> (u cos d + v sin d,
 * -u sin d + v cos d): rigid rotation about H. A node is put exactly at x_h on each surface; at the
 * junction the side that opens is bridged by the straight segment from the hinge node to its
 * rotated image, the side that closes is cut at the crossing of the fixed and rotated surfaces (the
 * classical hinged-flap geometry, as XFOIL's FLAP command) or, where that overlap is thinner than
 * the panels resolve, loses the rotated nodes that fell behind the hinge. smooth:  the
 * chord-parallel reference line v = 0 through H bends into the parabola B(u) = (u, 0) + (u/E)^2 D,
 * D = (E (cos d - 1), -E sin d), whose end (u = E) lands exactly where the rigid rotation puts it
 * and whose slope is continuous (zero change) at the hinge; each point keeps its offset v along the
 * bent line's unit normal N(u): (u, v) -> B(u) + v N(u). So d is precisely the rotation of the
 * hinge -> surface-end chord, identical in the two shapes; the smooth surface's end slope is about
 * 2d. Upper and lower surfaces share one continuous map: no gap, no kink; thickness stays normal to
 *            the bent camber reference (exactly so for a symmetric section).
 *            An offset beyond 90% of the bend radius (the concave side folding) is
 *            refused (SAW_E_DOMAIN), as is any deflected contour that crosses itself or
 *            doubles back.
 * Both maps are the identity for u <= 0, so the two surfaces never interact.
 */
#include "saw/section.h"

#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846
#include "saw/units.h" /* DEG */
#define SECTION_MAX_DEFLECTION_DEG 45.0

struct saw_section {
    int n;            /* panels; n + 1 nodes */
    double *x, *y;    /* [-] deflected nodes, n + 1 each */
    double *g0, *g90; /* [-] nodal vortex strength / V for alpha = 0 and 90 deg, n + 1 */
    double cl0, cl90; /* [-] Cl = cos a cl0 + sin a cl90 (Kutta-Joukowski) */
    double cm[3];     /* [-] Cm about the LE = cos^2 cm0 + 2 cos sin cm1 + sin^2 cm2 */
    double cn[3];     /* [-] normal-force coefficient (body +y), same form */
};

void saw_section_options_default(saw_section_options *o)
{
    *o = (saw_section_options){
        .panels = 160,
        .tef_deg = 0.0,
        .lef_deg = 0.0,
        .te_hinge_xc = 0.75,
        .le_hinge_xc = 0.15,
        .te_shape = SAW_SECTION_SMOOTH,
        .le_shape = SAW_SECTION_SMOOTH,
    };
}

void saw_section_free(saw_section *s)
{
    if (!s)
        return;
    free(s->x);
    free(s);
}

/* ---------------------------------------------------------------- geometry */

/* Growable node list. */
typedef struct pts {
    int n, cap;
    double *x, *y;
} pts;

static int pts_push(pts *p, double x, double y)
{
    if (p->n == p->cap) {
        int cap = p->cap ? 2 * p->cap : 64;
        double *nx = realloc(p->x, (size_t)cap * sizeof *nx);
        if (!nx)
            return SAW_E_NOMEM;
        p->x = nx;
        double *ny = realloc(p->y, (size_t)cap * sizeof *ny);
        if (!ny)
            return SAW_E_NOMEM;
        p->y = ny;
        p->cap = cap;
    }
    p->x[p->n] = x;
    p->y[p->n] = y;
    p->n++;
    return SAW_OK;
}

static void pts_free(pts *p)
{
    free(p->x);
    free(p->y);
    memset(p, 0, sizeof *p);
}

/* y of the node polygon at station x on the upper (upper = 1) or lower surface. */
static double polygon_y(const saw_airfoil *af, double x, int upper)
{
    int ile = saw_airfoil_le_index(af);
    int lo = upper ? 0 : ile, hi = upper ? ile : af->n - 1;
    for (int i = lo; i < hi; i++) {
        double xa = af->x[i], xb = af->x[i + 1];
        if ((xa - x) * (xb - x) <= 0 && xa != xb)
            return af->y[i] + (x - xa) / (xb - xa) * (af->y[i + 1] - af->y[i]);
    }
    return af->y[upper ? 0 : af->n - 1];
}

/* One control surface. */
typedef struct flap {
    double xh, yh; /* [-] hinge point on the camber line */
    double E;      /* [-] chord fraction beyond the hinge */
    int dir;       /* +1 TE (aft of hinge), -1 LE (ahead of hinge) */
    double d;      /* [rad] deflection, > 0 surface end down */
    int shape;     /* SAW_SECTION_SMOOTH or SAW_SECTION_HINGED */
} flap;

/* Map a point by the surface's deflection (identity for u <= 0); returns 1 if moved. */
static int flap_map(const flap *f, double x, double y, double *xo, double *yo)
{
    double u = f->dir * (x - f->xh), v = y - f->yh, up, vp;
    if (!(u > 0)) {
        *xo = x, *yo = y;
        return 0;
    }
    double c = cos(f->d), s = sin(f->d);
    if (f->shape == SAW_SECTION_HINGED) {
        up = u * c + v * s;
        vp = -u * s + v * c;
    } else {
        double Dx = f->E * (c - 1.0), Dy = -f->E * s, sig = u / f->E;
        double Tx = 1.0 + 2.0 * sig * Dx / f->E, Ty = 2.0 * sig * Dy / f->E;
        double Tn = hypot(Tx, Ty);
        up = u + sig * sig * Dx - v * Ty / Tn;
        vp = sig * sig * Dy + v * Tx / Tn;
    }
    *xo = f->xh + f->dir * up;
    *yo = f->yh + vp;
    return 1;
}

/* Local stretch 1 - v kappa(u) of the smooth map at a point (1 for hinged or u <= 0): the
 * parabola's curvature is kappa = 2 Dy / (E^2 |T|^3) (B'' = 2 D / E^2), and an offset v on
 * the concave side beyond the bend radius (1 - v kappa <= 0) would fold the surface. */
static double flap_stretch(const flap *f, double x, double y)
{
    double u = f->dir * (x - f->xh), v = y - f->yh;
    if (!(u > 0) || f->shape == SAW_SECTION_HINGED)
        return 1.0;
    double c = cos(f->d), s = sin(f->d);
    double Dx = f->E * (c - 1.0), Dy = -f->E * s, sig = u / f->E;
    double Tn = hypot(1.0 + 2.0 * sig * Dx / f->E, 2.0 * sig * Dy / f->E);
    return 1.0 - v * 2.0 * Dy / (f->E * f->E * Tn * Tn * Tn);
}

/* Segment intersection parameter: P = a + t (b - a) = c + r (d - c), both in [0, 1]. */
static int seg_intersect(double ax, double ay, double bx, double by, double cx, double cy,
                         double dx, double dy, double *px, double *py)
{
    double ex = bx - ax, ey = by - ay, fx = dx - cx, fy = dy - cy;
    double den = ex * fy - ey * fx;
    if (den == 0.0)
        return 0;
    double t = ((cx - ax) * fy - (cy - ay) * fx) / den;
    double r = ((cx - ax) * ey - (cy - ay) * ex) / den;
    if (t < 0 || t > 1 || r < 0 || r > 1)
        return 0;
    *px = ax + t * ex;
    *py = ay + t * ey;
    return 1;
}

/* Junction of a hinged surface at fixed hinge node k with moved nodes on side d (= +1:
 * k+1, k+2, ...; -1: k-1, ...). Decides which nodes to drop and what to insert:
 * drop[] marks removed nodes; the inserted point goes before node *ins_before. */
static void hinged_junction(const flap *f, const saw_airfoil *af, const double *qx,
                            const double *qy, int k, int d, unsigned char *drop, double *ix,
                            double *iy, int *ins_before)
{
    int m = af->n;
    double hx, hy; /* rotated image of the hinge node itself */
    {
        double u = 0.0, v = af->y[k] - f->yh, c = cos(f->d), s = sin(f->d);
        hx = f->xh + f->dir * (u * c + v * s);
        hy = f->yh + (-u * s + v * c);
    }
    double reach = 2.0 * fabs(af->y[k] - f->yh) + 1e-12;
    /* fixed chain: k, k-d, k-2d, ...; moved chain: H', q_{k+d}, q_{k+2d}, ... */
    int nf = 0, nm = 0, fi[64], mi[64];
    for (int j = k; j >= 0 && j < m && nf < 64; j -= d) {
        fi[nf++] = j;
        if (hypot(af->x[j] - f->xh, af->y[j] - f->yh) > reach && nf > 1)
            break;
    }
    mi[nm++] = -1; /* H' */
    for (int j = k + d; j >= 0 && j < m && nm < 64; j += d) {
        mi[nm++] = j;
        if (hypot(qx[j] - f->xh, qy[j] - f->yh) > reach && nm > 2)
            break;
    }
    /* The side where the hinge node's image lies beyond the hinge (u' > 0) opens; the
     * other closes: there the rotated surface dives under the fixed one. */
    double vk = af->y[k] - f->yh;
    int closing = vk * sin(f->d) < 0;
    if (!closing) { /* bridge hinge node -> its image */
        *ix = hx, *iy = hy;
        *ins_before = d > 0 ? k + 1 : k;
        return;
    }
    int best_a = -1, best_b = -1;
    double bx = 0, by = 0;
    for (int sum = 0; sum <= (nf - 2) + (nm - 2) && best_a < 0; sum++) {
        for (int a = 0; a <= nf - 2 && best_a < 0; a++) {
            int b = sum - a;
            if (b < 0 || b > nm - 2)
                continue;
            double ax = af->x[fi[a]], ay = af->y[fi[a]];
            double a2x = af->x[fi[a + 1]], a2y = af->y[fi[a + 1]];
            double cx = mi[b] < 0 ? hx : qx[mi[b]], cy = mi[b] < 0 ? hy : qy[mi[b]];
            double dx = qx[mi[b + 1]], dy = qy[mi[b + 1]];
            if (seg_intersect(ax, ay, a2x, a2y, cx, cy, dx, dy, &bx, &by))
                best_a = a, best_b = b;
        }
    }
    if (best_a < 0) {
        /* The overlap is thinner than the panels resolve (the chords miss each other):
         * drop the rotated nodes that fell on the fixed side (u' <= 0) and join the hinge
         * node to the first rotated node beyond it. No point is inserted. */
        *ins_before = -1;
        for (int b = 1; b < nm; b++) {
            int j = mi[b];
            if (f->dir * (qx[j] - f->xh) > 0)
                break;
            drop[j] = 1;
        }
        return;
    }
    /* the side that closes: fixed nodes fi[0..a] and moved nodes mi[1..b] lie beyond the
     * crossing; replace them by the crossing point */
    int lo = m, hi = -1;
    for (int a = 0; a <= best_a; a++) {
        drop[fi[a]] = 1;
        lo = fi[a] < lo ? fi[a] : lo;
        hi = fi[a] > hi ? fi[a] : hi;
    }
    for (int b = 1; b <= best_b; b++) {
        drop[mi[b]] = 1;
        lo = mi[b] < lo ? mi[b] : lo;
        hi = mi[b] > hi ? mi[b] : hi;
    }
    *ix = bx, *iy = by;
    *ins_before = hi + 1;
}

/* Deflect the surfaces of af (already re-panelled with hinge nodes if hinged) into out. */
static int deflect(const saw_airfoil *af, const flap *fl, int nfl, pts *out, saw_error *err)
{
    int m = af->n, rc = SAW_OK;
    double *qx = malloc((size_t)m * sizeof *qx), *qy = malloc((size_t)m * sizeof *qy);
    unsigned char *drop = calloc((size_t)m + 1, 1);
    /* at most two insertions per surface */
    int ins_at[8];
    double ins_x[8], ins_y[8];
    int nins = 0;
    if (!qx || !qy || !drop) {
        rc = saw_error_set(err, SAW_E_NOMEM, "section: out of memory");
        goto done;
    }
    for (int i = 0; i < m && rc == SAW_OK; i++) {
        qx[i] = af->x[i], qy[i] = af->y[i];
        for (int k = 0; k < nfl; k++) {
            double J = flap_stretch(&fl[k], af->x[i], af->y[i]);
            if (J < 0.1) { /* within 10% of folding: refuse rather than tangle */
                rc = saw_error_set(err, SAW_E_DOMAIN,
                                   "%s: deflected %s surface folds: the contour at x/c = %.4f lies "
                                   "%.3g c from the hinge line, beyond 90%% of the bend radius; "
                                   "use a smaller deflection or a longer surface",
                                   af->name, fl[k].dir > 0 ? "TE" : "LE", af->x[i],
                                   fabs(af->y[i] - fl[k].yh));
                break;
            }
            if (flap_map(&fl[k], af->x[i], af->y[i], &qx[i], &qy[i]))
                break;
        }
    }
    if (rc)
        goto done;
    for (int k = 0; k < nfl; k++) {
        if (fl[k].shape != SAW_SECTION_HINGED)
            continue;
        /* junctions: a fixed node exactly at the hinge next to a moved node */
        for (int i = 0; i < m; i++) {
            if (af->x[i] != fl[k].xh)
                continue;
            for (int d = -1; d <= 1; d += 2) {
                int j = i + d;
                if (j < 0 || j >= m || !(fl[k].dir * (af->x[j] - fl[k].xh) > 0))
                    continue;
                if (nins == 8) { /* two sides of two surfaces at most: an internal invariant */
                    rc = saw_error_set(err, SAW_E_DOMAIN, "%s: more than 8 hinge junctions",
                                       af->name);
                    goto done;
                }
                hinged_junction(&fl[k], af, qx, qy, i, d, drop, &ins_x[nins], &ins_y[nins],
                                &ins_at[nins]);
                nins++;
            }
        }
    }
    for (int i = 0; i <= m && rc == SAW_OK; i++) {
        for (int k = 0; k < nins; k++)
            if (ins_at[k] == i && pts_push(out, ins_x[k], ins_y[k]))
                rc = saw_error_set(err, SAW_E_NOMEM, "section: out of memory");
        if (i < m && !drop[i] && pts_push(out, qx[i], qy[i]))
            rc = saw_error_set(err, SAW_E_NOMEM, "section: out of memory");
    }
done:
    free(qx);
    free(qy);
    free(drop);
    return rc;
}

/* ---------------------------------------------------------------- panel method */

/* Normal velocity at (px, py) along (nx, ny) induced by panel A B with linear vortex
 * strength ga at A, gb at B (counter-clockwise positive): v.n = ca ga + cb gb.
 * Local frame x along t = (B - A)/l, z along t rotated +90 deg; with
 * Theta = atan2(z, x - l) - atan2(z, x), L = ln(r1/r2) (K&P eqs. 10.72-10.73 in closed form):
 *   u_a = -[Theta - (x Theta - z L)/l] / 2pi,  u_b = -(x Theta - z L) / (2 pi l)
 *   w_a =  [L - (x L - l + z Theta)/l] / 2pi,  w_b =  (x L - l + z Theta) / (2 pi l)
 * (px, py) must not lie on the panel. */
static void panel_coef(double ax, double ay, double bx, double by, double px, double py, double nx,
                       double ny, double *ca, double *cb)
{
    double l = hypot(bx - ax, by - ay), tx = (bx - ax) / l, ty = (by - ay) / l;
    double rx = px - ax, ry = py - ay;
    double x = rx * tx + ry * ty, z = -rx * ty + ry * tx;
    double r1 = hypot(rx, ry), r2 = hypot(px - bx, py - by);
    double L = log(r1 / r2), Th = atan2(z, x - l) - atan2(z, x);
    double inv = 1.0 / (2.0 * PI);
    double ub = -(x * Th - z * L) / l * inv, ua = -Th * inv - ub;
    double wb = (x * L - l + z * Th) / l * inv, wa = L * inv - wb;
    /* global velocity = u t + w (-ty, tx) */
    double tn = tx * nx + ty * ny, zn = -ty * nx + tx * ny;
    *ca = ua * tn + wa * zn;
    *cb = ub * tn + wb * zn;
}

/* The TE: sharp when its gap is below 1e-4 chord (then nodes 0 and n give the same
 * stream-function equation, and row n is replaced, as in XFOIL's GGCALC, by zero velocity
 * along the TE bisector at an interior point 0.1 panel inside the TE). */
typedef struct te_info {
    int sharp;
    double px, py; /* interior point on the bisector */
    double bx, by; /* unit bisector, pointing into the body */
} te_info;

static te_info te_geometry(int n, const double *x, const double *y)
{
    te_info t;
    double gap = hypot(x[0] - x[n], y[0] - y[n]);
    double l1 = hypot(x[1] - x[0], y[1] - y[0]), l2 = hypot(x[n - 1] - x[n], y[n - 1] - y[n]);
    double t1x = (x[1] - x[0]) / l1, t1y = (y[1] - y[0]) / l1;
    double t2x = (x[n - 1] - x[n]) / l2, t2y = (y[n - 1] - y[n]) / l2;
    double bx = t1x + t2x, by = t1y + t2y, bl = hypot(bx, by);
    t.sharp = gap < 1e-4;
    t.bx = bx / bl, t.by = by / bl;
    double d = 0.1 * (l1 < l2 ? l1 : l2);
    t.px = 0.5 * (x[0] + x[n]) + d * t.bx;
    t.py = 0.5 * (y[0] + y[n]) + d * t.by;
    return t;
}

/* The reusable part of a section (saw_section_ref, section.h): its nodes and its assembled,
 * unfactored matrix. */
struct saw_section_ref {
    int n;         /* panels */
    int sharp;     /* TE row n is the bisector condition */
    double *x, *y; /* [-] nodes, n + 1 each */
    double *A;     /* (n+2)^2, column-major, as assemble() left it */
};

void saw_section_ref_free(saw_section_ref *r)
{
    if (!r)
        return;
    free(r->x);
    free(r);
}

/* Stream function at (px, py) of panel A B with linear vortex strength ga at A, gb at B
 * (counter-clockwise positive): psi = pa ga + pb gb. From psi = -(1/2pi) int gamma ln r:
 *   I0 = int_0^l ln r = (l - x) ln r2 + x ln r1 - l + z Theta,
 *   I1 = int_0^l xi ln r = x I0 + (r2^2 ln r2 - r1^2 ln r1)/2 - (l^2 - 2 l x)/4,
 *   pa = -(I0 - I1/l) / 2pi,  pb = -(I1/l) / 2pi   (XFOIL's PSILIN, Drela 1989),
 * with the limits r ln r -> 0 at the panel's own end nodes.
 * Evaluated here from the panel's length l and unit tangent (tx, ty),
 * the node's offset (rx, ry) from the panel's start A, and ln r of the node's distance to A
 * (lr1, r1sq = r^2) and to B (lr2, r2sq): the same formulae as XFOIL's PSILIN (see below),
 * with the subtended angle as one atan2:
 * Theta = atan2(z, x - l) - atan2(z, x) = atan2(cross, dot) of (P - A) and (P - B) in the
 * panel frame, i.e. atan2(z l, x (x - l) + z^2), which for z != 0 lies in (-pi, pi) like the
 * difference (both angles of the same half plane). ln r of a node pair is shared by the two
 * panels that meet at the node, so the caller computes it once per pair. */
static inline void panel_psi_fin(double l, double x, double z, double th, double r1sq, double lr1,
                                 double r2sq, double lr2, double *pa, double *pb)
{
    double zTh = z != 0.0 ? z * th : 0.0;
    double I0 = (l - x) * lr2 + x * lr1 - l + zTh;
    double I1 = x * I0 + 0.5 * (r2sq * lr2 - r1sq * lr1) - 0.25 * (l * l - 2 * l * x);
    double inv = 1.0 / (2.0 * PI);
    *pa = -(I0 - I1 / l) * inv;
    *pb = -(I1 / l) * inv;
}

/* ln and atan2 over arrays, the bulk of an assembly: with glibc's vector math library
 * (libmvec, x86-64 SSE2 variants, <= 4 ulp, linked through libm) two at a time, else the
 * scalar functions. Each element's value depends on that element alone (the tail is padded
 * to a full vector), so the same inputs give the same bits wherever they sit in a batch --
 * which the reuse of coefficients (assemble) relies on. Values differ from the scalar
 * functions by round-off only, and not with the thread count. */
#if defined(__x86_64__) && defined(__GLIBC__) &&                                                   \
    (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 35))
#include <emmintrin.h>
__m128d _ZGVbN2v_log(__m128d x);
__m128d _ZGVbN2vv_atan2(__m128d y, __m128d x);
static void batch_log(int m, const double *q, double *out)
{
    int i = 0;
    for (; i + 2 <= m; i += 2)
        _mm_storeu_pd(out + i, _ZGVbN2v_log(_mm_loadu_pd(q + i)));
    if (i < m) {
        double t[2] = {q[i], 1.0}, r[2];
        _mm_storeu_pd(r, _ZGVbN2v_log(_mm_loadu_pd(t)));
        out[i] = r[0];
    }
}
static void batch_atan2(int m, const double *y, const double *x, double *out)
{
    int i = 0;
    for (; i + 2 <= m; i += 2)
        _mm_storeu_pd(out + i, _ZGVbN2vv_atan2(_mm_loadu_pd(y + i), _mm_loadu_pd(x + i)));
    if (i < m) {
        double ty[2] = {y[i], 0.0}, tx[2] = {x[i], 1.0}, r[2];
        _mm_storeu_pd(r, _ZGVbN2vv_atan2(_mm_loadu_pd(ty), _mm_loadu_pd(tx)));
        out[i] = r[0];
    }
}
#else
static void batch_log(int m, const double *q, double *out)
{
    for (int i = 0; i < m; i++)
        out[i] = log(q[i]);
}
static void batch_atan2(int m, const double *y, const double *x, double *out)
{
    for (int i = 0; i < m; i++)
        out[i] = atan2(y[i], x[i]);
}
#endif

/* Assemble the (n+2)^2 column-major system of the stream-function formulation (XFOIL):
 * unknowns g_0..g_n and the body's stream function Psi_0 (column n+1);
 *   rows 0..n:  sum_j psi_ij g_j - Psi_0 = -psi_inf(x_i, y_i)   (the contour a streamline)
 *   row n+1:    g_0 + g_n = 0                                     (Kutta)
 *   sharp TE:   row n := velocity along the TE bisector at the interior point = -V.b.
 * With references (geometries of the same node count, e.g. the undeflected section, the
 * base of a central difference, or a neighbour sharing one surface's deflection), entry
 * (i, k) is copied from the first reference whose node i and nodes k-1, k, k+1 of the two
 * panels meeting at k are bitwise equal to this geometry's: the entry is then the same
 * function of the same inputs (pb of panel k-1 + pa of panel k, in this order, by the same
 * code), so the matrix equals the one assembled from scratch exactly. A control surface
 * deflection moves only the nodes beyond its hinge, so most pairs are reused; with one
 * reference sharing the TE surface's deflection and one sharing the LE's, only the entries
 * coupling a moved TE node with a moved LE node are computed.
 * Returns SAW_OK or SAW_E_NOMEM (scratch). */
static int assemble(int n, const double *x, const double *y, double *A,
                    const saw_section_ref *const *refs_in, int nref_in)
{
    int M = n + 2, N = n + 1;
    te_info te = te_geometry(n, x, y);
    const saw_section_ref *refs[SAW_SECTION_MAX_REFS];
    int nref = 0;
    for (int r = 0; r < nref_in && nref < SAW_SECTION_MAX_REFS; r++)
        if (refs_in[r] && refs_in[r]->n == n)
            refs[nref++] = refs_in[r];
    /* Which entries of a row are computed depends only on the references its node matches
     * (a bit set q of at most SAW_SECTION_MAX_REFS): per set, once, the computed columns
     * (set_cm), and the lists of the nodes whose ln r (kl) and the panels (jl) such a row
     * needs (set_l), so that a row's work is that of its computed entries. */
    const int nset = 1 << nref;
    double *work = malloc((size_t)11 * N * sizeof *work);
    int *set_l = malloc((size_t)nset * 2 * N * sizeof *set_l);
    unsigned char *flags = malloc((size_t)(2 + 2 * SAW_SECTION_MAX_REFS + nset) * N);
    if (!work || !set_l || !flags) {
        free(work), free(set_l), free(flags);
        return SAW_E_NOMEM;
    }
    double *pl = work, *ptx = work + N, *pty = work + 2 * N, *lr = work + 3 * N;
    double *rsq = work + 4 * N, *bq = work + 5 * N, *bl = work + 6 * N, *bx = work + 7 * N;
    double *bz = work + 8 * N, *bY = work + 9 * N, *bX = work + 10 * N;
    /* per set: cm: entry column k computed (no reference has it); pc: panel j evaluated;
     * need: ln r to node k is. Per reference r: same[r]: node k equals r's; cs[r]: entry
     * column k reusable in a row whose node equals r's (both panels at k unchanged) */
    unsigned char *pc = flags, *need = flags + N;
    unsigned char *set_cm = flags + (size_t)(2 + 2 * SAW_SECTION_MAX_REFS) * N;
    unsigned char *same[SAW_SECTION_MAX_REFS], *cs[SAW_SECTION_MAX_REFS];
    for (int r = 0; r < nref; r++) {
        same[r] = flags + (size_t)(2 + 2 * r) * N;
        cs[r] = flags + (size_t)(3 + 2 * r) * N;
        /* bitwise (memcmp, not ==): -0.0 == +0.0, but the copied entries must be those the
         * same bits give */
        for (int k = 0; k <= n; k++)
            same[r][k] = memcmp(&x[k], &refs[r]->x[k], sizeof *x) == 0 &&
                         memcmp(&y[k], &refs[r]->y[k], sizeof *y) == 0;
        for (int k = 0; k <= n; k++)
            cs[r][k] = same[r][k] && (k == 0 || same[r][k - 1]) && (k == n || same[r][k + 1]);
    }
    for (int j = 0; j < n; j++) {
        double l = hypot(x[j + 1] - x[j], y[j + 1] - y[j]);
        pl[j] = l;
        ptx[j] = (x[j + 1] - x[j]) / l;
        pty[j] = (y[j + 1] - y[j]) / l;
    }
    /* rows[r]: row i may copy from reference r (its node is r's, and r's row n is not the
     * bisector condition). The copies column by column (contiguous in column-major
     * storage), each entry from the first reference that has it. */
    unsigned char *rows[SAW_SECTION_MAX_REFS];
    for (int r = 0; r < nref; r++) {
        rows[r] = same[r]; /* same[r] is not needed any more: rewritten in place */
        if (refs[r]->sharp)
            rows[r][n] = 0;
        if (te.sharp)
            rows[r][n] = 0;
    }
    memset(A, 0, (size_t)M * M * sizeof *A);
    for (int k = 0; k <= n; k++) {
        double *Ak = A + (size_t)k * M;
        for (int r = nref - 1; r >= 0; r--) { /* the first reference's copy written last */
            if (!cs[r][k])
                continue;
            const double *Ark = refs[r]->A + (size_t)k * M;
            const unsigned char *ok = rows[r];
            for (int i = 0; i <= n; i++)
                if (ok[i])
                    Ak[i] = Ark[i];
        }
    }
    int set_nk[1 << SAW_SECTION_MAX_REFS], set_nj[1 << SAW_SECTION_MAX_REFS];
    for (int q = 0; q < nset; q++)
        set_nk[q] = -1; /* not made yet */
    for (int i = 0; i <= n; i++) {
        if (i == n && te.sharp)
            continue;
        const double xi = x[i], yi = y[i];
        int q = 0;
        for (int r = 0; r < nref; r++)
            q |= rows[r][i] << r;
        unsigned char *cm = set_cm + (size_t)q * N;
        int *kl = set_l + (size_t)q * 2 * N, *jl = kl + N;
        if (set_nk[q] < 0) {
            memset(cm, 1, (size_t)N);
            for (int r = 0; r < nref; r++) {
                if (!(q >> r & 1))
                    continue;
                const unsigned char *c = cs[r];
                for (int k = 0; k <= n; k++)
                    cm[k] &= (unsigned char)!c[k];
            }
            for (int j = 0; j < n; j++) /* 0/1 flags: | without branches */
                pc[j] = cm[j] | cm[j + 1];
            need[0] = pc[0];
            for (int k = 1; k < n; k++)
                need[k] = pc[k - 1] | pc[k];
            need[n] = pc[n - 1];
            int nk = 0, nj = 0;
            for (int k = 0; k <= n; k++)
                if (need[k])
                    kl[nk++] = k;
            for (int j = 0; j < n; j++)
                if (pc[j])
                    jl[nj++] = j;
            set_nk[q] = nk;
            set_nj[q] = nj;
        }
        if (set_nj[q] == 0)
            continue; /* every entry copied */
        /* ln r and r^2 of the node pairs (i, k) this row needs, each once */
        int m = set_nk[q];
        for (int t = 0; t < m; t++) {
            const int k = kl[t];
            double dx = xi - x[k], dy = yi - y[k], d2 = dx * dx + dy * dy;
            rsq[k] = d2;
            bq[t] = d2 > 0 ? d2 : 1.0;
        }
        batch_log(m, bq, bl);
        for (int t = 0; t < m; t++)
            lr[kl[t]] = rsq[kl[t]] > 0 ? 0.5 * bl[t] : 0.0;
        /* the panels this row needs, in the panel frame: P - A = (x, z); the subtended angle
         * Theta = atan2(z l, x (x - l) + z^2) (see panel_psi_fin) */
        m = set_nj[q];
        for (int t = 0; t < m; t++) {
            const int j = jl[t];
            double rx = xi - x[j], ry = yi - y[j], l = pl[j];
            double px = rx * ptx[j] + ry * pty[j], pz = -rx * pty[j] + ry * ptx[j];
            bx[t] = px;
            bz[t] = pz;
            bY[t] = pz * l;
            bX[t] = px * (px - l) + pz * pz;
        }
        batch_atan2(m, bY, bX, bq);
        for (int t = 0; t < m; t++) {
            const int j = jl[t];
            double pa, pb;
            panel_psi_fin(pl[j], bx[t], bz[t], bq[t], rsq[j], lr[j], rsq[j + 1], lr[j + 1], &pa,
                          &pb);
            if (cm[j])
                A[i + (size_t)j * M] += pa;
            if (cm[j + 1])
                A[i + (size_t)(j + 1) * M] += pb;
        }
    }
    free(work), free(set_l), free(flags);
    for (int i = 0; i <= n; i++)
        A[i + (size_t)(n + 1) * M] = (i == n && te.sharp) ? 0.0 : -1.0;
    if (te.sharp) {
        for (int j = 0; j < n; j++) {
            double ca, cb;
            panel_coef(x[j], y[j], x[j + 1], y[j + 1], te.px, te.py, te.bx, te.by, &ca, &cb);
            A[n + (size_t)j * M] += ca;
            A[n + (size_t)(j + 1) * M] += cb;
        }
    }
    A[(n + 1) + 0 * (size_t)M] = 1.0; /* Kutta: g_0 + g_n = 0 */
    A[(n + 1) + (size_t)n * M] = 1.0;
    return SAW_OK;
}

/* Right-hand side for the freestream (vx, vy): psi_inf = vx y - vy x. */
static void rhs(int n, const double *x, const double *y, double vx, double vy, double *b)
{
    te_info te = te_geometry(n, x, y);
    for (int i = 0; i <= n; i++)
        b[i] = -(vx * y[i] - vy * x[i]);
    if (te.sharp)
        b[n] = -(vx * te.bx + vy * te.by);
    b[n + 1] = 0.0;
}

/* Kutta-Joukowski lift of nodal strengths g: Cl = -2 sum l_j (g_j + g_{j+1}) / 2. */
static double lift(int n, const double *x, const double *y, const double *g)
{
    double circ = 0.0;
    for (int j = 0; j < n; j++)
        circ += 0.5 * (g[j] + g[j + 1]) * hypot(x[j + 1] - x[j], y[j + 1] - y[j]);
    return -2.0 * circ;
}

/* Pressure integral of a nodal Cp field f (linear on each panel): normal force C_N (body
 * +y) and Cm about the origin (+ nose up). dF = -Cp n ds; int r Cp ds exactly for linear
 * r and Cp: l/6 [(2 r_a + r_b) f_a + (r_a + 2 r_b) f_b]; Cm = -(r x F)_z. */
static void pressure(int n, const double *x, const double *y, const double *f, double *cn,
                     double *cm)
{
    double sn = 0.0, sm = 0.0;
    for (int j = 0; j < n; j++) {
        double dx = x[j + 1] - x[j], dy = y[j + 1] - y[j];
        /* outward normal times length: (dy, -dx) */
        double Rx = ((2 * x[j] + x[j + 1]) * f[j] + (x[j] + 2 * x[j + 1]) * f[j + 1]) / 6.0;
        double Ry = ((2 * y[j] + y[j + 1]) * f[j] + (y[j] + 2 * y[j + 1]) * f[j + 1]) / 6.0;
        sn += 0.5 * (f[j] + f[j + 1]) * dx; /* F_y = -favg * (-dx) */
        sm += Rx * (-dx) - Ry * dy;         /* -(Rx F_y - Ry F_x) with F = -(dy, -dx) R */
    }
    *cn = sn;
    *cm = sm;
}

/* Whether any of v[0..m) is a NaN (an unordered comparison), two at a time with SSE2. */
#if defined(__SSE2__)
#include <emmintrin.h>
static int has_nan(const double *v, size_t m)
{
    __m128d acc = _mm_setzero_pd();
    size_t k = 0;
    for (; k + 2 <= m; k += 2) {
        const __m128d a = _mm_loadu_pd(v + k);
        acc = _mm_or_pd(acc, _mm_cmpunord_pd(a, a));
    }
    int bad = _mm_movemask_pd(acc) != 0;
    for (; k < m; k++)
        bad |= v[k] != v[k];
    return bad;
}
#else
static int has_nan(const double *v, size_t m)
{
    int bad = 0;
    for (size_t k = 0; k < m; k++)
        bad |= v[k] != v[k];
    return bad;
}
#endif

/* Factor A (overwritten by its LU) and solve for nrhs right-hand sides in b (N x nrhs). */
static int solve(int N, double *A, double *b, int nrhs, saw_error *err)
{
    lapack_int *ipiv = malloc((size_t)N * sizeof *ipiv);
    if (!ipiv)
        return saw_error_set(err, SAW_E_NOMEM, "section: out of memory");
    /* The _work forms: column-major needs no copy. The plain forms' NaN scans of A and b
     * (~4 % of a section's build at 160 panels, A scanned twice) are replaced by one scan
     * before and one of the solutions after, which report what the scans reported (info -5
     * for A, -8 for b). */
    const size_t NN = (size_t)N * (size_t)N, Nb = (size_t)N * (size_t)nrhs;
    lapack_int info = has_nan(A, NN) ? -5 : has_nan(b, Nb) ? -8 : 0;
    if (info == 0)
        info = LAPACKE_dgetrf_work(LAPACK_COL_MAJOR, N, N, A, N, ipiv);
    if (info == 0)
        info = LAPACKE_dgetrs_work(LAPACK_COL_MAJOR, 'N', N, nrhs, A, N, ipiv, b, N);
    for (size_t k = 0; info == 0 && k < Nb; k++)
        if (b[k] != b[k])
            info = -5; /* a NaN in the factors, which dgetrs's scan of A would have reported */
    free(ipiv);
    if (info != 0)
        return saw_error_set(err, SAW_E_SINGULAR,
                             "section: panel system singular (dgetrf info %d): degenerate geometry",
                             (int)info);
    return SAW_OK;
}

static int check_options(const saw_section_options *o, saw_error *err)
{
    if (!(isfinite(o->tef_deg) && fabs(o->tef_deg) <= SECTION_MAX_DEFLECTION_DEG))
        return saw_error_set(err, SAW_E_INVAL, "tef_deg: must be within +-%g, got %g",
                             SECTION_MAX_DEFLECTION_DEG, o->tef_deg);
    if (!(isfinite(o->lef_deg) && fabs(o->lef_deg) <= SECTION_MAX_DEFLECTION_DEG))
        return saw_error_set(err, SAW_E_INVAL, "lef_deg: must be within +-%g, got %g",
                             SECTION_MAX_DEFLECTION_DEG, o->lef_deg);
    if (!(o->te_hinge_xc > 0.0 && o->te_hinge_xc < 1.0))
        return saw_error_set(err, SAW_E_INVAL, "te_hinge_xc: must be in (0, 1), got %g",
                             o->te_hinge_xc);
    if (!(o->le_hinge_xc > 0.0 && o->le_hinge_xc < o->te_hinge_xc))
        return saw_error_set(err, SAW_E_INVAL,
                             "le_hinge_xc: must be in (0, te_hinge_xc = %g), got %g",
                             o->te_hinge_xc, o->le_hinge_xc);
    if (o->te_shape != SAW_SECTION_SMOOTH && o->te_shape != SAW_SECTION_HINGED)
        return saw_error_set(err, SAW_E_INVAL, "te_shape: must be smooth (0) or hinged (1), got %d",
                             o->te_shape);
    if (o->le_shape != SAW_SECTION_SMOOTH && o->le_shape != SAW_SECTION_HINGED)
        return saw_error_set(err, SAW_E_INVAL, "le_shape: must be smooth (0) or hinged (1), got %d",
                             o->le_shape);
    if (o->panels != 0 && (o->panels < 16 || o->panels > 20000))
        return saw_error_set(err, SAW_E_INVAL,
                             "panels: must be 0 (keep points) or 16..20000, got %d", o->panels);
    return SAW_OK;
}

/* Build the deflected node list (geometry only). */
static int build_geometry(const saw_airfoil *base, const saw_section_options *o, pts *out,
                          saw_error *err)
{
    double xfix[2];
    int nfix = 0;
    int te_on = o->tef_deg != 0.0, le_on = o->lef_deg != 0.0;
    if (te_on && o->te_shape == SAW_SECTION_HINGED)
        xfix[nfix++] = o->te_hinge_xc;
    if (le_on && o->le_shape == SAW_SECTION_HINGED)
        xfix[nfix++] = o->le_hinge_xc;
    saw_airfoil af;
    int rc = saw_airfoil_repanel_fixed(base, o->panels, xfix, nfix, &af, err);
    if (rc)
        return rc;
    /* make the hinge nodes sit exactly on x_h (the spline root is good to round-off); a
     * hinged surface needs exactly one on each side of the contour */
    for (int k = 0; k < nfix; k++) {
        int count = 0;
        for (int i = 0; i < af.n; i++)
            if (fabs(af.x[i] - xfix[k]) < 1e-9)
                af.x[i] = xfix[k], count++;
        if (count != 2) {
            saw_airfoil_free(&af);
            return saw_error_set(err, SAW_E_DOMAIN,
                                 "%s: %d nodes at the hinge station x/c = %g, need one per "
                                 "surface (is x monotone on each surface?)",
                                 base->name, count, xfix[k]);
        }
    }
    flap fl[2];
    int nfl = 0;
    if (te_on) {
        double xh = o->te_hinge_xc;
        fl[nfl++] = (flap){xh,
                           0.5 * (polygon_y(&af, xh, 1) + polygon_y(&af, xh, 0)),
                           1.0 - xh,
                           +1,
                           o->tef_deg * DEG,
                           o->te_shape};
    }
    if (le_on) {
        double xh = o->le_hinge_xc;
        fl[nfl++] = (flap){xh,
                           0.5 * (polygon_y(&af, xh, 1) + polygon_y(&af, xh, 0)),
                           xh,
                           -1,
                           o->lef_deg * DEG,
                           o->le_shape};
    }
    rc = deflect(&af, fl, nfl, out, err);
    saw_airfoil_free(&af);
    if (rc)
        return rc;
    char what[200];
    snprintf(what, sizeof what, "section %s: deflected (tef %g deg, lef %g deg) contour",
             base->name, o->tef_deg, o->lef_deg);
    if (saw_airfoil_check_crossing(out->n, out->x, out->y, what, err)) {
        if (err)
            err->code = SAW_E_DOMAIN;
        return SAW_E_DOMAIN;
    }
    /* A contour that doubles back on itself (a sliver) without crossing is as invalid:
     * away from the TE corner, neighbouring panels must turn by less than 135 deg. */
    for (int i = 1; i + 1 < out->n; i++) {
        double a1 = atan2(out->y[i] - out->y[i - 1], out->x[i] - out->x[i - 1]);
        double a2 = atan2(out->y[i + 1] - out->y[i], out->x[i + 1] - out->x[i]);
        double turn = fabs(remainder(a2 - a1, 2 * PI)) / DEG;
        if (turn > 135.0)
            return saw_error_set(err, SAW_E_DOMAIN,
                                 "%s: folds back at node %d (x = %.4f): turns by %.1f deg, at "
                                 "most 135",
                                 what, i, out->x[i], turn);
    }
    return SAW_OK;
}

int saw_section_create(saw_section **out, const saw_airfoil *base, const saw_section_options *o,
                       saw_error *err)
{
    return saw_section_create_reuse(out, base, o, NULL, NULL, err);
}

int saw_section_ref_create(saw_section_ref **out, const saw_airfoil *base,
                           const saw_section_options *o, const saw_section_ref *from,
                           saw_error *err)
{
    return saw_section_create_reuse(NULL, base, o, from, out, err);
}

int saw_section_create_reuse(saw_section **out, const saw_airfoil *base,
                             const saw_section_options *o, const saw_section_ref *from,
                             saw_section_ref **keep, saw_error *err)
{
    return saw_section_create_refs(out, base, o, &from, 1, keep, err);
}

int saw_section_copy(saw_section **out, const saw_section *s, saw_error *err)
{
    *out = NULL;
    const size_t N = (size_t)s->n + 1;
    saw_section *c = malloc(sizeof *c);
    if (c)
        *c = *s, c->x = malloc(4 * N * sizeof *c->x);
    if (!c || !c->x) {
        free(c);
        return saw_error_set(err, SAW_E_NOMEM, "section: out of memory for %d panels", s->n);
    }
    memcpy(c->x, s->x, 4 * N * sizeof *c->x);
    c->y = c->x + N;
    c->g0 = c->x + 2 * N;
    c->g90 = c->x + 3 * N;
    *out = c;
    return SAW_OK;
}

int saw_section_create_refs(saw_section **out, const saw_airfoil *base,
                            const saw_section_options *o, const saw_section_ref *const *from,
                            int nfrom, saw_section_ref **keep, saw_error *err)
{
    if (out)
        *out = NULL;
    if (keep)
        *keep = NULL;
    if (!out && !keep)
        return saw_error_set(err, SAW_E_INVAL, "section: nothing to create");
    if (!base || base->n < SAW_AIRFOIL_MIN_POINTS || !base->x || !base->y)
        return saw_error_set(err, SAW_E_INVAL, "section: base airfoil has %d nodes, need >= %d",
                             base ? base->n : 0, SAW_AIRFOIL_MIN_POINTS);
    int rc = check_options(o, err);
    if (rc)
        return rc;
    pts p = {0};
    rc = build_geometry(base, o, &p, err);
    if (rc) {
        pts_free(&p);
        return rc;
    }
    int n = p.n - 1, N = n + 1, M = n + 2;
    saw_section *s = calloc(1, sizeof *s);
    saw_section_ref *r = keep ? calloc(1, sizeof *r) : NULL;
    double *A = malloc((size_t)M * M * sizeof *A), *b = malloc((size_t)3 * M * sizeof *b);
    if (s)
        s->x = malloc((size_t)4 * N * sizeof *s->x);
    if (r)
        r->x = malloc(((size_t)2 * N + (size_t)M * M) * sizeof *r->x);
    if (!s || !A || !b || !s->x || (keep && (!r || !r->x))) {
        free(A), free(b), pts_free(&p), saw_section_free(s), saw_section_ref_free(r);
        return saw_error_set(err, SAW_E_NOMEM, "section: out of memory for %d panels", n);
    }
    s->n = n;
    s->y = s->x + N;
    s->g0 = s->x + 2 * N;
    s->g90 = s->x + 3 * N;
    memcpy(s->x, p.x, (size_t)N * sizeof *s->x);
    memcpy(s->y, p.y, (size_t)N * sizeof *s->y);
    pts_free(&p);
    if (assemble(n, s->x, s->y, A, from, nfrom) != SAW_OK) {
        free(A), free(b), saw_section_free(s), saw_section_ref_free(r);
        return saw_error_set(err, SAW_E_NOMEM, "section: out of memory for %d panels", n);
    }
    if (r) {
        r->n = n;
        r->sharp = te_geometry(n, s->x, s->y).sharp;
        r->y = r->x + N;
        r->A = r->x + 2 * N;
        memcpy(r->x, s->x, (size_t)N * sizeof *r->x);
        memcpy(r->y, s->y, (size_t)N * sizeof *r->y);
        memcpy(r->A, A, (size_t)M * M * sizeof *A);
    }
    if (!out) { /* only the reference was asked for: no factorization */
        free(A), free(b), saw_section_free(s);
        *keep = r;
        return SAW_OK;
    }
    rhs(n, s->x, s->y, 1.0, 0.0, b);
    rhs(n, s->x, s->y, 0.0, 1.0, b + M);
    rc = solve(M, A, b, 2, err);
    if (rc) {
        free(A), free(b), saw_section_free(s), saw_section_ref_free(r);
        return rc;
    }
    memcpy(s->g0, b, (size_t)N * sizeof *b);
    memcpy(s->g90, b + M, (size_t)N * sizeof *b);
    s->cl0 = lift(n, s->x, s->y, s->g0);
    s->cl90 = lift(n, s->x, s->y, s->g90);
    /* Cp = 1 - (c g0 + s g90)^2 = c^2 (1 - g0^2) - 2cs g0 g90 + s^2 (1 - g90^2) */
    double *f = b; /* reuse as scratch, N entries */
    for (int k = 0; k < 3; k++) {
        for (int i = 0; i < N; i++)
            f[i] = k == 0   ? 1.0 - s->g0[i] * s->g0[i]
                   : k == 1 ? -s->g0[i] * s->g90[i]
                            : 1.0 - s->g90[i] * s->g90[i];
        pressure(n, s->x, s->y, f, &s->cn[k], &s->cm[k]);
    }
    free(A);
    free(b);
    *out = s;
    if (keep)
        *keep = r;
    return SAW_OK;
}

void saw_section_eval_cs(const saw_section *s, double c, double sn, double xref_c,
                         saw_section_coef *out)
{
    double cc = c * c, cs2 = 2.0 * c * sn, ss = sn * sn, d2 = cc - ss;
    double cm_le = cc * s->cm[0] + cs2 * s->cm[1] + ss * s->cm[2];
    double cn = cc * s->cn[0] + cs2 * s->cn[1] + ss * s->cn[2];
    /* d/da: c^2 -> -2cs, 2cs -> 2(c^2 - s^2), s^2 -> 2cs */
    double cm_le_a = cs2 * (s->cm[2] - s->cm[0]) + 2.0 * d2 * s->cm[1];
    double cn_a = cs2 * (s->cn[2] - s->cn[0]) + 2.0 * d2 * s->cn[1];
    out->cl = c * s->cl0 + sn * s->cl90;
    out->cl_a = -sn * s->cl0 + c * s->cl90;
    out->cm_c4 = cm_le + 0.25 * cn;
    out->cm_ref = cm_le + xref_c * cn;
    out->cm_ref_a = cm_le_a + xref_c * cn_a;
}

void saw_section_eval(const saw_section *s, double alpha_rad, double xref_c, saw_section_coef *out)
{
    saw_section_eval_cs(s, cos(alpha_rad), sin(alpha_rad), xref_c, out);
}

double saw_section_ac(const saw_section *s)
{
    /* d Cm_ref / da at a = 0 is 2 (cm1 + x cn1): zero at x = -cm1 / cn1 */
    return -s->cm[1] / s->cn[1];
}

int saw_section_npanels(const saw_section *s)
{
    return s->n;
}

const double *saw_section_x(const saw_section *s)
{
    return s->x;
}

const double *saw_section_y(const saw_section *s)
{
    return s->y;
}

void saw_section_cp(const saw_section *s, double alpha_rad, double *xm, double *ym, double *cp)
{
    double c = cos(alpha_rad), sn = sin(alpha_rad);
    for (int j = 0; j < s->n; j++) {
        if (xm)
            xm[j] = 0.5 * (s->x[j] + s->x[j + 1]);
        if (ym)
            ym[j] = 0.5 * (s->y[j] + s->y[j + 1]);
        if (cp) {
            double g = 0.5 * (c * (s->g0[j] + s->g0[j + 1]) + sn * (s->g90[j] + s->g90[j + 1]));
            cp[j] = 1.0 - g * g;
        }
    }
}

void saw_section_cp_nodes(const saw_section *s, double alpha_rad, double *cp)
{
    double c = cos(alpha_rad), sn = sin(alpha_rad);
    for (int j = 0; j <= s->n; j++) {
        double g = c * s->g0[j] + sn * s->g90[j];
        cp[j] = 1.0 - g * g;
    }
}

int saw_section_eval_direct(const saw_section *s, double alpha_rad, double xref_c,
                            saw_section_coef *out, saw_error *err)
{
    int n = s->n, N = n + 1, M = n + 2;
    double *A = malloc((size_t)M * M * sizeof *A), *b = malloc((size_t)4 * M * sizeof *b);
    if (!A || !b || assemble(n, s->x, s->y, A, NULL, 0) != SAW_OK) {
        free(A), free(b);
        return saw_error_set(err, SAW_E_NOMEM, "section: out of memory");
    }
    double c = cos(alpha_rad), sn = sin(alpha_rad);
    rhs(n, s->x, s->y, c, sn, b);      /* freestream at alpha */
    rhs(n, s->x, s->y, -sn, c, b + M); /* its alpha-derivative */
    int rc = solve(M, A, b, 2, err);
    if (rc == SAW_OK) {
        const double *g = b, *g_a = b + M;
        double *f = b + 2 * M, *f_a = b + 3 * M, cn, cm, cn_a, cm_a;
        for (int i = 0; i < N; i++) {
            f[i] = 1.0 - g[i] * g[i];
            f_a[i] = -2.0 * g[i] * g_a[i];
        }
        pressure(n, s->x, s->y, f, &cn, &cm);
        pressure(n, s->x, s->y, f_a, &cn_a, &cm_a);
        out->cl = lift(n, s->x, s->y, g);
        out->cl_a = lift(n, s->x, s->y, g_a);
        out->cm_c4 = cm + 0.25 * cn;
        out->cm_ref = cm + xref_c * cn;
        out->cm_ref_a = cm_a + xref_c * cn_a;
    }
    free(A);
    free(b);
    return rc;
}
