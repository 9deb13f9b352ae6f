/*
 * cmd_calibrate.c - `cavsim calibrate`: SUMO's measured capacity,
 * discharge, jam density and q_pass(u) for the paper's segment, or a
 * corridor's bottlenecks, into FILE.csv, with the scenario lines that use
 * them printed (plant/calibrate.h measures).
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli_common.h"
#include "core/corridor.h"
#include "plant/calibrate.h"
#include "util/safefile.h"

/* The measured q_pass(u) as the scenario lines that use it, per lane. */
static void print_pass_table(const struct sumo_calibration *cal)
{
    for (int lane = 0; lane < 2; lane++) {
        printf("; actuator_lane = %d (%s):\npass_u_kmh =", lane, lane ? "left" : "right");
        for (int k = 0; k < CAL_PASS_POINTS; k++)
            printf("%s %.0f", k ? "," : "", cal->pass_u_kmh[k]);
        printf("\npass_vehh =");
        for (int k = 0; k < CAL_PASS_POINTS; k++)
            printf("%s %.0f", k ? "," : "", cal->pass_vehh[lane][k]);
        printf("\n");
    }
}

/* A corridor's measured bottlenecks as the scenario lines that use them. */
static void print_corridor_lines(const char *out_path, const struct sumo_corridor_calibration *cal)
{
    printf("calibration written to %s\n", out_path);
    if (cal->has_merge)
        printf("; on-ramp 1's merge at %.2f km on SUMO: capacity %.0f veh/h, discharge %.0f "
               "veh/h (drop %.3f), ramp %.0f veh/h\nmerge_priority = %.3f\n",
               cal->merge.x_km, cal->merge.capacity_vehh, cal->merge.discharge_vehh,
               1.0 - cal->merge.discharge_vehh / cal->merge.capacity_vehh, cal->merge.ramp_vehh,
               cal->merge.main_share);
    if (cal->has_drop) {
        printf("; the %d -> %d lane drop at %.2f km on SUMO: capacity %.0f veh/h, discharge "
               "%.0f veh/h (drop %.3f)\n",
               cal->drop.lanes_up, cal->drop.lanes_down, cal->drop.x_km, cal->drop.capacity_vehh,
               cal->drop.discharge_vehh, 1.0 - cal->drop.discharge_vehh / cal->drop.capacity_vehh);
        if (isnan(cal->alpha_fit))
            printf("; no alpha in [0, 1] gives that drop on the CTM\n");
        else
            printf("alpha = %.3f\n", cal->alpha_fit);
    }
    if (!cal->has_merge && !cal->has_drop)
        printf("; the corridor has no on-ramp and no lane drop: nothing measured\n");
}

/* Calibrate a corridor (its bottlenecks) or the paper's segment into f. */
static int calibrate_into(const struct plant_choice *pc, const struct params *p, FILE *f,
                          const char *out_path, struct diag *d)
{
    if (corridor_active(p)) {
        struct sumo_corridor_calibration cc;
        int rc = sumo_calibrate_corridor(&pc->sumo, p, f, &cc, d);
        if (rc == CAV_OK)
            print_corridor_lines(out_path, &cc);
        return rc;
    }
    struct sumo_calibration cal;
    int rc = sumo_calibrate(&pc->sumo, p, f, &cal, d);
    if (rc != CAV_OK)
        return rc;
    printf("calibration written to %s (capacity %.0f veh/h, discharge %.0f veh/h, jam %.0f "
           "veh/km, head %.1f km/h)\n",
           out_path, cal.capacity_vehh, cal.discharge_vehh, cal.jam_density, cal.head_speed_kmh);
    print_pass_table(&cal);
    return CAV_OK;
}

/* Parse calibrate's options into pc and *out_path; -1 to go on, else an exit status. */
static int parse_calibrate_args(int argc, char **argv, struct plant_choice *pc,
                                const char **out_path)
{
    struct cli_parser cp;
    cli_parser_init(&cp, CLI_CALIBRATE, argc, argv);
    struct diag d;
    diag_clear(&d);
    const char *v;
    int id, rc = CAV_OK;
    while ((id = cli_next(&cp, &v)) >= 0) {
        if (cli_shared_option(id, v, NULL, pc, &rc, &d)) {
            if (rc != CAV_OK)
                return cli_fail(rc, &d);
        } else if (id == CLI_OPT_OUT) {
            *out_path = v;
        }
    }
    if (id != CLI_END)
        return id == CLI_HELP ? 0 : EXIT_INPUT;
    if (argc - optind > 1)
        return cli_usage_error(CLI_CALIBRATE, "%s", "expected at most one SCENARIO file");
    if (!*out_path)
        return cli_usage_error(CLI_CALIBRATE, "%s", "--out FILE.csv is required");
    return -1;
}

int cmd_calibrate(const char *prog, int argc, char **argv)
{
    (void)prog;
    struct plant_choice pc;
    plant_choice_init(&pc);
    const char *out_path = NULL;
    int status = parse_calibrate_args(argc, argv, &pc, &out_path);
    if (status >= 0)
        return status;
    struct diag d;
    diag_clear(&d);
    struct scenario *s = malloc(sizeof *s);
    if (!s)
        return cli_fail(diag_set(&d, CAV_ENOMEM, NULL, 0, NULL, "out of memory"), &d);
    int rc = scenario_load(s, optind < argc ? argv[optind] : "scenarios/paper.ini", &d);
    if (rc == CAV_OK && corridor_active(&s->p) && pc.sumo.net_given) /* before FILE is touched */
        rc = diag_set(&d, CAV_EINVAL, pc.sumo.net_path, 0, "sumo-net",
                      "calibrate on a corridor runs the corridor's own network: leave out "
                      "--sumo-net");
    FILE *f = NULL;
    if (rc == CAV_OK && !(f = safefile_fopen(out_path, SAFEFILE_TRUNCATE, &d)))
        rc = CAV_EIO;
    if (rc == CAV_OK)
        rc = calibrate_into(&pc, &s->p, f, out_path, &d);
    if (f && fclose(f) != 0 && rc == CAV_OK)
        rc = diag_set(&d, CAV_EIO, out_path, 0, NULL, "write failed: %s", strerror(errno));
    free(s);
    if (rc != CAV_OK)
        return cli_fail(rc, &d);
    return 0;
}
