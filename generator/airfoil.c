/*
 * airfoil.c -- airfoil geometry for the section module (see saw/airfoil.h).
 *
 * NACA sections follow Abbott & von Doenhoff, "Theory of Wing Sections" (1959) §6.4:
 * thickness yt = 5t (0.2969 sqrt x - 0.1260 x - 0.3516 x^2 + 0.2843 x^3 + a4 x^4) laid off
 * normal to the mean line, a4 = -0.1015 (standard, open TE) or -0.1036 (closed TE).
 * Re-panelling follows XFOIL's PANGEN in spirit: a cubic spline x(s), y(s) in the
 * cumulative chord length s through the given points, the LE taken where the contour is
 * farthest from the TE mid-point, and nodes placed in arc length with a cosine law on each
 * surface so that panels shrink towards the LE and the TE.
 */
#include "saw/airfoil.h"
#include "saw/io.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define PI 3.14159265358979323846

void saw_airfoil_free(saw_airfoil *af)
{
    if (!af)
        return;
    free(af->x);
    free(af->y);
    af->x = af->y = NULL;
    af->n = 0;
}

static int af_alloc(saw_airfoil *af, int n, saw_error *err)
{
    af->n = n;
    af->x = malloc((size_t)n * sizeof *af->x);
    af->y = malloc((size_t)n * sizeof *af->y);
    if (!af->x || !af->y) {
        saw_airfoil_free(af);
        return saw_error_set(err, SAW_E_NOMEM, "airfoil: out of memory for %d nodes", n);
    }
    return SAW_OK;
}

int saw_airfoil_le_index(const saw_airfoil *af)
{
    int ile = 0;
    for (int i = 1; i < af->n; i++)
        if (af->x[i] < af->x[ile])
            ile = i;
    return ile;
}

/* ---------------------------------------------------------------- NACA sections */

/* Parsed NACA designation. */
typedef struct naca_spec {
    int five;    /* 0: 4-digit, 1: 5-digit */
    double t;    /* [-] thickness / chord */
    double m, p; /* 4-digit: max camber and its position; 5-digit: m = the mean line's r */
    double k1;   /* 5-digit constant k1 (already scaled by the design lift) */
    double k21;  /* 5-digit reflexed k2/k1 (0 for the non-reflexed mean line) */
    int reflex;
} naca_spec;

/* Standard 5-digit mean-line constants for design Cl = 0.3 (L = 2), Abbott & von Doenhoff
 * §6.4 (non-reflexed) and the reflexed series as tabulated e.g. by Mason, "Applied
 * Computational Aerodynamics", app. A; P = 1..5 is the position digit (p = P/20). */
static const double naca5_r[6] = {0, 0.0580, 0.1260, 0.2025, 0.2900, 0.3910};
static const double naca5_k1[6] = {0, 361.4, 51.64, 15.957, 6.643, 3.230};
static const double naca5r_r[6] = {0, 0, 0.1300, 0.2170, 0.3180, 0.4410};
static const double naca5r_k1[6] = {0, 0, 51.990, 15.793, 6.520, 3.191};
static const double naca5r_k21[6] = {0, 0, 0.000764, 0.00677, 0.0303, 0.1355};

static int naca_parse(const char *digits, naca_spec *ns, saw_error *err)
{
    size_t len = strlen(digits);
    for (size_t i = 0; i < len; i++)
        if (!isdigit((unsigned char)digits[i]))
            len = 0;
    memset(ns, 0, sizeof *ns);
    if (len == 4) {
        int m = digits[0] - '0', p = digits[1] - '0', tt = atoi(digits + 2);
        if (tt == 0)
            return saw_error_set(err, SAW_E_INVAL, "NACA%s: thickness digits must be > 00", digits);
        if ((m == 0) != (p == 0))
            return saw_error_set(err, SAW_E_INVAL,
                                 "NACA%s: camber %d%% needs a camber position 1..9 (and a "
                                 "position needs camber)",
                                 digits, m);
        ns->t = tt / 100.0;
        ns->m = m / 100.0;
        ns->p = p / 10.0;
        return SAW_OK;
    }
    if (len == 5) {
        int L = digits[0] - '0', P = digits[1] - '0', Q = digits[2] - '0';
        int tt = atoi(digits + 3);
        if (tt == 0)
            return saw_error_set(err, SAW_E_INVAL, "NACA%s: thickness digits must be > 00", digits);
        if (L < 1 || L > 6)
            return saw_error_set(err, SAW_E_INVAL, "NACA%s: design-lift digit must be 1..6, got %d",
                                 digits, L);
        if (Q > 1)
            return saw_error_set(err, SAW_E_INVAL,
                                 "NACA%s: third digit must be 0 (normal) or 1 (reflexed), got %d",
                                 digits, Q);
        if (Q == 0 && (P < 1 || P > 5))
            return saw_error_set(err, SAW_E_INVAL,
                                 "NACA%s: camber-position digit must be 1..5, got %d", digits, P);
        if (Q == 1 && (P < 2 || P > 5))
            return saw_error_set(err, SAW_E_INVAL,
                                 "NACA%s: reflexed camber-position digit must be 2..5, got %d",
                                 digits, P);
        ns->five = 1;
        ns->reflex = Q;
        ns->t = tt / 100.0;
        ns->p = P / 20.0;
        /* The tabulated k1 are for design Cl = 0.3; the mean line scales with 0.15 L. */
        if (Q == 0) {
            ns->m = naca5_r[P];
            ns->k1 = naca5_k1[P] * L / 2.0;
        } else {
            ns->m = naca5r_r[P];
            ns->k1 = naca5r_k1[P] * L / 2.0;
            ns->k21 = naca5r_k21[P];
        }
        return SAW_OK;
    }
    return saw_error_set(err, SAW_E_INVAL, "NACA%s: expected 4 or 5 digits", digits);
}

