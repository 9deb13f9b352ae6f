/*
 * test_cli_options.c - the invariants of the command line's option table
 * (src/cli/cli_options.h):
 *  - every long option name is unique, and only letters, digits and '-';
 *  - each command's getopt table holds exactly its options, a value
 *    required exactly where the help names one;
 *  - each command's help shows each of its options ("  --name"), and no
 *    option it does not take;
 *  - the trust rule (README, "Trust"): a file may set only the four SUMO
 *    numbers and output list listed here by hand; every option that starts
 *    a program, opens a connection or names a path is marked so, as is
 *    every option that is no SUMO option;
 *  - every command is found by its name, and nothing else is.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli_options.h"

static void test_names_unique(void **state)
{
    (void)state;
    for (int i = 0; i < CLI_OPT_COUNT; i++) {
        const char *n = cli_options[i].name;
        assert_non_null(n);
        assert_true(n[0] != '\0' && n[0] != '-');
        for (const char *p = n; *p; p++)
            assert_true(isalnum((unsigned char)*p) || *p == '-');
        for (int j = 0; j < i; j++)
            if (strcmp(n, cli_options[j].name) == 0)
                fail_msg("option --%s is in the table twice (rows %d and %d)", n, j, i);
        assert_non_null(cli_options[i].help);
        assert_true(cli_options[i].commands != 0);
    }
}

static void test_getopt_tables(void **state)
{
    (void)state;
    char *argv[] = {"x", NULL};
    for (int c = 0; c < CLI_COMMAND_COUNT; c++) {
        struct cli_parser cp;
        cli_parser_init(&cp, (enum cli_command)c, 1, argv);
        int n = 0;
        for (int i = 0; i < CLI_OPT_COUNT; i++) {
            if (!(cli_options[i].commands & CLI_BIT(c)))
                continue;
            const struct option *o = &cp.longopts[n++];
            assert_non_null(o->name);
            assert_string_equal(o->name, cli_options[i].name);
            assert_int_equal(o->has_arg, cli_options[i].value ? required_argument : no_argument);
            assert_null(o->flag);
        }
        assert_null(cp.longopts[n].name); /* nothing more */
        /* every command takes --help */
        assert_true(cli_options[CLI_OPT_HELP].commands & CLI_BIT(c));
    }
}

/* cmd's help as a string (the caller frees it). */
static char *help_of(enum cli_command cmd)
{
    char *buf = NULL;
    size_t size = 0;
    FILE *f = open_memstream(&buf, &size);
    assert_non_null(f);
    cli_help_command(f, cmd);
    assert_int_equal(fclose(f), 0);
    return buf;
}

/* Whether help h has a line of option o: "  --name VALUE" or "  --name " */
static bool help_shows(const char *h, const struct cli_option *o)
{
    char line[96];
    snprintf(line, sizeof line, "\n  --%s%s%s", o->name, o->value ? " " : "",
             o->value ? o->value : " ");
    return strstr(h, line) != NULL;
}

static void test_help_shows_each_option(void **state)
{
    (void)state;
    for (int c = 0; c < CLI_COMMAND_COUNT; c++) {
        char *h = help_of((enum cli_command)c);
        char usage[64];
        snprintf(usage, sizeof usage, "usage: cavsim %s ", cli_commands[c].name);
        assert_true(strncmp(h, usage, strlen(usage)) == 0);
        for (int i = 0; i < CLI_OPT_COUNT; i++) {
            bool shown = help_shows(h, &cli_options[i]);
            bool takes = cli_options[i].commands & CLI_BIT(c);
            if (takes && !shown)
                fail_msg("%s --help lacks --%s", cli_commands[c].name, cli_options[i].name);
            if (!takes && shown)
                fail_msg("%s --help shows --%s, which it does not take", cli_commands[c].name,
                         cli_options[i].name);
        }
        free(h);
    }
}

static void test_trust(void **state)
{
    (void)state;
    /* README, "Trust": what a file may set, listed by hand */
    static const char *const may[] = {"sumo-step", "sumo-depart-speed", "sumo-gate-speed",
                                      "sumo-output"};
    /* what starts a program, opens a connection or names a path */
    static const char *const may_not[] = {"sumo-backend", "gui",         "sumo-binary",
                                          "sumo-connect", "sumo-args",   "sumo-net",
                                          "sumo-net-dir", "sumo-vtypes", "screenshots"};
    int n_may = 0;
    for (size_t k = 0; k < sizeof may / sizeof may[0]; k++) {
        assert_non_null(cli_sumo_option(may[k]));
        assert_true(cli_file_may_set(may[k]));
    }
    for (size_t k = 0; k < sizeof may_not / sizeof may_not[0]; k++) {
        const struct cli_option *o = cli_sumo_option(may_not[k]);
        assert_non_null(o);
        assert_false(o->file_may_set);
        assert_false(cli_file_may_set(may_not[k]));
    }
    for (int i = 0; i < CLI_OPT_COUNT; i++) {
        if (cli_options[i].file_may_set) {
            n_may++;
            assert_true(cli_options[i].sumo); /* a file's #@run lines carry SUMO options only */
        }
    }
    assert_int_equal(n_may, 4);
    int n_sumo = 0;
    for (int i = 0; i < CLI_OPT_COUNT; i++)
        n_sumo += cli_options[i].sumo;
    assert_int_equal(n_sumo,
                     (int)(sizeof may / sizeof may[0] + sizeof may_not / sizeof may_not[0]));
    assert_false(cli_file_may_set("seed")); /* not a SUMO option */
    assert_false(cli_file_may_set("unknown"));
}

static void test_commands(void **state)
{
    (void)state;
    for (int c = 0; c < CLI_COMMAND_COUNT; c++) {
        assert_int_equal(cli_command_find(cli_commands[c].name), c);
        assert_true(cli_commands[c].summary[0] != '\0');
    }
    assert_int_equal(cli_command_find("bogus"), -1);
    assert_int_equal(cli_command_find(""), -1);
    assert_int_equal(cli_command_find("--help"), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names_unique),
        cmocka_unit_test(test_getopt_tables),
        cmocka_unit_test(test_help_shows_each_option),
        cmocka_unit_test(test_trust),
        cmocka_unit_test(test_commands),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
