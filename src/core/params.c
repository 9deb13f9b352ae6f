/*
 * params.c - the paper's default parameters, their validation, and the
 * derived quantities of the fundamental diagram (see params.h).
 *
 * params_default() is the single place where the numbers of the paper's
 * Table II and the defaults docs/MODEL.md gives live in C.  params_check()
 * is the gate every params passes before a run: it checks each value's range
 * and the relations between values (sigma < P, the CFL condition T*V <= L,
 * p_p + p_a <= 1, ...) and fills the derived grid sizes.  A failure names
 * the offending value by its scenario key (the INI spelling, e.g. "step_s",
 * "u_min_kmh") so that the scenario reader can point at the line that set
 * it.  Nothing here prints or touches a file.
 */
#include "core/params.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* Relative tolerance for "is an integer" and for the CFL comparison, so
 * that 5 / 0.1 or 3.6 * 100 / 3600 are not rejected over rounding. */
#define PARAMS_INT_TOL 1e-9

/* Upper bound on the number of time steps of one run (memory of the
 * per-step outputs, and it must fit an int). */
#define PARAMS_MAX_STEPS 100000000.0

static const char *const case_names[CASE_COUNT] = {
    "none", "predefined", "adaptive", "all", "full", "detectors",
};

/* The name of case c ("none", "predefined", "adaptive", "all", "full",
 * "detectors"), or
 * "?" for a value outside the enum. */
const char *control_case_name(enum control_case c)
{
    if ((int)c < 0 || c >= CASE_COUNT)
        return "?";
    return case_names[c];
}

/* The case spelt name (exact, lower case), or -1. */
int control_case_parse(const char *name)
{
    if (!name)
        return -1;
    for (int c = 0; c < CASE_COUNT; c++)
        if (strcmp(name, case_names[c]) == 0)
            return c;
    return -1;
}

/*
 * Fill p with the paper's scenario: Table II (q0, sigma, alpha, V, W,
 * u_min; l = 5 km, 1 h) and the docs/MODEL.md defaults for what the paper
 * leaves open (P, L, T, sigma_b, delta, the random draw, G, p_p, p_a).
 * The derived fields are left 0 until params_check().
 */
void params_default(struct params *p)
{
    memset(p, 0, sizeof *p);
    snprintf(p->name, sizeof p->name, "%s", "paper");

    p->road_km = 5.0;
    p->cell_km = 0.1;
    p->step_s = 3.6;
    p->duration_h = 1.0;

    p->v_kmh = 100.0;
    p->w_kmh = 50.0;
    p->sigma = 40.0;
    p->p_jam = 120.0;
    p->alpha = 0.25;

    p->sigma_b = 21.0;
    p->u_min_kmh = 30.0;
    p->delta_km = 0.5;
    p->wave_detect_rho = 80.0;
    snprintf(p->model_plant, sizeof p->model_plant, "%s", "any");

    /* the corridor: the paper's two-lane road, no ramps (corridor.h) */
    p->lanes_ref = 2;
    p->onramp_cap_vehh = 2000.0;
    p->merge_priority = 0.75;

    p->q0_vehh = 3200.0;
    p->inflow_block_s = 360.0;
    p->inflow_spread = 0.1;
    p->rho0_spread = 0.2;

    p->waves_min = 1;
    p->waves_max = 3;
    p->wave_start_max_h = 0.8;
    p->wave_rho_c_min = 100.0;
    p->wave_rho_c_max = 120.0;
    p->wave_spill_min_s = 15.0;
    p->wave_spill_max_s = 60.0;
    p->sumo_gate = 1;
    snprintf(p->sumo_drivers, sizeof p->sumo_drivers, "%s", "paper");

    p->gap_km = 0.5;
    p->p_probe = 0.1;
    p->p_actuator = 0.3;

    p->ge_loss_bad = 1.0;
    snprintf(p->observer, sizeof p->observer, "%s", "paper");
    snprintf(p->controller, sizeof p->controller, "%s", "paper");
    p->detector_spacing_km = 0.5;
    p->vsl_sign_spacing_km = 0.5;
    p->vsl_compliance = 1.0;
    p->enkf_members = 32;
    p->enkf_model_sd = 2.0;
    p->enkf_obs_sd = 2.0;
    p->enkf_loc_km = 0.3;

    p->seed = 1;
    p->max_output_mb = PARAMS_MAX_OUTPUT_MB;
}