/* Mean line yc(x) and slope (Abbott & von Doenhoff eqs. 6.4-6.6 and the 5-digit forms). */
static void naca_camber(const naca_spec *ns, double x, double *yc, double *dyc)
{
    if (!ns->five) {
        double m = ns->m, p = ns->p;
        if (m == 0.0) {
            *yc = *dyc = 0.0;
        } else if (x < p) {
            *yc = m / (p * p) * (2 * p * x - x * x);
            *dyc = 2 * m / (p * p) * (p - x);
        } else {
            double q = (1 - p) * (1 - p);
            *yc = m / q * ((1 - 2 * p) + 2 * p * x - x * x);
            *dyc = 2 * m / q * (p - x);
        }
        return;
    }
    double r = ns->m, k1 = ns->k1;
    if (!ns->reflex) {
        if (x < r) {
            *yc = k1 / 6 * (x * x * x - 3 * r * x * x + r * r * (3 - r) * x);
            *dyc = k1 / 6 * (3 * x * x - 6 * r * x + r * r * (3 - r));
        } else {
            *yc = k1 * r * r * r / 6 * (1 - x);
            *dyc = -k1 * r * r * r / 6;
        }
        return;
    }
    double k21 = ns->k21, om3 = (1 - r) * (1 - r) * (1 - r), r3 = r * r * r;
    double d = x - r;
    if (x < r) {
        *yc = k1 / 6 * (d * d * d - k21 * om3 * x - r3 * x + r3);
        *dyc = k1 / 6 * (3 * d * d - k21 * om3 - r3);
    } else {
        *yc = k1 / 6 * (k21 * d * d * d - k21 * om3 * x - r3 * x + r3);
        *dyc = k1 / 6 * (3 * k21 * d * d - k21 * om3 - r3);
    }
}

int saw_airfoil_naca_camber(const char *digits, double x, double *yc, double *dyc_dx,
                            saw_error *err)
{
    naca_spec ns;
    int rc = naca_parse(digits, &ns, err);
    if (rc)
        return rc;
    if (!(x >= 0.0 && x <= 1.0))
        return saw_error_set(err, SAW_E_DOMAIN, "NACA%s: mean line at x = %g: must be in [0, 1]",
                             digits, x);
    naca_camber(&ns, x, yc, dyc_dx);
    return SAW_OK;
}

int saw_airfoil_naca(saw_airfoil *af, const char *digits, int blunt, int nside, saw_error *err)
{
    naca_spec ns;
    memset(af, 0, sizeof *af);
    int rc = naca_parse(digits, &ns, err);
    if (rc)
        return rc;
    if (nside < 3)
        return saw_error_set(err, SAW_E_INVAL, "NACA%s: nodes per side must be >= 3, got %d",
                             digits, nside);
    rc = af_alloc(af, 2 * nside - 1, err);
    if (rc)
        return rc;
    double a4 = blunt ? -0.1015 : -0.1036;
    for (int k = 0; k < nside; k++) {
        /* cosine spacing in x: x = (1 - cos beta)/2 resolves the sqrt(x) nose */
        double x = 0.5 * (1.0 - cos(PI * k / (nside - 1)));
        if (k == nside - 1)
            x = 1.0;
        double yt =
            5 * ns.t * (0.2969 * sqrt(x) + x * (-0.1260 + x * (-0.3516 + x * (0.2843 + x * a4))));
        if (k == nside - 1 && !blunt)
            yt = 0.0; /* the coefficients sum to 0 exactly: close the TE without round-off */
        double yc, dyc;
        naca_camber(&ns, x, &yc, &dyc);
        double th = atan(dyc);
        int iu = nside - 1 - k, il = nside - 1 + k;
        af->x[iu] = x - yt * sin(th);
        af->y[iu] = yc + yt * cos(th);
        af->x[il] = x + yt * sin(th);
        af->y[il] = yc - yt * cos(th);
    }
    snprintf(af->name, sizeof af->name, "NACA %s%s", digits, blunt ? " (blunt TE)" : "");
    snprintf(af->frame, sizeof af->frame, "NACA equations: the defining chord frame, exactly");
    return SAW_OK;
}

/* ---------------------------------------------------------------- validation */

/* Formats "what:line: " or "what: node i: " in front of a message. */
static int fail_at(saw_error *err, int code, const char *what, const int *line, int i,
                   const char *msg)
{
    if (line)
        return saw_error_set(err, code, "%s:%d: %s", what, line[i], msg);
    return saw_error_set(err, code, "%s: node %d: %s", what, i, msg);
}

/* Orientation of the triangle (a, b, c): > 0 counter-clockwise. */
static double orient(double ax, double ay, double bx, double by, double cx, double cy)
{
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
}

/* Proper crossing of segments p1p2 and p3p4 (touching end points do not count). */
/* Inline max / min for the bounding-box reject (libm's fmax/fmin were calls, ~7% of a
 * section's creation). They differ from fmax/fmin only with a NaN, and a segment with a NaN
 * end is never reported as crossing either way (every orientation test below is false). */
