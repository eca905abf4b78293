/*
 * saw/section.h -- 2-D section aerodynamics: airfoil geometry (NACA 4/5-digit, Selig .dat),
 * re-panelling, seamless ('smooth') or 'hinged' LE/TE control surfaces, and an inviscid
 * linear-vorticity panel method with the Kutta condition (docs/theory.md §2).
 *
 * All coefficients are per unit chord, chord = 1, x from the LE (0) to the TE (1).
 * Cl > 0 up; Cm > 0 nose up; alpha > 0 nose up; TE deflection > 0 trailing edge down;
 * LE deflection > 0 leading edge down.
 *
 * For a fixed geometry the vorticity is linear in the freestream direction:
 * gamma(alpha) = cos(alpha) gamma_0 + sin(alpha) gamma_90, so a section object keeps the two
 * unit solutions and evaluates Cl, Cm (and their alpha-derivatives) at any alpha by
 * superposition, without refactoring. A saw_section is immutable after creation and may be
 * shared read-only by threads.
 *
 * Method (section.c): stream-function form of the linear-vorticity panel method (XFOIL's),
 * second order in the panel size (Karman-Trefftz test). Cl is the Kutta-Joukowski lift of
 * the circulation (linear in gamma); Cm comes from the surface pressure integral (quadratic
 * in cos/sin alpha, its three coefficients precomputed); moments are about points on the
 * chord line (y = 0) of the undeflected section.
 *
 * Deflection d of a surface (both shapes): the hinge H lies on the camber line at the hinge
 * station; d is the rotation of the line from H to the surface's end (TE, or LE) -- the
 * hinged surface rotates rigidly by d about H; the smooth one bends the chord-parallel line
 * through H into a parabola tangent at H whose end lands where the rigid rotation puts it
 * (end slope ~2d), offsets normal to that line kept: no kink, no gap. |d| <= 45 deg.
 * Hinged surfaces get a node at the hinge station on each surface, so their node count
 * may differ from `panels` by a few (npanels tells); a zero deflection leaves the geometry
 * untouched whatever the shape.
 */
#ifndef SAW_SECTION_H
#define SAW_SECTION_H

#include "saw/error.h"

/* saw_airfoil, saw_airfoil_load, saw_airfoil_free, saw_airfoil_repanel: see airfoil.h. */
#include "saw/airfoil.h"

/* Equal to config.h's SAW_SHAPE_* (asserted where the model passes the config's shapes on). */
enum { SAW_SECTION_SMOOTH = 0, SAW_SECTION_HINGED = 1 };

typedef struct saw_section_options {
    int panels;         /* nodes after re-panelling (default 160; 0 keeps file points) */
    double tef_deg;     /* [deg] TE surface deflection, > 0 trailing edge down */
    double lef_deg;     /* [deg] LE surface deflection, > 0 leading edge down */
    double te_hinge_xc; /* [-] TE hinge, chord fraction (default 0.75) */
    double le_hinge_xc; /* [-] LE hinge, chord fraction (default 0.15) */
    int te_shape;       /* SAW_SECTION_SMOOTH (default) or SAW_SECTION_HINGED */
    int le_shape;       /* idem */
} saw_section_options;

void saw_section_options_default(saw_section_options *o);

typedef struct saw_section saw_section; /* opaque, immutable after create */

/* Re-panel base (unless panels == 0), deflect the surfaces, factor the panel system
 * (LAPACKE_dgetrf) and keep the two unit solutions. base is not retained.
 * SAW_E_INVAL: bad options (message names the field); SAW_E_DOMAIN: the deflected contour
 * crosses or folds back on itself; SAW_E_SINGULAR: degenerate geometry; SAW_E_NOMEM. */
int saw_section_create(saw_section **out, const saw_airfoil *base, const saw_section_options *o,
                       saw_error *err);
void saw_section_free(saw_section *s); /* NULL-safe */

/* Coefficients at one angle, all from the cached unit solutions. */
typedef struct saw_section_coef {
    double cl;       /* [-] lift coefficient */
    double cl_a;     /* [1/rad] dCl/dalpha at this alpha */
    double cm_c4;    /* [-] pitching moment about x = 0.25, + nose up */
    double cm_ref;   /* [-] pitching moment about x = xref */
    double cm_ref_a; /* [1/rad] d cm_ref / d alpha */
} saw_section_coef;

