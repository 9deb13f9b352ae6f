/*
 * calibrate_report.c - `cavsim calibrate`'s measurement and the scenario
 * lines it prints (see calibrate.h, calibrate_run): the command line only
 * parses, keeps FILE safe and prints what this writes.
 */
#include "plant/calibrate.h"

#include <math.h>

#include "core/corridor.h"

/* The measured q_pass(u) as the scenario lines that use it, per lane. */
static void print_pass_table(FILE *out, const struct sumo_calibration *cal)
{
    for (int lane = 0; lane < 2; lane++) {
        fprintf(out, "; actuator_lane = %d (%s):\npass_u_kmh =", lane, lane ? "left" : "right");
        for (int k = 0; k < CAL_PASS_POINTS; k++)
            fprintf(out, "%s %.0f", k ? "," : "", cal->pass_u_kmh[k]);
        fprintf(out, "\npass_vehh =");
        for (int k = 0; k < CAL_PASS_POINTS; k++)
            fprintf(out, "%s %.0f", k ? "," : "", cal->pass_vehh[lane][k]);
        fprintf(out, "\n");
    }
}

/* A corridor's measured bottlenecks as the scenario lines that use them. */
static void print_corridor_lines(FILE *out, const char *shown,
                                 const struct sumo_corridor_calibration *cal)
{
    fprintf(out, "calibration written to %s\n", shown);
    if (cal->has_merge)
        fprintf(out,
                "; on-ramp 1's merge at %.2f km on SUMO: capacity %.0f veh/h, discharge %.0f "
                "veh/h (drop %.3f), ramp %.0f veh/h\nmerge_priority = %.3f\n",
                cal->merge.x_km, cal->merge.capacity_vehh, cal->merge.discharge_vehh,
                1.0 - cal->merge.discharge_vehh / cal->merge.capacity_vehh, cal->merge.ramp_vehh,
                cal->merge.main_share);
    if (cal->has_drop) {
        fprintf(out,
                "; the %d -> %d lane drop at %.2f km on SUMO: capacity %.0f veh/h, discharge "
                "%.0f veh/h (drop %.3f)\n",
                cal->drop.lanes_up, cal->drop.lanes_down, cal->drop.x_km, cal->drop.capacity_vehh,
                cal->drop.discharge_vehh, 1.0 - cal->drop.discharge_vehh / cal->drop.capacity_vehh);
        if (isnan(cal->alpha_fit))
            fprintf(out, "; no alpha in [0, 1] gives that drop on the CTM\n");
        else
            fprintf(out, "alpha = %.3f\n", cal->alpha_fit);
    }
    if (!cal->has_merge && !cal->has_drop)
        fprintf(out, "; the corridor has no on-ramp and no lane drop: nothing measured\n");
}

int calibrate_run(const struct sumo_options *opt, const struct params *p, FILE *csv, FILE *lines,
                  const char *shown, struct diag *d)
{
    if (corridor_active(p)) {
        struct sumo_corridor_calibration cc;
        int rc = sumo_calibrate_corridor(opt, p, csv, &cc, d);
        if (rc == CAV_OK)
            print_corridor_lines(lines, shown, &cc);
        return rc;
    }
    struct sumo_calibration cal;
    int rc = sumo_calibrate(opt, p, csv, &cal, d);
    if (rc != CAV_OK)
        return rc;
    fprintf(lines,
            "calibration written to %s (capacity %.0f veh/h, discharge %.0f veh/h, jam %.0f "
            "veh/km, head %.1f km/h)\n",
            shown, cal.capacity_vehh, cal.discharge_vehh, cal.jam_density, cal.head_speed_kmh);
    print_pass_table(lines, &cal);
    return CAV_OK;
}