static inline double dmax(double a, double b)
{
    return a > b ? a : b;
}

static inline double dmin(double a, double b)
{
    return a < b ? a : b;
}

static int segments_cross(const double *x, const double *y, int a, int b, int c, int d)
{
    if (dmax(x[a], x[b]) < dmin(x[c], x[d]) || dmax(x[c], x[d]) < dmin(x[a], x[b]) ||
        dmax(y[a], y[b]) < dmin(y[c], y[d]) || dmax(y[c], y[d]) < dmin(y[a], y[b]))
        return 0;
    double o1 = orient(x[a], y[a], x[b], y[b], x[c], y[c]);
    double o2 = orient(x[a], y[a], x[b], y[b], x[d], y[d]);
    double o3 = orient(x[c], y[c], x[d], y[d], x[a], y[a]);
    double o4 = orient(x[c], y[c], x[d], y[d], x[b], y[b]);
    return ((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0));
}

/* Self-intersection: every pair of non-adjacent segments, the closing TE segment
 * (n-1 -> 0) included when the TE is open. O(n^2) with a bounding-box reject. */
static int crossing_check(int n, const double *x, const double *y, const int *line,
                          const char *what, int open_te, saw_error *err)
{
    char msg[400];
    int nseg = open_te ? n : n - 1;
    /* the segments' bounding boxes, once (segments_cross's first test, on the same values:
     * the pairs it rejects are skipped here without the call) */
    double *box = nseg > 0 ? malloc((size_t)4 * (size_t)nseg * sizeof *box) : NULL;
    if (box)
        for (int a = 0; a < nseg; a++) {
            int a1 = (a + 1) % n;
            box[4 * a] = dmin(x[a], x[a1]), box[4 * a + 1] = dmax(x[a], x[a1]);
            box[4 * a + 2] = dmin(y[a], y[a1]), box[4 * a + 3] = dmax(y[a], y[a1]);
        }
    for (int a = 0; a < nseg; a++) {
        int a1 = (a + 1) % n;
        for (int b = a + 2; b < nseg; b++) {
            if (box && (box[4 * a + 1] < box[4 * b] || box[4 * b + 1] < box[4 * a] ||
                        box[4 * a + 3] < box[4 * b + 2] || box[4 * b + 3] < box[4 * a + 2]))
                continue;
            if ((b + 1) % n == a || (nseg == n - 1 && a == 0 && b == n - 2))
                continue; /* adjacent through the closure */
            int b1 = (b + 1) % n;
            if (segments_cross(x, y, a, a1, b, b1)) {
                free(box);
                if (line)
                    snprintf(msg, sizeof msg,
                             "contour crosses itself: segment from line %d to %d crosses the "
                             "one from line %d to %d",
                             line[a], line[a1], line[b], line[b1]);
                else
                    snprintf(msg, sizeof msg,
                             "contour crosses itself: segment %d-%d crosses segment %d-%d", a, a1,
                             b, b1);
                return fail_at(err, SAW_E_INVAL, what, line, b, msg);
            }
        }
    }
    free(box);
    return SAW_OK;
}

int saw_airfoil_check_crossing(int n, const double *x, const double *y, const char *what,
                               saw_error *err)
{
    for (int i = 1; i < n; i++)
        if (x[i] == x[i - 1] && y[i] == y[i - 1])
            return fail_at(err, SAW_E_INVAL, what, NULL, i, "repeats the previous node");
    /* a TE gap below 1e-10 chord is a closed TE written with round-off */
    int open_te = n > 1 && hypot(x[0] - x[n - 1], y[0] - y[n - 1]) > 1e-10;
    return crossing_check(n, x, y, NULL, what, open_te, err);
}