/* Evaluate at alpha [rad] with moments also about x_ref (chord fraction). Thread-safe,
 * allocation-free, ~20-30 ns (bench_section). */
void saw_section_eval(const saw_section *s, double alpha_rad, double xref_c, saw_section_coef *out);
/* The same from c = cos(alpha), sn = sin(alpha) (bitwise saw_section_eval's values when they
 * are): for several sections at one angle, whose sine and cosine then cost once. */
void saw_section_eval_cs(const saw_section *s, double c, double sn, double xref_c,
                         saw_section_coef *out);

/* Aerodynamic centre (chord fraction) from the unit solutions: the point about which
 * dCm/dalpha = 0 at alpha = 0. */
double saw_section_ac(const saw_section *s);

/* Geometry and surface pressure access (for --cp and tests). */
int saw_section_npanels(const saw_section *s);
/* Panel midpoints and Cp at alpha; arrays of npanels. Any pointer may be NULL. */
void saw_section_cp(const saw_section *s, double alpha_rad, double *xm, double *ym, double *cp);
/* The deflected nodes (npanels + 1 of them). */
const double *saw_section_x(const saw_section *s);
const double *saw_section_y(const saw_section *s);

/* Cp at the nodes (npanels + 1 of them) at alpha: 1 - gamma^2 (the surface speed equals
 * the local vortex strength, the body's interior being at rest). */
void saw_section_cp_nodes(const saw_section *s, double alpha_rad, double *cp);

/* The reference for the superposition: assemble and factor the panel system afresh, solve
 * it for the freestream at alpha and for that right-hand side's alpha-derivative, and
 * integrate Cl, Cm (and their alpha-derivatives) directly from that vorticity. Costs a
 * factorization -- for tests and validation, not inner loops. */
int saw_section_eval_direct(const saw_section *s, double alpha_rad, double xref_c,
                            saw_section_coef *out, saw_error *err);

/* Reuse of influence coefficients (README, Performance: a new (tef, lef) pair must not cost a
 * full assembly). A saw_section_ref keeps a geometry's nodes and its assembled (unfactored)
 * panel matrix. saw_section_create_reuse builds the section of o like saw_section_create,
 * but copies from `from` (may be NULL) every matrix entry whose inputs -- the field node and
 * the nodes of the two panels meeting at the column's node -- are bitwise equal to from's;
 * those are the nodes a deflection does not move (ahead of the TE hinge, aft of the LE
 * hinge), and the copied entries are what the same code computes from the same inputs, so
 * the section is identical (bit for bit) to saw_section_create's. When keep != NULL it also
 * returns the reference of the new geometry (for the next reuse); out may then be NULL to
 * skip the factorization (that is saw_section_ref_create). A ref is immutable and may be
 * shared read-only by threads; (n+2)^2 doubles (0.2 MB at 160 panels). */
typedef struct saw_section_ref saw_section_ref;
int saw_section_create_reuse(saw_section **out, const saw_airfoil *base,
                             const saw_section_options *o, const saw_section_ref *from,
                             saw_section_ref **keep, saw_error *err);
int saw_section_ref_create(saw_section_ref **out, const saw_airfoil *base,
                           const saw_section_options *o, const saw_section_ref *from,
                           saw_error *err);
void saw_section_ref_free(saw_section_ref *r); /* NULL-safe */
/* The same with several references (NULL entries and those of another node count are
 * skipped; at most SAW_SECTION_MAX_REFS are used): each entry is copied from the first one
 * whose inputs are bitwise this geometry's -- e.g. one sharing the TE surface's deflection and
 * one sharing the LE's. Still identical to saw_section_create's section. */
#define SAW_SECTION_MAX_REFS 4
int saw_section_create_refs(saw_section **out, const saw_airfoil *base,
                            const saw_section_options *o, const saw_section_ref *const *from,
                            int nfrom, saw_section_ref **keep, saw_error *err);
/* A copy of s (bit for bit), owned by the caller. SAW_E_NOMEM. */
int saw_section_copy(saw_section **out, const saw_section *s, saw_error *err);

#endif