static const char *const observer_names[OBSERVER_COUNT] = {"paper", "enkf"};

const char *observer_kind_name(enum observer_kind k)
{
    if ((int)k < 0 || k >= OBSERVER_COUNT)
        return "?";
    return observer_names[k];
}

int observer_kind_parse(const char *name)
{
    for (int k = 0; name && k < OBSERVER_COUNT; k++)
        if (strcmp(name, observer_names[k]) == 0)
            return k;
    return -1;
}

/* Helpers for params_check: each returns CAV_OK or fills d. */
static int need_positive(struct diag *d, const char *key, double v, const char *what)
{
    if (isfinite(v) && v > 0.0)
        return CAV_OK;
    return diag_set(d, CAV_EINVAL, NULL, 0, key, "%s (%g) must be positive", what, v);
}

static int need_in(struct diag *d, const char *key, double v, double lo, bool lo_open, double hi,
                   bool hi_open)
{
    bool ok = isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    if (ok)
        return CAV_OK;
    return diag_set(d, CAV_EINVAL, NULL, 0, key, "%s (%g) must be in %c%g, %g%c", key, v,
                    lo_open ? '(' : '[', lo, hi, hi_open ? ')' : ']');
}

/* If x is an integer to within PARAMS_INT_TOL (relative), store it in *n
 * and return true. */
static bool near_integer(double x, double *n)
{
    double r = round(x);
    if (!isfinite(x) || fabs(x - r) > PARAMS_INT_TOL * fmax(1.0, fabs(r)))
        return false;
    *n = r;
    return true;
}

/* The measured passing-flow table: as many flows as speeds, speeds strictly
 * increasing in (0, V], flows finite, >= 0 and not increasing with u (a
 * slower actuator is passed by more, never fewer, vehicles). */
static int check_pass_table(const struct params *p, struct diag *d)
{
    if (p->n_pass < 0 || p->n_pass > PARAMS_MAX_PASS)
        return diag_set(d, CAV_EINVAL, NULL, 0, "pass_u_kmh", "at most %d points", PARAMS_MAX_PASS);
    if (p->n_pass_flows != p->n_pass)
        return diag_set(d, CAV_EINVAL, NULL, 0, "pass_vehh",
                        "pass_vehh has %d values for the %d speeds of pass_u_kmh", p->n_pass_flows,
                        p->n_pass);
    for (int k = 0; k < p->n_pass; k++) {
        double u = p->pass_u_kmh[k], q = p->pass_vehh[k];
        if (!(isfinite(u) && u > 0.0 && u <= p->v_kmh) || (k > 0 && !(u > p->pass_u_kmh[k - 1])))
            return diag_set(d, CAV_EINVAL, NULL, 0, "pass_u_kmh",
                            "pass_u_kmh must increase strictly within (0, V = %g] (point %d: %g)",
                            p->v_kmh, k + 1, u);
        if (!(isfinite(q) && q >= 0.0) || (k > 0 && q > p->pass_vehh[k - 1]))
            return diag_set(d, CAV_EINVAL, NULL, 0, "pass_vehh",
                            "pass_vehh must be >= 0 and not increase with u (point %d: %g)", k + 1,
                            q);
    }
    return CAV_OK;
}