int saw_airfoil_check(int n, const double *x, const double *y, const int *line, const char *what,
                      saw_error *err)
{
    char msg[400];
    if (n < SAW_AIRFOIL_MIN_POINTS) {
        snprintf(msg, sizeof msg, "too few points: %d (a contour needs at least %d)", n,
                 SAW_AIRFOIL_MIN_POINTS);
        return n > 0 ? fail_at(err, SAW_E_INVAL, what, line, n - 1, msg)
                     : saw_error_set(err, SAW_E_INVAL, "%s: %s", what, msg);
    }
    for (int i = 0; i < n; i++)
        if (!isfinite(x[i]) || !isfinite(y[i]))
            return fail_at(err, SAW_E_INVAL, what, line, i, "coordinate is not a finite number");
    int ile = 0;
    for (int i = 1; i < n; i++)
        if (x[i] < x[ile])
            ile = i;
    double xte = 0.5 * (x[0] + x[n - 1]), yte = 0.5 * (y[0] + y[n - 1]);
    double chord = hypot(xte - x[ile], yte - y[ile]);
    double gap = hypot(x[0] - x[n - 1], y[0] - y[n - 1]);
    if (!(chord > 0) || gap > SAW_AIRFOIL_TE_GAP_MAX * chord) {
        snprintf(msg, sizeof msg,
                 "not a closed contour: first and last (trailing-edge) points are %.3g chord "
                 "apart, at most %.3g allowed",
                 chord > 0 ? gap / chord : INFINITY, SAW_AIRFOIL_TE_GAP_MAX);
        return fail_at(err, SAW_E_INVAL, what, line, n - 1, msg);
    }
    if (ile == 0 || ile == n - 1 || !(chord > 0)) {
        snprintf(msg, sizeof msg,
                 "points out of order: the most forward point is the %s one; Selig order runs "
                 "upper TE -> LE -> lower TE",
                 ile == 0 ? "first" : "last");
        return fail_at(err, SAW_E_INVAL, what, line, ile, msg);
    }
    for (int i = 1; i < n; i++)
        if (hypot(x[i] - x[i - 1], y[i] - y[i - 1]) <= 1e-9 * chord)
            return fail_at(err, SAW_E_INVAL, what, line, i, "repeats the previous point");
    /* x must fall from the upper TE to the LE and rise to the lower TE; a back-step of
     * more than 1e-4 chord is a point out of order (smaller wiggles are round-off). */
    double tol = 1e-4 * chord;
    for (int i = 1; i < n; i++) {
        int upper = i <= ile;
        double step = x[i] - x[i - 1];
        if ((upper && step > tol) || (!upper && step < -tol)) {
            snprintf(msg, sizeof msg,
                     "points out of order: x = %.6g after %.6g on the %s surface (Selig order: "
                     "x falls from the upper TE to the LE, then rises to the lower TE)",
                     x[i], x[i - 1], upper ? "upper" : "lower");
            return fail_at(err, SAW_E_INVAL, what, line, i, msg);
        }
    }
    double area2 = 0.0; /* twice the signed area, closing segment included */
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n;
        area2 += x[i] * y[j] - x[j] * y[i];
    }
    if (!(area2 > 0)) {
        return fail_at(err, SAW_E_INVAL, what, line, 0,
                       "points out of order: the contour runs clockwise (lower surface "
                       "first?); Selig order is upper TE -> LE -> lower TE");
    }
    return crossing_check(n, x, y, line, what, gap > 1e-10 * chord, err);
}

/* ---------------------------------------------------------------- Selig files */

/* Parse exactly two finite numbers from a line; 1 on success. */
static int parse_pair(const char *s, double *a, double *b)
{
    char *end;
    errno = 0;
    *a = strtod(s, &end);
    if (end == s || errno)
        return 0;
    s = end;
    *b = strtod(s, &end);
    if (end == s || errno)
        return 0;
    while (*end == ' ' || *end == '\t' || *end == '\r' || *end == '\n' || *end == ',')
        end++;
    return *end == '\0' && isfinite(*a) && isfinite(*b);
}

