/*
 * cli_plant.c - the plant of a command line and the trust rule for its
 * options (see cli_plant.h).
 */
#include "cli/cli_plant.h"

#include <string.h>

#include "plant/plant_factory.h"
#include "plant/plant_registry.h"

int cli_plant_option(struct plant_choice *pc, const struct cli_option *o, const char *value,
                     struct diag *d)
{
    pc->sumo_option_seen = true;
    if (!value)
        value = "1"; /* --gui */
    if (pc->n_opts >= RUN_RECORD_OPTS_MAX)
        return diag_set(d, CAV_EINVAL, NULL, 0, o->name, "more than %d SUMO options",
                        RUN_RECORD_OPTS_MAX);
    pc->opt_key[pc->n_opts] = o->name;
    pc->opt_val[pc->n_opts++] = value;
    return sumo_options_set(&pc->sumo, o->name, value, d);
}

void plant_choice_init(struct plant_choice *pc)
{
    memset(pc, 0, sizeof *pc);
    sumo_options_default(&pc->sumo);
}

/* Open the factory of plant `name` (with pc's options if it takes them). */
int plant_open(struct plant_choice *pc, const char *name, const struct plant_factory **pf,
               struct diag *d)
{
    const struct plant_kind *k;
    int rc = plant_resolve(name, false, "--plant", &k, d);
    if (rc == CAV_OK)
        rc = plant_factory_make(k, k->caps.options ? &pc->sumo : NULL, &pc->factory, d);
    pc->factory_made = true; /* released either way */
    if (rc == CAV_OK)
        *pf = &pc->factory;
    return rc;
}

/* The plant the command line asks for (plant_resolve's rule). */
int plant_choose(struct plant_choice *pc, const struct plant_factory **pf, struct diag *d)
{
    const struct plant_kind *k;
    int rc = plant_resolve(pc->name, pc->sumo_option_seen, "--plant", &k, d);
    return rc == CAV_OK ? plant_open(pc, k->name, pf, d) : rc;
}

void plant_choice_release(struct plant_choice *pc)
{
    if (pc->factory_made)
        plant_factory_release(&pc->factory);
    pc->factory_made = false;
}

/* Whether the command line gave SUMO option key (pc's first n_typed options). */
static bool typed_option(const struct plant_choice *pc, int n_typed, const char *key)
{
    for (int i = 0; i < n_typed; i++)
        if (strcmp(pc->opt_key[i], key) == 0)
            return true;
    return false;
}

/*
 * Take what rec (the #@run lines of a params.ini) says of the plant into
 * pc, under what the command line gave: the recorded plant unless --plant
 * or a SUMO option was typed, and, when the plant is the recorded SUMO,
 * the recorded SUMO options first and the typed ones over them.  A
 * recorded option a file may not set is never applied: the command line's
 * own value stands in for it, or, if none was typed, it goes into *rf.
 */
int plant_choice_take_record(struct plant_choice *pc, const struct run_record *rec,
                             struct refused *rf, struct diag *d)
{
    rf->n = 0;
    if (!rec->plant[0])
        return CAV_OK;
    if (!pc->name && !pc->sumo_option_seen)
        pc->name = rec->plant;
    const struct plant_kind *k = plant_find(pc->name), *opt = plant_with_options();
    if (!pc->name) /* SUMO options typed, no --plant: the plant that takes them */
        k = opt;
    if (!k || !k->caps.options || k != plant_find(rec->plant))
        return CAV_OK; /* options apply to the recorded plant only, if it takes them */
    int n_typed = pc->n_opts, n_file = 0;
    const char *key[RUN_RECORD_OPTS_MAX], *val[RUN_RECORD_OPTS_MAX];
    for (int i = 0; i < rec->n_opts; i++) {
        if (cli_file_may_set(rec->opt_key[i])) {
            key[n_file] = rec->opt_key[i];
            val[n_file++] = rec->opt_val[i];
        } else if (!typed_option(pc, n_typed, rec->opt_key[i]) &&
                   !(strcmp(rec->opt_key[i], "gui") == 0 && strcmp(rec->opt_val[i], "0") == 0)) {
            rf->i[rf->n++] = i;
        }
    }
    if (n_typed + n_file > RUN_RECORD_OPTS_MAX)
        return diag_set(d, CAV_EINVAL, NULL, 0, NULL, "more than %d SUMO options",
                        RUN_RECORD_OPTS_MAX);
    memmove(pc->opt_key + n_file, pc->opt_key, (size_t)n_typed * sizeof pc->opt_key[0]);
    memmove(pc->opt_val + n_file, pc->opt_val, (size_t)n_typed * sizeof pc->opt_val[0]);
    for (int i = 0; i < n_file; i++) {
        pc->opt_key[i] = key[i];
        pc->opt_val[i] = val[i];
    }
    pc->n_opts += n_file;
    sumo_options_default(&pc->sumo);
    for (int i = 0; i < pc->n_opts; i++) {
        int rc = sumo_options_set(&pc->sumo, pc->opt_key[i], pc->opt_val[i], d);
        if (rc != CAV_OK)
            return rc;
    }
    return CAV_OK;
}