/* The sensing channel and the estimator (docs/MODEL.md sections 10, 11). */
static int check_sensing(const struct params *p, struct diag *d)
{
    if (!(isfinite(p->noise) && p->noise >= 0.0))
        return diag_set(d, CAV_EINVAL, NULL, 0, "noise", "noise (%g) must be >= 0", p->noise);
    if (!(isfinite(p->noise_abs_vehkm) && p->noise_abs_vehkm >= 0.0))
        return diag_set(d, CAV_EINVAL, NULL, 0, "noise_abs_vehkm",
                        "noise_abs_vehkm (%g) must be >= 0", p->noise_abs_vehkm);
    if (p->count_noise < 0 || p->count_noise > 1)
        return diag_set(d, CAV_EINVAL, NULL, 0, "count_noise", "count_noise (%d) must be 0 or 1",
                        p->count_noise);
    int rc;
    if ((rc = need_in(d, "p_loss", p->p_loss, 0.0, false, 1.0, false)) != CAV_OK ||
        (rc = need_in(d, "ge_p_gb", p->ge_p_gb, 0.0, false, 1.0, false)) != CAV_OK ||
        (rc = need_in(d, "ge_p_bg", p->ge_p_bg, 0.0, false, 1.0, false)) != CAV_OK ||
        (rc = need_in(d, "ge_loss_bad", p->ge_loss_bad, 0.0, false, 1.0, false)) != CAV_OK)
        return rc;
    if (p->ge_p_gb > 0.0 && !(p->ge_p_bg > 0.0))
        return diag_set(d, CAV_EINVAL, NULL, 0, "ge_p_bg",
                        "ge_p_bg (%g) must be > 0 when ge_p_gb > 0 (else the channel stays bad)",
                        p->ge_p_bg);
    if (p->latency_steps < 0 || p->latency_steps > 1000)
        return diag_set(d, CAV_EINVAL, NULL, 0, "latency_steps",
                        "latency_steps (%d) must be in [0, 1000]", p->latency_steps);
    if (p->commands_exact < 0 || p->commands_exact > 1)
        return diag_set(d, CAV_EINVAL, NULL, 0, "commands_exact",
                        "commands_exact (%d) must be 0 or 1", p->commands_exact);
    if (!(isfinite(p->trigger_margin) && p->trigger_margin >= 0.0))
        return diag_set(d, CAV_EINVAL, NULL, 0, "trigger_margin",
                        "trigger_margin (%g) must be >= 0", p->trigger_margin);
    if (p->trigger_steps < 0 || p->trigger_steps > 1000)
        return diag_set(d, CAV_EINVAL, NULL, 0, "trigger_steps",
                        "trigger_steps (%d) must be in [0, 1000]", p->trigger_steps);
    if (observer_kind_parse(p->observer) < 0)
        return diag_set(d, CAV_EINVAL, NULL, 0, "observer", "observer '%s' must be paper or enkf",
                        p->observer);
    if (p->enkf_members < 2 || p->enkf_members > 1000)
        return diag_set(d, CAV_EINVAL, NULL, 0, "enkf_members",
                        "enkf_members (%d) must be in [2, 1000]", p->enkf_members);
    if (!(isfinite(p->enkf_model_sd) && p->enkf_model_sd >= 0.0))
        return diag_set(d, CAV_EINVAL, NULL, 0, "enkf_model_sd", "enkf_model_sd (%g) must be >= 0",
                        p->enkf_model_sd);
    if (!(isfinite(p->enkf_obs_sd) && p->enkf_obs_sd >= 0.0))
        return diag_set(d, CAV_EINVAL, NULL, 0, "enkf_obs_sd", "enkf_obs_sd (%g) must be >= 0",
                        p->enkf_obs_sd);
    if (!(isfinite(p->enkf_obs_rel) && p->enkf_obs_rel >= 0.0))
        return diag_set(d, CAV_EINVAL, NULL, 0, "enkf_obs_rel", "enkf_obs_rel (%g) must be >= 0",
                        p->enkf_obs_rel);
    return need_positive(d, "enkf_loc_km", p->enkf_loc_km, "EnKF localisation half-width");
}

#define TRY(expr)                                                                                  \
    do {                                                                                           \
        int rc_ = (expr);                                                                          \
        if (rc_ != CAV_OK)                                                                         \
            return rc_;                                                                            \
    } while (0)