static int blank(const char *s)
{
    while (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n')
        s++;
    return *s == '\0';
}

/* The frame of a file's contour (defined with the spline helpers below). */
static int normalise(saw_airfoil *af, int frame, saw_error *err);

static int load_dat(saw_airfoil *af, const char *path, int frame, saw_error *err)
{
    char *text = NULL;
    size_t text_len = 0;
    int rrc = saw_io_read(path, SAW_IO_TEXT_MAX, SAW_IO_TEXT, &text, &text_len, err);
    if (rrc != SAW_OK)
        return rrc;
    saw_io_text_lines(text, &text_len);
    FILE *fp = fmemopen(text, text_len ? text_len : 1, "r"); /* the bytes read, once */
    if (!fp) {
        free(text);
        return saw_error_set(err, SAW_E_NOMEM, "%s: out of memory", path);
    }
    char buf[4096];
    int cap = 256, n = 0, lineno = 0, rc = SAW_OK, named = 0;
    double *x = malloc(cap * sizeof *x), *y = malloc(cap * sizeof *y);
    int *ln = malloc(cap * sizeof *ln);
    if (!x || !y || !ln) {
        rc = saw_error_set(err, SAW_E_NOMEM, "%s: out of memory", path);
        goto done;
    }
    memset(af, 0, sizeof *af);
    while (fgets(buf, sizeof buf, fp)) {
        lineno++;
        size_t len = strlen(buf);
        if (len == sizeof buf - 1 && buf[len - 1] != '\n') {
            rc = saw_error_set(err, SAW_E_INVAL, "%s:%d: line longer than %d characters", path,
                               lineno, (int)sizeof buf - 2);
            goto done;
        }
        if (blank(buf))
            continue;
        double a, b;
        int ok = parse_pair(buf, &a, &b);
        if (!named && n == 0 && !ok) { /* the name line */
            named = 1;
            buf[strcspn(buf, "\r\n")] = '\0';
            char *s = buf;
            while (*s == ' ' || *s == '\t')
                s++;
            snprintf(af->name, sizeof af->name, "%.*s", (int)sizeof af->name - 1,
                     s); /* truncates */
            continue;
        }
        if (!ok) {
            buf[strcspn(buf, "\r\n")] = '\0';
            rc = saw_error_set(err, SAW_E_INVAL, "%s:%d: expected two numbers 'x y', got '%.60s'",
                               path, lineno, buf);
            goto done;
        }
        if (n == 0 && a > 1.5 && b > 1.5 && a == floor(a) && b == floor(b)) {
            rc = saw_error_set(err, SAW_E_INVAL,
                               "%s:%d: point counts '%g %g': Lednicer format is not supported; "
                               "give Selig order (upper TE -> LE -> lower TE)",
                               path, lineno, a, b);
            goto done;
        }
        if (n == cap) {
            cap *= 2;
            double *nx = realloc(x, cap * sizeof *x), *ny = NULL;
            if (nx)
                x = nx;
            ny = realloc(y, cap * sizeof *y);
            if (ny)
                y = ny;
            int *nl = realloc(ln, cap * sizeof *ln);
            if (nl)
                ln = nl;
            if (!nx || !ny || !nl || cap > 1000000) {
                rc = saw_error_set(err, SAW_E_NOMEM, "%s:%d: too many points", path, lineno);
                goto done;
            }
        }
        x[n] = a, y[n] = b, ln[n] = lineno;
        n++;
    }
    if (ferror(fp)) {
        rc = saw_error_set(err, SAW_E_IO, "%s: read error", path);
        goto done;
    }
    if (n < SAW_AIRFOIL_MIN_POINTS) {
        rc = saw_error_set(err, SAW_E_INVAL,
                           "%s:%d: too few points: %d (a contour needs at least %d)", path,
                           lineno > 0 ? lineno : 1, n, SAW_AIRFOIL_MIN_POINTS);
        goto done;
    }
    rc = saw_airfoil_check(n, x, y, ln, path, err);
    if (rc)
        goto done;
    af->n = n;
    af->x = x;
    af->y = y;
    x = y = NULL;
    if (!af->name[0]) {
        const char *base = strrchr(path, '/');
        snprintf(af->name, sizeof af->name, "%.*s", (int)sizeof af->name - 1,
                 base ? base + 1 : path);
    }
    rc = normalise(af, frame, err);
    if (rc) {
        saw_airfoil_free(af);
        goto done;
    }
    /* One stray node (a typo such as "0.99726 10.001644") can move the LE and collapse the
     * rest of the contour once translated, scaled (or rotated): the contour actually used
     * must pass the checks in its frame too. */
    rc = saw_airfoil_check(af->n, af->x, af->y, ln, path, err);
    if (rc) {
        if (err) {
            size_t l = strlen(err->msg);
            snprintf(err->msg + l, sizeof err->msg - l, " (in the frame used: %s)", af->frame);
        }
        saw_airfoil_free(af);
        goto done;
    }
done:
    fclose(fp);
    free(text);
    free(x);
    free(y);
    free(ln);
    return rc;
}

int saw_airfoil_load(saw_airfoil *af, const char *spec, saw_error *err)
{
    return saw_airfoil_load_frame(af, spec, SAW_AIRFOIL_FRAME_FILE, err);
}

int saw_airfoil_load_frame(saw_airfoil *af, const char *spec, int frame, saw_error *err)
{
    memset(af, 0, sizeof *af);
    if (frame != SAW_AIRFOIL_FRAME_FILE && frame != SAW_AIRFOIL_FRAME_CHORD)
        return saw_error_set(err, SAW_E_INVAL,
                             "airfoil: frame must be file (0) or chord (1), got %d", frame);
    if (!spec || !*spec)
        return saw_error_set(err, SAW_E_INVAL,
                             "airfoil: empty spec (NACAxxxx[x][-blunt] or a .dat file)");
    if (strncasecmp(spec, "NACA", 4) == 0) {
        const char *d = spec + 4;
        while (*d == ' ' || *d == '-' || *d == '_')
            d++;
        char digits[16];
        size_t k = 0;
        while (isdigit((unsigned char)d[k]) && k < sizeof digits - 1)
            digits[k] = d[k], k++;
        digits[k] = '\0';
        const char *rest = d + k;
        int blunt = -1;
        if (*rest == '\0')
            blunt = 0;
        else if (strcasecmp(rest, "-blunt") == 0)
            blunt = 1;
        else if (strcasecmp(rest, "-sharp") == 0)
            blunt = 0;
        if (k > 0 && blunt >= 0)
            return saw_airfoil_naca(af, digits, blunt, SAW_AIRFOIL_NACA_NSIDE, err);
        /* not a designation: fall through to a file of that name */
    }
    return load_dat(af, spec, frame, err);
}

/* ---------------------------------------------------------------- spline */

/* Cubic spline through (s_i, f_i), i = 0..n-1, second derivatives m_i; end conditions
 * zero third derivative (m_0 = m_1, m_{n-1} = m_{n-2}), as XFOIL's SPLIND with -999. */
static void spline_fit(int n, const double *s, const double *f, double *m, double *work)
{
    double *cp = work; /* modified super-diagonal */
    /* row 0: m0 - m1 = 0 */
    cp[0] = -1.0;
    m[0] = 0.0;
    for (int i = 1; i < n - 1; i++) {
        double h0 = s[i] - s[i - 1], h1 = s[i + 1] - s[i];
        double a = h0, b = 2 * (h0 + h1), c = h1;
        double r = 6 * ((f[i + 1] - f[i]) / h1 - (f[i] - f[i - 1]) / h0);
        double den = b - a * cp[i - 1];
        cp[i] = c / den;
        m[i] = (r - a * m[i - 1]) / den;
    }
    /* row n-1: -m_{n-2} + m_{n-1} = 0 */
    double den = 1.0 + cp[n - 2];
    m[n - 1] = (0.0 + m[n - 2]) / den;
    for (int i = n - 2; i >= 0; i--)
        m[i] -= cp[i] * m[i + 1];
}

typedef struct spline2 {
    int n;
    double *s, *x, *y, *mx, *my; /* knots, values, second derivatives */
} spline2;

static int interval(const spline2 *sp, double s)
{
    int lo = 0, hi = sp->n - 1;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (sp->s[mid] <= s)
            lo = mid;
        else
            hi = mid;
    }
    return lo;
}