/* w as one shell word (single-quoted unless plain), control characters escaped. */
static void print_shell_word(FILE *f, const char *w)
{
    char safe[4 * RUN_RECORD_VALUE_MAX + 8];
    diag_escape(safe, sizeof safe, w);
    static const char plain[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"
                                "_./:=,+-@%";
    fputc(' ', f);
    if (safe[0] && strspn(safe, plain) == strlen(safe)) {
        fputs(safe, f);
        return;
    }
    fputc('\'', f);
    for (const char *p = safe; *p; p++)
        if (*p == '\'')
            fputs("'\\''", f);
        else
            fputc(*p, f);
    fputc('\'', f);
}

/*
 * The refusal of a file's options (rf, from path): one line per option
 * naming the file, its line and the option, then the command line that
 * redoes the run with them typed.  Returns EXIT_INPUT.
 */
int refuse_file_options(const char *prog, int argc, char **argv, const char *path,
                        const struct run_record *rec, const struct refused *rf)
{
    char file[512];
    diag_escape(file, sizeof file, path);
    for (int k = 0; k < rf->n; k++) {
        int i = rf->i[k];
        fprintf(stderr,
                "cavsim: %s:%ld: %s: not applied: a file may not start a program, open a "
                "connection or name a path; only the command line can (README, Trust)\n",
                file, rec->opt_line[i], rec->opt_key[i]);
    }
    fprintf(stderr, "cavsim: %s: to redo this run, check those values and type:", file);
    print_shell_word(stderr, prog);
    for (int k = 0; k < argc; k++) /* argv[0] is the command's name */
        print_shell_word(stderr, argv[k]);
    for (int k = 0; k < rf->n; k++) {
        int i = rf->i[k];
        char opt[40];
        snprintf(opt, sizeof opt, "--%s", rec->opt_key[i]);
        print_shell_word(stderr, opt);
        if (strcmp(rec->opt_key[i], "gui") != 0)
            print_shell_word(stderr, rec->opt_val[i]);
    }
    fputc('\n', stderr);
    return 2; /* bad input */
}

/* SUMO's own outputs of a run-like command go under DIR/sumo. */
int plant_choice_output_root(struct plant_choice *pc, const char *dir, struct diag *d)
{
    size_t size = sizeof pc->sumo.output_root;
    int n = snprintf(pc->sumo.output_root, size, "%s/sumo", dir);
    if (n < 0 || (size_t)n >= size)
        return diag_set(d, CAV_EINVAL, dir, 0, "sumo-output", "path too long");
    return CAV_OK;
}

/* The record of a run of case cc on plant pf_name with pc's SUMO options
 * (run_record_fill, the one maker). */
void run_record_make(struct run_record *rec, enum control_case cc, const char *pf_name,
                     const struct plant_choice *pc)
{
    run_record_fill(rec, control_case_name(cc), pf_name, pc->n_opts, pc->opt_key, pc->opt_val);
}