/* road, discretisation and fundamental diagram */
static int check_road(const struct params *p, struct diag *d)
{
    TRY(need_positive(d, "road_km", p->road_km, "road length l"));
    TRY(need_positive(d, "cell_km", p->cell_km, "cell length L"));
    TRY(need_positive(d, "step_s", p->step_s, "time step T"));
    TRY(need_positive(d, "duration_h", p->duration_h, "simulated time"));

    /* fundamental diagram */
    TRY(need_positive(d, "v_kmh", p->v_kmh, "free-flow speed V"));
    TRY(need_positive(d, "w_kmh", p->w_kmh, "congestion wave speed W"));
    TRY(need_positive(d, "sigma", p->sigma, "critical density sigma"));
    TRY(need_positive(d, "p_jam", p->p_jam, "jam density P"));
    if (!(p->sigma < p->p_jam))
        return diag_set(d, CAV_EINVAL, NULL, 0, "sigma",
                        "sigma (%g) must be below jam density p_jam (%g)", p->sigma, p->p_jam);
    TRY(need_in(d, "alpha", p->alpha, 0.0, false, 1.0, false));
    return CAV_OK;
}

/* the road as whole cells, the CFL condition, the run as whole steps; fills the counts */
static int check_grid(const struct params *p, double *cells, double *steps, struct diag *d)
{
    if (!near_integer(p->road_km / p->cell_km, cells))
        return diag_set(d, CAV_EINVAL, NULL, 0, "cell_km",
                        "road length l = %g km is not a whole number of cells of L = %g km "
                        "(l/L = %.12g)",
                        p->road_km, p->cell_km, p->road_km / p->cell_km);
    if (*cells < 1.0 || *cells > PARAMS_MAX_CELLS)
        return diag_set(d, CAV_EINVAL, NULL, 0, "cell_km", "l/L = %g cells, must be 1 to %d",
                        *cells, PARAMS_MAX_CELLS);
    /* CFL: no characteristic of the FD crosses more than a cell in a step */
    double speed = params_max_wave_speed(p);
    double travel_km = p->step_s * speed / 3600.0;
    if (travel_km > p->cell_km * (1.0 + PARAMS_INT_TOL))
        return diag_set(d, CAV_EINVAL, NULL, 0, "step_s",
                        "T*%s = %g s * %g km/h = %g km exceeds cell length L = %g km (CFL: "
                        "T*V <= L and T*W <= L)",
                        speed == p->v_kmh ? "V" : "W", p->step_s, speed, travel_km, p->cell_km);
    if (!near_integer(p->duration_h * 3600.0 / p->step_s, steps))
        return diag_set(d, CAV_EINVAL, NULL, 0, "duration_h",
                        "duration %g h is not a whole number of steps of T = %g s "
                        "(%.12g steps)",
                        p->duration_h, p->step_s, p->duration_h * 3600.0 / p->step_s);
    if (*steps < 1.0 || *steps > PARAMS_MAX_STEPS)
        return diag_set(d, CAV_EINVAL, NULL, 0, "duration_h", "%g time steps, must be 1 to %g",
                        *steps, PARAMS_MAX_STEPS);
    return CAV_OK;
}