/* Value and derivative of one component on knot interval i. */
static void spline_eval1(const spline2 *sp, const double *f, const double *m, int i, double s,
                         double *v, double *dv)
{
    double h = sp->s[i + 1] - sp->s[i], a = sp->s[i + 1] - s, b = s - sp->s[i];
    double ci = f[i] / h - m[i] * h / 6, cj = f[i + 1] / h - m[i + 1] * h / 6;
    *v = m[i] * a * a * a / (6 * h) + m[i + 1] * b * b * b / (6 * h) + ci * a + cj * b;
    if (dv)
        *dv = -m[i] * a * a / (2 * h) + m[i + 1] * b * b / (2 * h) - ci + cj;
}

static void spline_eval(const spline2 *sp, double s, double *x, double *y, double *dx, double *dy)
{
    int i = interval(sp, s);
    spline_eval1(sp, sp->x, sp->mx, i, s, x, dx);
    spline_eval1(sp, sp->y, sp->my, i, s, y, dy);
}

static void spline_free(spline2 *sp)
{
    free(sp->s);
    sp->s = NULL;
}

static int spline_build(spline2 *sp, const saw_airfoil *in, saw_error *err)
{
    int n = in->n;
    sp->n = n;
    sp->s = malloc((size_t)6 * n * sizeof *sp->s);
    if (!sp->s)
        return saw_error_set(err, SAW_E_NOMEM, "airfoil: out of memory for the spline");
    sp->x = sp->s + n;
    sp->y = sp->s + 2 * n;
    sp->mx = sp->s + 3 * n;
    sp->my = sp->s + 4 * n;
    double *work = sp->s + 5 * n;
    sp->s[0] = 0.0;
    for (int i = 0; i < n; i++) {
        sp->x[i] = in->x[i];
        sp->y[i] = in->y[i];
        if (i > 0) {
            double ds = hypot(in->x[i] - in->x[i - 1], in->y[i] - in->y[i - 1]);
            if (!(ds > 0)) {
                spline_free(sp);
                return saw_error_set(err, SAW_E_INVAL, "%s: node %d repeats node %d", in->name, i,
                                     i - 1);
            }
            sp->s[i] = sp->s[i - 1] + ds;
        }
    }
    spline_fit(n, sp->s, sp->x, sp->mx, work);
    spline_fit(n, sp->s, sp->y, sp->my, work);
    return SAW_OK;
}

/* Arc-length position of the LE: where (r - r_TE) . r'(s) = 0, i.e. the contour point
 * farthest from the TE mid-point, bracketed around the most forward node. */
static double spline_le(const spline2 *sp, const saw_airfoil *in)
{
    int n = sp->n, ile = saw_airfoil_le_index(in);
    double xte = 0.5 * (in->x[0] + in->x[n - 1]), yte = 0.5 * (in->y[0] + in->y[n - 1]);
    int lo = ile > 0 ? ile - 1 : 0, hi = ile < n - 1 ? ile + 1 : n - 1;
    double a = sp->s[lo], b = sp->s[hi], x, y, dx, dy;
    spline_eval(sp, a, &x, &y, &dx, &dy);
    double fa = (x - xte) * dx + (y - yte) * dy;
    spline_eval(sp, b, &x, &y, &dx, &dy);
    double fb = (x - xte) * dx + (y - yte) * dy;
    if (!(fa > 0 && fb < 0))
        return sp->s[ile]; /* no bracket (degenerate nose): the node itself */
    for (int it = 0; it < 100 && b - a > 1e-15 * sp->s[n - 1]; it++) {
        double c = 0.5 * (a + b);
        spline_eval(sp, c, &x, &y, &dx, &dy);
        double fc = (x - xte) * dx + (y - yte) * dy;
        if (fc > 0)
            a = c;
        else
            b = c;
    }
    return 0.5 * (a + b);
}

/* Arc-length position in [a, b] where x(s) = xf (x(a) - xf and x(b) - xf of opposite
 * sign), by bisection. */
static double spline_at_x(const spline2 *sp, double a, double b, double xf)
{
    double x, y, dx, dy;
    spline_eval(sp, a, &x, &y, &dx, &dy);
    double fa = x - xf;
    for (int it = 0; it < 200 && b - a > 1e-15; it++) {
        double c = 0.5 * (a + b);
        spline_eval(sp, c, &x, &y, &dx, &dy);
        double fc = x - xf;
        if ((fc > 0) == (fa > 0))
            a = c, fa = fc;
        else
            b = c;
    }
    return 0.5 * (a + b);
}

static int copy_inserting(const saw_airfoil *in, const double *x_fix, int n_fix, saw_airfoil *out,
                          saw_error *err)
{
    int n = in->n;
    int rc = af_alloc(out, n + 2 * n_fix, err);
    if (rc)
        return rc;
    memcpy(out->name, in->name, sizeof out->name);
    memcpy(out->frame, in->frame, sizeof out->frame);
    int ile = saw_airfoil_le_index(in), m = 0;
    for (int i = 0; i < n; i++) {
        out->x[m] = in->x[i];
        out->y[m] = in->y[i];
        m++;
        if (i == n - 1)
            break;
        /* stations strictly inside this segment, in the traversal direction */
        double xa = in->x[i], xb = in->x[i + 1];
        for (int k = 0; k < n_fix; k++) {
            double xf = x_fix[k];
            int inside = i < ile ? (xa > xf + 1e-12 && xf > xb + 1e-12)
                                 : (xa + 1e-12 < xf && xf + 1e-12 < xb);
            if (!inside)
                continue;
            double t = (xf - xa) / (xb - xa);
            out->x[m] = xf;
            out->y[m] = in->y[i] + t * (in->y[i + 1] - in->y[i]);
            m++;
        }
    }
    out->n = m;
    return SAW_OK;
}

