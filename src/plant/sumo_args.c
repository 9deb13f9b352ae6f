/*
 * sumo_args.c - the files and SUMO's options of one run (see sumo_args.h).
 */
#include "plant/sumo_args.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "util/safefile.h"
#include "plant/sumo_net.h"

/* dir/edgedata.add.xml: SUMO's meandata, traffic and emission totals per
 * edge and minute (file names relative to it). */
static int write_edgedata_def(const char *path, struct diag *d)
{
    FILE *f = safefile_fopen(path, SAFEFILE_TRUNCATE, d);
    if (!f)
        return CAV_EIO;
    int bad =
        fputs("<additional>\n"
              "    <edgeData id=\"traffic\" file=\"edgedata.xml\" period=\"60\"/>\n"
              "    <edgeData id=\"emissions\" type=\"emissions\" file=\"edgedata_emissions.xml\" "
              "period=\"60\"/>\n"
              "</additional>\n",
              f) < 0;
    if (fclose(f) != 0 || bad)
        return diag_set(d, CAV_EIO, path, 0, NULL, "write failed");
    return CAV_OK;
}

/* The options that write SUMO's own files (opt->outputs) into out_dir. */
static int output_args(const struct sumo_options *o, const char *out_dir, double period_s,
                       struct sumo_args *a, int *n, struct diag *d)
{
    unsigned bits = o->outputs;
    snprintf(a->period, sizeof a->period, "%g", period_s);
    snprintf(a->begin, sizeof a->begin, "%g", o->step_length_s); /* plant time 0 */
    int f = 0;
#define OUT_FILE(name)                                                                             \
    (snprintf(a->files[f], sizeof a->files[f], "%s/%s", out_dir, name), a->files[f++])
    if (bits & SUMO_OUT_FCD) {
        a->argv[(*n)++] = "--fcd-output";
        a->argv[(*n)++] = OUT_FILE("fcd.xml");
        a->argv[(*n)++] = "--device.fcd.period"; /* at the plant's steps */
        a->argv[(*n)++] = a->period;
        a->argv[(*n)++] = "--device.fcd.begin";
        a->argv[(*n)++] = a->begin;
    }
    if (bits & SUMO_OUT_TRIPINFO) {
        a->argv[(*n)++] = "--tripinfo-output";
        a->argv[(*n)++] = OUT_FILE("tripinfo.xml");
        a->argv[(*n)++] = "--tripinfo-output.write-unfinished";
    }
    if (bits & SUMO_OUT_EMISSIONS) {
        a->argv[(*n)++] = "--emission-output";
        a->argv[(*n)++] = OUT_FILE("emissions.xml");
        a->argv[(*n)++] = "--device.emissions.period";
        a->argv[(*n)++] = a->period;
        a->argv[(*n)++] = "--device.emissions.begin";
        a->argv[(*n)++] = a->begin;
    }
    if (bits & (SUMO_OUT_TRIPINFO | SUMO_OUT_EMISSIONS)) {
        a->argv[(*n)++] = "--device.emissions.probability"; /* emissions in tripinfo too */
        a->argv[(*n)++] = "1";
    }
    if (bits & SUMO_OUT_SUMMARY) {
        a->argv[(*n)++] = "--summary-output";
        a->argv[(*n)++] = OUT_FILE("summary.xml");
    }
    if (bits & SUMO_OUT_EDGEDATA) {
        const char *def = OUT_FILE("edgedata.add.xml");
        int rc = write_edgedata_def(def, d);
        if (rc != CAV_OK)
            return rc;
        size_t len = strlen(a->additional);
        snprintf(a->additional + len, sizeof a->additional - len, ",%s", def);
    }
#undef OUT_FILE
    return CAV_OK;
}

/* sumo-gui's own options: start at once, quit at the end, the view. */
static void gui_args(const char *net, struct sumo_args *a, int *n)
{
    a->argv[(*n)++] = "--start";
    a->argv[(*n)++] = "--quit-on-end";
    /* the view: colours, vehicles exaggerated (sumo_net/gui.view.xml) */
    const char *slash = strrchr(net, '/');
    int dir = slash ? (int)(slash - net + 1) : 0;
    snprintf(a->gui_settings, sizeof a->gui_settings, "%.*s" SUMO_GUI_SETTINGS, dir, net);
    if (access(a->gui_settings, R_OK) == 0) {
        a->argv[(*n)++] = "--gui-settings-file";
        a->argv[(*n)++] = a->gui_settings;
    }
    snprintf(a->window, sizeof a->window, "%d,%d", SUMO_GUI_WIDTH, SUMO_GUI_HEIGHT);
    a->argv[(*n)++] = "--window-size";
    a->argv[(*n)++] = a->window;
}