/* moving bottleneck and control */
static int check_control(const struct params *p, struct diag *d)
{
    if (!(isfinite(p->sigma_b) && p->sigma_b >= 0.0 && p->sigma_b < p->sigma))
        return diag_set(d, CAV_EINVAL, NULL, 0, "sigma_b",
                        "sigma_b (%g) must be in [0, sigma = %g)", p->sigma_b, p->sigma);
    if (!(isfinite(p->u_min_kmh) && p->u_min_kmh > 0.0 && p->u_min_kmh <= p->v_kmh))
        return diag_set(d, CAV_EINVAL, NULL, 0, "u_min_kmh",
                        "u_min_kmh (%g) must be in (0, V = %g]", p->u_min_kmh, p->v_kmh);
    if (!(isfinite(p->wave_detect_rho) && p->wave_detect_rho > p->sigma &&
          p->wave_detect_rho <= p->p_jam))
        return diag_set(d, CAV_EINVAL, NULL, 0, "wave_detect_rho",
                        "wave_detect_rho (%g) must be in (sigma = %g, p_jam = %g]",
                        p->wave_detect_rho, p->sigma, p->p_jam);
    if (!(isfinite(p->jam_speed_kmh) && p->jam_speed_kmh >= 0.0 && p->jam_speed_kmh <= p->v_kmh))
        return diag_set(d, CAV_EINVAL, NULL, 0, "jam_speed_kmh",
                        "jam_speed_kmh (%g) must be in [0, V = %g] (0: off)", p->jam_speed_kmh,
                        p->v_kmh);
    TRY(check_pass_table(p, d));
    /* core is below the plant registry (plant/plant_registry.h): the names
     * are its plants', which test_plant_registry checks */
    if (strcmp(p->model_plant, "any") != 0 &&
        strcmp(p->model_plant, "ctm") != 0 && /* lint: plant name */
        strcmp(p->model_plant, "sumo") != 0)  /* lint: plant name */
        return diag_set(d, CAV_EINVAL, NULL, 0, "model_plant",
                        "model_plant '%s' must be any, ctm or sumo", p->model_plant);
    if (p->actuator_lane < 0 || p->actuator_lane > 1)
        return diag_set(d, CAV_EINVAL, NULL, 0, "actuator_lane",
                        "actuator_lane (%d) must be 0 (right) or 1 (left)", p->actuator_lane);
    if (!(isfinite(p->guard_entry_km) && p->guard_entry_km >= 0.0 &&
          p->guard_entry_km <= p->road_km))
        return diag_set(d, CAV_EINVAL, NULL, 0, "guard_entry_km",
                        "guard_entry_km (%g) must be in [0, road_km = %g]", p->guard_entry_km,
                        p->road_km);
    if (!(isfinite(p->release_timeout_s) && p->release_timeout_s >= 0.0))
        return diag_set(d, CAV_EINVAL, NULL, 0, "release_timeout_s",
                        "release_timeout_s (%g) must be >= 0 (0: off)", p->release_timeout_s);
    if (p->release_free_steps < 0)
        return diag_set(d, CAV_EINVAL, NULL, 0, "release_free_steps",
                        "release_free_steps (%d) must be >= 0 (0: off)", p->release_free_steps);
    if (p->release_at_tail < 0 || p->release_at_tail > 1)
        return diag_set(d, CAV_EINVAL, NULL, 0, "release_at_tail",
                        "release_at_tail (%d) must be 0 or 1", p->release_at_tail);
    if (!(isfinite(p->delta_km) && p->delta_km >= 0.0))
        return diag_set(d, CAV_EINVAL, NULL, 0, "delta_km",
                        "trigger distance delta_km (%g) must be >= 0", p->delta_km);
    return CAV_OK;
}

/* demand and initial state */
static int check_demand(const struct params *p, struct diag *d)
{
    TRY(need_positive(d, "q0_vehh", p->q0_vehh, "mean inflow q0"));
    if (!(p->q0_vehh < params_capacity(p)))
        return diag_set(d, CAV_EINVAL, NULL, 0, "q0_vehh",
                        "mean inflow q0 (%g veh/h) must be below capacity V*sigma (%g veh/h)",
                        p->q0_vehh, params_capacity(p));
    TRY(need_positive(d, "inflow_block_s", p->inflow_block_s, "inflow block length"));
    TRY(need_in(d, "inflow_spread", p->inflow_spread, 0.0, false, 1.0, true));
    TRY(need_in(d, "rho0_spread", p->rho0_spread, 0.0, false, 1.0, true));
    return CAV_OK;
}

