/*
 * cmd_summarize.c - `cavsim summarize`: the table of medians of a sweep
 * file (batch/summarize.h), or its CSV with --csv.
 */
#include <stdio.h>

#include "cli/cli_common.h"
#include "batch/summarize.h"

int cmd_summarize(const char *prog, int argc, char **argv)
{
    (void)prog;
    struct cli_parser cp;
    cli_parser_init(&cp, CLI_SUMMARIZE, argc, argv);
    struct summarize_options o = {false, -1, NULL};
    const char *v;
    int id;
    while ((id = cli_next(&cp, &v)) >= 0) {
        o.csv |= id == CLI_OPT_CSV;
        if (id != CLI_OPT_AGAINST)
            continue;
        o.against = control_case_parse(v); /* a case, or a controller's name */
        o.against_controller = o.against < 0 && controller_find_variant(v) ? v : NULL;
        if (o.against < 0 && !o.against_controller)
            return cli_usage_error(CLI_SUMMARIZE, "--against: not a case: %s, nor a controller", v);
    }
    if (id != CLI_END)
        return id == CLI_HELP ? 0 : EXIT_INPUT;
    if (optind != argc - 1)
        return cli_usage_error(CLI_SUMMARIZE, "%s", "expected exactly one FILE.csv");
    struct diag d;
    diag_clear(&d);
    int rc = summarize_file_opts(argv[optind], &o, stdout, &d);
    return rc == CAV_OK ? 0 : cli_fail(rc, &d);
}
