/*
 * wingmodel.c -- a wing config with its aeroelastic model, one solver and the wing box
 * behind one handle (saw/wingmodel.h), for the language bindings: many direct solves per
 * call, the characteristic speeds, the modes. Composition only: saw_config_load,
 * saw_aero_model_create / saw_aero_solve / saw_aero_speeds_find, saw_beam_modes -- the
 * calls `saw-gen solve`, `speeds` and `modes` make, in the same way.
 */
#include "saw/wingmodel.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "saw/beam.h"

struct saw_wingmodel {
    saw_wing wing;   /* the parsed config (owned) */
    char sha256[65]; /* its canonical hash */
    char *canonical; /* its canonical text (owned) */
    saw_aero_model *model;
    saw_aero_solver *solver;
    saw_beam *beam; /* made on the first saw_wingmodel_modes */
};

const char *const saw_wingmodel_input_names[SAW_WM_NIN] = {"tef_deg",   "lef_deg", "alpha_deg",
                                                           "speed_m_s", "p_rad_s", "wg_m_s"};

const char *const saw_wingmodel_output_names[SAW_WM_NOUT] = {
    "lift_N",           "M_Nm",
    "pitch_Nm",         "tip_w_m",
    "tip_twist_deg",    "dlift_dtef_N_rad",
    "dM_dtef_Nm_rad",   "dlift_dlef_N_rad",
    "dM_dlef_Nm_rad",   "dlift_dp_Ns_rad",
    "dM_dp_Nms_rad",    "dlift_dalpha_N_rad",
    "dM_dalpha_Nm_rad", "residual"};

int saw_wingmodel_load(saw_wingmodel **out, const char *config_path, saw_error *err)
{
    *out = NULL;
    saw_wingmodel *w = calloc(1, sizeof *w); /* the config's axes make it large: heap */
    if (!w)
        return saw_error_set(err, SAW_E_NOMEM, "wing model: out of memory");
    int rc = saw_config_load(&w->wing, config_path, err);
    if (rc != SAW_OK) {
        free(w);
        return rc;
    }
    if ((rc = saw_config_hash(&w->wing, w->sha256, err)) == SAW_OK &&
        !(w->canonical = saw_config_canonical(&w->wing)))
        rc = saw_error_set(err, SAW_E_NOMEM, "%s: out of memory", config_path);
    if (rc == SAW_OK)
        rc = saw_aero_model_create(&w->model, &w->wing, err);
    if (rc == SAW_OK)
        rc = saw_aero_solver_create(&w->solver, w->model, err);
    if (rc != SAW_OK) {
        saw_wingmodel_free(w);
        return rc;
    }
    *out = w;
    return SAW_OK;
}

void saw_wingmodel_free(saw_wingmodel *w)
{
    if (!w)
        return;
    saw_beam_free(w->beam);
    saw_aero_solver_free(w->solver);
    saw_aero_model_free(w->model);
    free(w->canonical);
    saw_config_free(&w->wing);
    free(w);
}

const saw_wing *saw_wingmodel_wing(const saw_wingmodel *w)
{
    return &w->wing;
}
const char *saw_wingmodel_sha256(const saw_wingmodel *w)
{
    return w->sha256;
}
const char *saw_wingmodel_canonical(const saw_wingmodel *w)
{
    return w->canonical;
}