/* waves */
static int check_waves(const struct params *p, struct diag *d)
{
    if (p->waves_min < 0 || p->waves_min > PARAMS_MAX_WAVES)
        return diag_set(d, CAV_EINVAL, NULL, 0, "waves_min", "waves_min (%d) must be in [0, %d]",
                        p->waves_min, PARAMS_MAX_WAVES);
    if (p->waves_max < p->waves_min || p->waves_max > PARAMS_MAX_WAVES)
        return diag_set(d, CAV_EINVAL, NULL, 0, "waves_max",
                        "waves_max (%d) must be in [waves_min = %d, %d]", p->waves_max,
                        p->waves_min, PARAMS_MAX_WAVES);
    if (!(isfinite(p->wave_start_max_h) && p->wave_start_max_h >= 0.0 &&
          p->wave_start_max_h <= p->duration_h))
        return diag_set(d, CAV_EINVAL, NULL, 0, "wave_start_max_h",
                        "wave_start_max_h (%g) must be in [0, duration_h = %g]",
                        p->wave_start_max_h, p->duration_h);
    if (!(isfinite(p->wave_rho_c_min) && p->wave_rho_c_min > p->sigma &&
          p->wave_rho_c_min <= p->p_jam))
        return diag_set(d, CAV_EINVAL, NULL, 0, "wave_rho_c_min",
                        "wave_rho_c_min (%g) must be in (sigma = %g, p_jam = %g]",
                        p->wave_rho_c_min, p->sigma, p->p_jam);
    if (!(isfinite(p->wave_rho_c_max) && p->wave_rho_c_max >= p->wave_rho_c_min &&
          p->wave_rho_c_max <= p->p_jam))
        return diag_set(d, CAV_EINVAL, NULL, 0, "wave_rho_c_max",
                        "wave_rho_c_max (%g) must be in [wave_rho_c_min = %g, p_jam = %g]",
                        p->wave_rho_c_max, p->wave_rho_c_min, p->p_jam);
    if (!(isfinite(p->wave_spill_min_s) && p->wave_spill_min_s >= 0.0))
        return diag_set(d, CAV_EINVAL, NULL, 0, "wave_spill_min_s",
                        "wave_spill_min_s (%g) must be >= 0", p->wave_spill_min_s);
    if (!(isfinite(p->wave_spill_max_s) && p->wave_spill_max_s >= p->wave_spill_min_s))
        return diag_set(d, CAV_EINVAL, NULL, 0, "wave_spill_max_s",
                        "wave_spill_max_s (%g) must be >= wave_spill_min_s (%g)",
                        p->wave_spill_max_s, p->wave_spill_min_s);
    return CAV_OK;
}

/* The SUMO plant's choices: a gate on or off, a set of vehicle types by
 * name (a closed set: a scenario names no file, README "Trust"). */
static int check_sumo(const struct params *p, struct diag *d)
{
    if (p->sumo_gate < 0 || p->sumo_gate > 1)
        return diag_set(d, CAV_EINVAL, NULL, 0, "sumo_gate",
                        "sumo_gate (%d) must be 1 (drawn waves close the gate) or 0 (no gate)",
                        p->sumo_gate);
    if (strcmp(p->sumo_drivers, "paper") != 0 && strcmp(p->sumo_drivers, "field") != 0)
        return diag_set(d, CAV_EINVAL, NULL, 0, "sumo_drivers",
                        "sumo_drivers '%s' must be paper or field", p->sumo_drivers);
    return CAV_OK;
}

/* CAVs and their sensing */
static int check_cavs(const struct params *p, struct diag *d)
{
    TRY(need_positive(d, "gap_km", p->gap_km, "mean CAV gap G"));
    if (!(params_expected_cavs(p) <= PARAMS_MAX_CAVS))
        return diag_set(d, CAV_EINVAL, NULL, 0, "gap_km",
                        "G = %g km: a run expects (l + V t_sim)/G = %.3g CAVs, more than %d",
                        p->gap_km, params_expected_cavs(p), PARAMS_MAX_CAVS);
    TRY(need_in(d, "p_probe", p->p_probe, 0.0, false, 1.0, false));
    TRY(need_in(d, "p_actuator", p->p_actuator, 0.0, false, 1.0, false));
    if (p->p_probe + p->p_actuator > 1.0 + PARAMS_INT_TOL)
        return diag_set(d, CAV_EINVAL, NULL, 0, "p_probe",
                        "p_probe + p_actuator = %g + %g = %g exceeds 1", p->p_probe, p->p_actuator,
                        p->p_probe + p->p_actuator);
    TRY(check_sensing(p, d));
    return CAV_OK;
}