int saw_airfoil_repanel_fixed(const saw_airfoil *in, int n_nodes, const double *x_fix, int n_fix,
                              saw_airfoil *out, saw_error *err)
{
    memset(out, 0, sizeof *out);
    if (!in || in->n < SAW_AIRFOIL_MIN_POINTS)
        return saw_error_set(err, SAW_E_INVAL, "repanel: contour has %d nodes, need >= %d",
                             in ? in->n : 0, SAW_AIRFOIL_MIN_POINTS);
    for (int k = 0; k < n_fix; k++)
        if (!(x_fix[k] > 0.0 && x_fix[k] < 1.0))
            return saw_error_set(err, SAW_E_INVAL,
                                 "repanel: fixed station x = %g: must be in (0, 1)", x_fix[k]);
    if (n_nodes == 0)
        return copy_inserting(in, x_fix, n_fix, out, err);
    if (n_nodes < 16 || n_nodes > 20000)
        return saw_error_set(err, SAW_E_INVAL,
                             "panels: must be 0 (keep points) or 16..20000, got %d", n_nodes);
    spline2 sp;
    int rc = spline_build(&sp, in, err);
    if (rc)
        return rc;
    double *s = malloc((size_t)n_nodes * sizeof *s);
    if (!s) {
        spline_free(&sp);
        return saw_error_set(err, SAW_E_NOMEM, "repanel: out of memory");
    }
    double stot = sp.s[in->n - 1], sle = spline_le(&sp, in);
    /* One parameter t in [0, 1] over the whole contour, the LE at t = 1/2; a cosine law
     * on each half clusters nodes at both ends of each surface (TE and LE). The law is
     * mirror-symmetric, so a symmetric airfoil gets mirror-symmetric nodes. */
    for (int k = 0; k < n_nodes; k++) {
        double t = (double)k / (n_nodes - 1);
        if (2 * k < n_nodes - 1)
            s[k] = sle * 0.5 * (1.0 - cos(2.0 * PI * t));
        else if (2 * k == n_nodes - 1)
            s[k] = sle;
        else
            s[k] = sle + (stot - sle) * 0.5 * (1.0 - cos(2.0 * PI * (t - 0.5)));
    }
    s[0] = 0.0;
    s[n_nodes - 1] = stot;
    /* Fixed stations: slide the nearest interior node of each surface onto them. */
    unsigned char *used = calloc((size_t)n_nodes, 1);
    if (!used) {
        free(s);
        spline_free(&sp);
        return saw_error_set(err, SAW_E_NOMEM, "repanel: out of memory");
    }
    for (int k = 0; k < n_fix && rc == SAW_OK; k++) {
        for (int side = 0; side < 2; side++) {
            double a = side == 0 ? 0.0 : sle, b = side == 0 ? sle : stot;
            double sf = spline_at_x(&sp, a, b, x_fix[k]);
            int best = -1;
            for (int j = 1; j < n_nodes - 1; j++) {
                if ((side == 0 && s[j] >= sle) || (side == 1 && s[j] <= sle))
                    continue;
                if (best < 0 || fabs(s[j] - sf) < fabs(s[best] - sf))
                    best = j;
            }
            if (best < 0 || used[best]) {
                rc = saw_error_set(err, SAW_E_INVAL,
                                   "repanel: %d nodes too few to put a node at each of the "
                                   "fixed stations (x = %g)",
                                   n_nodes, x_fix[k]);
                break;
            }
            used[best] = 1;
            s[best] = sf;
        }
    }
    free(used);
    if (rc == SAW_OK)
        rc = af_alloc(out, n_nodes, err);
    if (rc == SAW_OK) {
        for (int k = 0; k < n_nodes; k++)
            spline_eval(&sp, s[k], &out->x[k], &out->y[k], NULL, NULL);
        out->x[0] = in->x[0], out->y[0] = in->y[0];
        out->x[n_nodes - 1] = in->x[in->n - 1], out->y[n_nodes - 1] = in->y[in->n - 1];
        memcpy(out->name, in->name, sizeof out->name);
        memcpy(out->frame, in->frame, sizeof out->frame);
        /* a degenerate contour (nodes ~1e-30 c apart) overflows the spline: refuse it
         * rather than hand NaN geometry to the panel method */
        for (int k = 0; k < n_nodes && rc == SAW_OK; k++)
            if (!isfinite(out->x[k]) || !isfinite(out->y[k])) {
                rc = saw_error_set(err, SAW_E_INVAL,
                                   "%s: re-panelling gave a non-finite node "
                                   "(degenerate contour: nodes almost on top of each other)",
                                   in->name);
                saw_airfoil_free(out);
            }
    }
    free(s);
    spline_free(&sp);
    return rc;
}

int saw_airfoil_repanel(const saw_airfoil *in, int n_nodes, saw_airfoil *out, saw_error *err)
{
    return saw_airfoil_repanel_fixed(in, n_nodes, NULL, 0, out, err);
}

/* ---------------------------------------------------------------- file frames */