/* The outputs of one result in SAW_WM_* order. */
static void result_row(const saw_aero_result *r, double v[SAW_WM_NOUT])
{
    v[SAW_WM_LIFT] = r->lift_N;
    v[SAW_WM_M] = r->M_Nm;
    v[SAW_WM_PITCH] = r->pitch_Nm;
    v[SAW_WM_TIP_W] = r->tip_w_m;
    v[SAW_WM_TIP_TWIST] = r->tip_twist_deg;
    v[SAW_WM_DLIFT_DTEF] = r->dlift_dtef;
    v[SAW_WM_DM_DTEF] = r->dM_dtef;
    v[SAW_WM_DLIFT_DLEF] = r->dlift_dlef;
    v[SAW_WM_DM_DLEF] = r->dM_dlef;
    v[SAW_WM_DLIFT_DP] = r->dlift_dp;
    v[SAW_WM_DM_DP] = r->dM_dp;
    v[SAW_WM_DLIFT_DALPHA] = r->dlift_dalpha;
    v[SAW_WM_DM_DALPHA] = r->dM_dalpha;
    v[SAW_WM_RESIDUAL] = r->residual;
}

int saw_wingmodel_solve(saw_wingmodel *w, size_t n, const double *const in[SAW_WM_NIN],
                        const size_t stride[SAW_WM_NIN], double *const out[SAW_WM_NOUT],
                        int32_t *status, int32_t *iterations, size_t *n_done, saw_error *err)
{
    if (n_done)
        *n_done = 0;
    for (int a = 0; a < SAW_WM_NIN; a++)
        if (!in[a] && a != SAW_WM_P && a != SAW_WM_WG)
            return saw_error_set(err, SAW_E_INVAL, "wing model solve: input %s missing",
                                 saw_wingmodel_input_names[a]);
    for (size_t i = 0; i < n; i++) {
        double x[SAW_WM_NIN];
        for (int a = 0; a < SAW_WM_NIN; a++)
            x[a] = in[a] ? in[a][i * stride[a]] : 0.0;
        const saw_aero_point pt = {x[0], x[1], x[2], x[3], x[4], x[5]};
        saw_aero_result r;
        int rc = saw_aero_solve(w->solver, &pt, NULL, &r, err);
        if (rc != SAW_OK) {
            if (n_done)
                *n_done = i;
            return rc;
        }
        double v[SAW_WM_NOUT];
        result_row(&r, v);
        for (int k = 0; k < SAW_WM_NOUT; k++)
            if (out[k])
                out[k][i] = v[k];
        if (status)
            status[i] = r.status;
        if (iterations)
            iterations[i] = r.iterations;
    }
    if (n_done)
        *n_done = n;
    return SAW_OK;
}

int saw_wingmodel_speeds(saw_wingmodel *w, double alpha_deg, saw_aero_speeds *out, saw_error *err)
{
    return saw_aero_speeds_find(w->solver, alpha_deg, out, err);
}

static int beam(saw_wingmodel *w, saw_error *err)
{
    return w->beam ? SAW_OK : saw_beam_create_from_wing(&w->beam, &w->wing, err);
}

int saw_wingmodel_ndof(const saw_wingmodel *w)
{
    return 3 * w->wing.n_sections;
}

int saw_wingmodel_modes(saw_wingmodel *w, int count, double *freq_hz, double *shapes, double *split,
                        saw_error *err)
{
    int rc = beam(w, err);
    if (rc != SAW_OK)
        return rc;
    const int nd = saw_beam_ndof(w->beam);
    if (count < 1 || count > nd)
        return saw_error_set(err, SAW_E_INVAL,
                             "modes: count must be in 1..%d (3 x %d beams), got %d", nd,
                             saw_beam_nel(w->beam), count);
    /* Always with the shapes, as saw-gen modes asks for them: the eigenvalues of a solve
     * without eigenvectors need not be the same bits. */
    double *phi = shapes;
    if (!phi && !(phi = malloc((size_t)count * (size_t)nd * sizeof *phi)))
        return saw_error_set(err, SAW_E_NOMEM, "modes: out of memory");
    rc = saw_beam_modes(w->beam, count, freq_hz, phi, err);
    if (rc == SAW_OK && split)
        for (int k = 0; k < count; k++)
            saw_beam_kinetic_split(w->beam, phi + (size_t)k * nd, split + 3 * k);
    if (phi != shapes)
        free(phi);
    return rc;
}