/* The detectors case and the road's speed-limit signs: spacings positive,
 * compliance in [0, 1] (the limit shown is the vsl controller's check). */
static int check_vsl(const struct params *p, struct diag *d)
{
    int rc;
    if ((rc = need_positive(d, "detector_spacing_km", p->detector_spacing_km,
                            "detector spacing")) != CAV_OK ||
        (rc = need_positive(d, "vsl_sign_spacing_km", p->vsl_sign_spacing_km, "sign spacing")) !=
            CAV_OK ||
        (rc = need_in(d, "vsl_compliance", p->vsl_compliance, 0.0, false, 1.0, false)) != CAV_OK)
        return rc;
    if (p->road_km / p->vsl_sign_spacing_km > PARAMS_MAX_CELLS)
        return diag_set(d, CAV_EINVAL, NULL, 0, "vsl_sign_spacing_km",
                        "vsl_sign_spacing_km (%g) gives more than %d signs", p->vsl_sign_spacing_km,
                        PARAMS_MAX_CELLS);
    return CAV_OK;
}

/*
 * Check every range and relation; on success fill n_cells and n_steps and
 * return CAV_OK.  On failure return CAV_EINVAL with d->field the scenario
 * key at fault (file and line left empty: the caller knows them) and p's
 * derived fields untouched.  Checks run in key order, so the first bad key
 * of a file is the one reported.
 */
int params_check(struct params *p, struct diag *d)
{
    if (p->name[0] == '\0' || memchr(p->name, '\0', sizeof p->name) == NULL)
        return diag_set(d, CAV_EINVAL, NULL, 0, "name", "name must be 1 to %d characters",
                        PARAMS_NAME_MAX - 1);

    double cells = 0.0, steps = 0.0;
    TRY(check_road(p, d));
    TRY(check_grid(p, &cells, &steps, d));
    TRY(check_control(p, d));
    TRY(check_demand(p, d));
    TRY(check_waves(p, d));
    TRY(check_sumo(p, d));
    TRY(check_cavs(p, d));
    TRY(check_vsl(p, d));
    p->n_cells = (int)cells;
    p->n_steps = (int)steps;
    return CAV_OK;
}
#undef TRY

/* The fastest characteristic of the FD, km/h: the free branch moves at V,
 * the congested branch at W (upstream) and the capacity-drop branch at
 * alpha W <= W, so the CFL condition is T * max(V, W) <= L. */
double params_max_wave_speed(const struct params *p)
{
    return fmax(p->v_kmh, p->w_kmh);
}

/*
 * The keys a failed check of params_check() names in d->field depends on
 * besides that key itself, comma-separated ("" if none): the keys that a
 * diagnostic should point at too, since any of them may be the one set
 * wrong.
 */
