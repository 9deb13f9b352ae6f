/*
 * cmd_merge.c - `cavsim merge`: the shards of a sweep into one file
 * (batch/sweep_merge.h).
 */
#include "cli/cli_common.h"
#include "batch/sweep_merge.h"

int cmd_merge(const char *prog, int argc, char **argv)
{
    (void)prog;
    struct cli_parser cp;
    cli_parser_init(&cp, CLI_MERGE, argc, argv);
    const char *v;
    int id;
    while ((id = cli_next(&cp, &v)) >= 0)
        ; /* merge has no option but --help */
    if (id != CLI_END)
        return id == CLI_HELP ? 0 : EXIT_INPUT;
    if (argc - optind < 2)
        return cli_usage_error(CLI_MERGE, "%s", "expected OUT.csv and at least one input");
    for (int k = optind; k < argc; k++)
        if (!argv[k][0])
            return cli_usage_error(CLI_MERGE, "%s", "expected file names, got an empty path");
    char cmdline[8192];
    cli_join_argv(cmdline, sizeof cmdline, argc, argv);
    struct diag d;
    diag_clear(&d);
    int rc = sweep_merge(argv[optind], (const char *const *)argv + optind + 1, argc - optind - 1,
                         cmdline, &d);
    return rc == CAV_OK ? 0 : cli_fail(rc, &d);
}