/* Arc-length root of f(s) = (kind 0) x'(s), the most forward point, or (kind 1)
 * (r - r_TE) . r'(s), where the tangent is normal to the line to the TE mid-point (XFOIL's
 * LEFIND), on the knot intervals either side of node i0; bisection. f falls through zero
 * going from the upper to the lower surface. No bracket (a degenerate nose): node i0. */
static double le_root(const spline2 *sp, int i0, int kind, double xte, double yte)
{
    const int n = sp->n;
    double x, y, dx, dy;
    for (int side = -1; side <= 1; side += 2) {
        const int j = i0 + side;
        if (j < 0 || j >= n)
            continue;
        double a = sp->s[side < 0 ? j : i0], b = sp->s[side < 0 ? i0 : j];
        spline_eval(sp, a, &x, &y, &dx, &dy);
        const double fa = kind == 0 ? dx : (x - xte) * dx + (y - yte) * dy;
        spline_eval(sp, b, &x, &y, &dx, &dy);
        const double fb = kind == 0 ? dx : (x - xte) * dx + (y - yte) * dy;
        if (kind == 0 ? !(fa < 0 && fb >= 0) : !(fa > 0 && fb <= 0))
            continue;
        for (int it = 0; it < 200 && b - a > 1e-15 * sp->s[n - 1]; it++) {
            const double c = 0.5 * (a + b);
            spline_eval(sp, c, &x, &y, &dx, &dy);
            const double fc = kind == 0 ? dx : (x - xte) * dx + (y - yte) * dy;
            if (kind == 0 ? fc < 0 : fc > 0)
                a = c;
            else
                b = c;
        }
        return 0.5 * (a + b);
    }
    return sp->s[i0];
}

/* The frame of a file's contour. A file already in a chord frame -- a node at (0, 0) and
 * the TE mid-point at (1, 0), both within 1e-6 -- is kept bit for bit: its chord line is
 * the one its author meant (cambered NACA sections poke ~3e-4 c ahead of their (0, 0) LE).
 * Otherwise, on a spline through the nodes (never a node itself):
 *  SAW_AIRFOIL_FRAME_FILE: the file's own axes, as XFOIL takes them (alpha from the file's
 *    x-axis): translated so that the most forward point of the contour (x' = 0) is the
 *    origin and scaled by 1 / (x_TE - x_LE), its chord projected on x; no rotation, so a
 *    deflected surface or a twist written into the file stays where it is.
 *  SAW_AIRFOIL_FRAME_CHORD: the chord line from the LE -- the point where the tangent is
 *    normal to the line to the TE mid-point (XFOIL's LEFIND) -- to the TE mid-point is
 *    rotated onto the x-axis, (0, 0) to (1, 0).
 * af->frame says which was used. */
static int normalise(saw_airfoil *af, int frame, saw_error *err)
{
    const int n = af->n;
    const double xte = 0.5 * (af->x[0] + af->x[n - 1]), yte = 0.5 * (af->y[0] + af->y[n - 1]);
    int origin = 0;
    for (int i = 0; i < n; i++)
        if (fabs(af->x[i]) < 1e-6 && fabs(af->y[i]) < 1e-6)
            origin = 1;
    if (origin && fabs(xte - 1.0) < 1e-6 && fabs(yte) < 1e-6) {
        snprintf(af->frame, sizeof af->frame, "file, already in a chord frame: kept as written");
        return SAW_OK;
    }
    spline2 sp;
    int rc = spline_build(&sp, af, err);
    if (rc)
        return rc;
    int i0 = 0;
    if (frame == SAW_AIRFOIL_FRAME_FILE) {
        i0 = saw_airfoil_le_index(af);
    } else {
        double dmax = -1.0;
        for (int i = 0; i < n; i++) {
            const double d = hypot(af->x[i] - xte, af->y[i] - yte);
            if (d > dmax)
                dmax = d, i0 = i;
        }
    }
    double x0, y0;
    spline_eval(&sp, le_root(&sp, i0, frame == SAW_AIRFOIL_FRAME_FILE ? 0 : 1, xte, yte), &x0, &y0,
                NULL, NULL);
    spline_free(&sp);
    if (frame == SAW_AIRFOIL_FRAME_FILE) {
        const double c = xte - x0;
        if (!(c > 0))
            return saw_error_set(err, SAW_E_INVAL,
                                 "%s: the TE mid-point (x = %g) is not aft of the most forward "
                                 "point (x = %g)",
                                 af->name, xte, x0);
        for (int i = 0; i < n; i++) {
            af->x[i] = (af->x[i] - x0) / c;
            af->y[i] = (af->y[i] - y0) / c;
        }
        snprintf(af->frame, sizeof af->frame,
                 "file x-axis (alpha from it): most forward point (%.6g, %.6g) to x = 0, "
                 "scaled by 1/%.6g",
                 x0, y0, c);
        return SAW_OK;
    }
    const double cx = xte - x0, cy = yte - y0, c2 = cx * cx + cy * cy;
    for (int i = 0; i < n; i++) {
        const double dx = af->x[i] - x0, dy = af->y[i] - y0;
        af->x[i] = (dx * cx + dy * cy) / c2;
        af->y[i] = (dy * cx - dx * cy) / c2;
    }
    snprintf(af->frame, sizeof af->frame,
             "chord line: spline LE (%.6g, %.6g) to the TE mid-point, rotated by %.4g deg, "
             "scaled by 1/%.6g",
             x0, y0, atan2(cy, cx) * 180.0 / PI, sqrt(c2));
    return SAW_OK;
}