int sumo_args_build(struct sumo_args *a, const struct sumo_options *o, const struct params *p,
                    const struct draw *dr, const struct sumo_run_files *f, struct diag *d)
{
    memset(a, 0, sizeof *a);
    const char *net = f->net, *vtypes = f->vtypes, *out_dir = f->out_dir;
    int n = 0;
    snprintf(a->step, sizeof a->step, "%g", o->step_length_s);
    snprintf(a->seed, sizeof a->seed, "%d", (int)(dr->seed % 2147483647ULL));
    snprintf(a->additional, sizeof a->additional, "%s", vtypes);
    const char *fixed[] = {"-n",      net, "--step-length",       a->step, "--seed", a->seed,
                           "--begin", "0", PLANT_SUMO_COMMON_ARGS};
    for (size_t k = 0; k < sizeof fixed / sizeof fixed[0]; k++)
        a->argv[n++] = fixed[k];
    a->argv[n++] = "-a";
    a->argv[n++] = a->additional;
    if (out_dir[0]) {
        int rc = output_args(o, out_dir, p->step_s, a, &n, d);
        if (rc != CAV_OK)
            return rc;
    }
    if (o->gui && !o->connect_host[0])
        gui_args(net, a, &n);
    memcpy(a->extra, o->extra_args, sizeof a->extra);
    a->extra[sizeof a->extra - 1] = '\0';
    char *save = NULL;
    for (char *tok = strtok_r(a->extra, " \t", &save); tok; tok = strtok_r(NULL, " \t", &save)) {
        if (n >= SUMO_ARGV_MAX - 34)
            return diag_set(d, CAV_EINVAL, NULL, 0, "sumo-args", "too many SUMO options");
        a->argv[n++] = tok;
    }
    a->argc = n;
    return CAV_OK;
}

/* The directory root/label (made), into out; "" when root is "". */
static int run_files_dir(const char *root, const char *label, char *out, size_t size,
                         struct diag *d)
{
    out[0] = '\0';
    if (!root[0])
        return CAV_OK;
    int n = snprintf(out, size, "%s/%s", root, label[0] ? label : "run");
    if (n < 0 || (size_t)n >= size)
        return diag_set(d, CAV_EIO, root, 0, NULL, "path too long");
    return safefile_mkdirs(out, d);
}

int sumo_run_files(const struct sumo_options *o, double road_km, const char *drivers,
                   const char *label, struct sumo_run_files *f, struct diag *d)
{
    memset(f, 0, sizeof *f);
    /* files first: a clear CAV_EIO beats SUMO's message */
    sumo_options_vtypes(o, drivers, f->vtypes, sizeof f->vtypes);
    if (access(o->net_path, R_OK) != 0)
        return diag_set(d, CAV_EIO, o->net_path, 0, "sumo-net",
                        "cannot read the SUMO network: %s (build it with make, or give "
                        "--sumo-net)",
                        strerror(errno));
    if (access(f->vtypes, R_OK) != 0)
        return diag_set(d, CAV_EIO, f->vtypes, 0, "sumo-vtypes",
                        "cannot read the SUMO vehicle types: %s", strerror(errno));
    /* the network for this road length, built beside the default one */
    int rc = CAV_OK;
    if (o->net_given)
        snprintf(f->net, sizeof f->net, "%s", o->net_path);
    else if ((rc = sumo_net_for_road(o->net_path, road_km, f->net, sizeof f->net, d)) != CAV_OK)
        return rc;
    if (o->outputs && !o->output_root[0])
        return diag_set(d, CAV_EINVAL, NULL, 0, "sumo-output", "no directory for SUMO's outputs");
    if ((rc = run_files_dir(o->outputs ? o->output_root : "", label, f->out_dir, sizeof f->out_dir,
                            d)) != CAV_OK)
        return rc;
    return run_files_dir(o->shots_root, label, f->shots_dir, sizeof f->shots_dir, d);
}