const char *params_check_related(const char *key)
{
    static const struct {
        const char *key, *related;
    } rel[] = {
        {"sigma", "p_jam"},
        {"cell_km", "road_km"},
        {"step_s", "v_kmh,w_kmh,cell_km"},
        {"duration_h", "step_s"},
        {"sigma_b", "sigma"},
        {"u_min_kmh", "v_kmh"},
        {"wave_detect_rho", "sigma,p_jam"},
        {"jam_speed_kmh", "v_kmh"},
        {"pass_u_kmh", "v_kmh"},
        {"pass_vehh", "pass_u_kmh"},
        {"guard_entry_km", "road_km"},
        {"q0_vehh", "v_kmh,sigma"},
        {"waves_max", "waves_min"},
        {"wave_start_max_h", "duration_h"},
        {"wave_rho_c_min", "sigma,p_jam"},
        {"wave_rho_c_max", "wave_rho_c_min,p_jam"},
        {"wave_spill_max_s", "wave_spill_min_s"},
        {"p_probe", "p_actuator"},
        {"gap_km", "road_km,v_kmh,duration_h"},
        /* the corridor's checks (core/corridor.c) */
        {"section_km", "road_km,cell_km"},
        {"section_lanes", "section_km,lanes_ref"},
        {"onramp_km", "road_km,cell_km"},
        {"onramp_t_h", "duration_h"},
        {"onramp_vehh", "onramp_km,onramp_t_h"},
        {"offramp_km", "road_km,cell_km,onramp_km"},
        {"offramp_share", "offramp_km"},
    };
    for (size_t i = 0; key && i < sizeof rel / sizeof rel[0]; i++)
        if (strcmp(rel[i].key, key) == 0)
            return rel[i].related;
    return "";
}

/* Capacity V*sigma, veh/h (both lanes). */
double params_capacity(const struct params *p)
{
    return p->v_kmh * p->sigma;
}

/* Discharge density of a jam of density rho_c (veh/km):
 * rho_d = (W/V)(P - (1 - alpha) sigma - alpha rho_c), veh/km. */
double params_rho_discharge(const struct params *p, double rho_c)
{
    return p->w_kmh / p->v_kmh * (p->p_jam - (1.0 - p->alpha) * p->sigma - p->alpha * rho_c);
}

/* Speed of a wave's head, lambda_d = -V(1 - alpha)sigma / (P - (1 - alpha)sigma),
 * km/h; negative (upstream).  About -33.3 km/h with the defaults. */
double params_lambda_d(const struct params *p)
{
    double s = (1.0 - p->alpha) * p->sigma;
    return -p->v_kmh * s / (p->p_jam - s);
}

/* Density held behind a moving bottleneck at speed u (km/h):
 * rho_b = (W P - (V - u)(sigma - sigma_b)) / (u + W), veh/km. */
double params_rho_bottleneck(const struct params *p, double u_kmh)
{
    return (p->w_kmh * p->p_jam - (p->v_kmh - u_kmh) * (p->sigma - p->sigma_b)) /
           (u_kmh + p->w_kmh);
}

double params_pass_flow(const struct params *p, double u_kmh)
{
    const int n = p->n_pass;
    if (n == 0)
        return (p->v_kmh - u_kmh) * (p->sigma - p->sigma_b);
    if (u_kmh <= p->pass_u_kmh[0])
        return p->pass_vehh[0];
    for (int k = 1; k < n; k++)
        if (u_kmh <= p->pass_u_kmh[k]) {
            double f = (u_kmh - p->pass_u_kmh[k - 1]) / (p->pass_u_kmh[k] - p->pass_u_kmh[k - 1]);
            return p->pass_vehh[k - 1] + f * (p->pass_vehh[k] - p->pass_vehh[k - 1]);
        }
    return p->pass_vehh[n - 1];
}

void params_for_plant(struct params *p, const char *plant)
{
    if (strcmp(p->model_plant, "any") == 0 || strcmp(p->model_plant, plant) == 0)
        return;
    p->n_pass = p->n_pass_flows = 0;
    p->jam_speed_kmh = 0.0;
}

/* Lower bound of TTS, q0/V * l * t_sim, veh*h: the free-flow density times
 * the road length times the simulated time. */
double params_tts_min(const struct params *p)
{
    return p->q0_vehh / p->v_kmh * p->road_km * p->duration_h;
}

double params_expected_cavs(const struct params *p)
{
    return (p->road_km + p->v_kmh * p->duration_h) / p->gap_km;
}

int params_n_signs(const struct params *p)
{
    double n = ceil(p->road_km / p->vsl_sign_spacing_km - PARAMS_INT_TOL);
    return n < 1.0 ? 1 : (int)n;
}
