/*
 * cavsim.c - the command-line program: main() and the dispatch of a
 * command from its table.  Each command is one file: cmd_run.c,
 * cmd_compare.c, cmd_sweep.c, cmd_summarize.c, cmd_merge.c,
 * cmd_calibrate.c and cli_ring.c; what they share is cli_common.h's.
 * Their options, help and the parsing are cli_options.h's (one table), the
 * plant and the trust rule cli_plant.h's, the stop at a signal
 * cli_stop.h's.  Every diagnostic from below is printed by the commands,
 * as one line "cavsim: file:line: field: reason".
 *
 * Exit status: 0 success; 2 bad input (usage, scenario, override, a
 * conflicting sweep file); 1 runtime failure (I/O, plant, memory);
 * 128 + signal when a run, compare or sweep is interrupted.
 */
#define _GNU_SOURCE /* fopencookie */
#include <errno.h>
#include <signal.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cavsim.h>

#include "cli/cli_common.h"
#include "cli/cli_ring.h"
#include "util/version.h"

#include <cavsim.h>

/* The commands, in the order of enum cli_command (their names and help: cli_commands[]);
 * each sees argv[0] = its name, prog the program's. */
static int (*const command_handler[CLI_COMMAND_COUNT])(const char *prog, int argc, char **argv) = {
    [CLI_RUN] = cmd_run,        [CLI_SWEEP] = cmd_sweep,       [CLI_SUMMARIZE] = cmd_summarize,
    [CLI_MERGE] = cmd_merge,    [CLI_COMPARE] = cmd_compare,   [CLI_CALIBRATE] = cmd_calibrate,
    [CLI_RING] = cli_ring_main, [CLI_FORECAST] = cmd_forecast,
};

/*
 * The leading "--plugin FILE" options (before the command, any number):
 * each shared object is loaded and registers its controllers
 * (cavsim_load_plugin) before the command runs.  Only the command line
 * loads code: a scenario or params.ini never names a plug-in (README,
 * "Trust").  Returns how many arguments they took, or -1 after the one
 * line saying why one failed.
 */
static int load_plugins(int argc, char **argv)
{
    int k = 1;
    while (k < argc && strncmp(argv[k], "--plugin", 8) == 0 &&
           (argv[k][8] == '\0' || argv[k][8] == '=')) {
        const char *path = argv[k][8] == '=' ? argv[k] + 9 : k + 1 < argc ? argv[k + 1] : NULL;
        char err[512];
        if (!path || !path[0]) {
            fprintf(stderr, "cavsim: --plugin: expected a shared object (--plugin FILE.so)\n");
            return -1;
        }
        if (cavsim_load_plugin(path, err, sizeof err) != CAVSIM_OK) {
            char safe[600];
            diag_escape(safe, sizeof safe, err);
            fprintf(stderr, "cavsim: --plugin: %s\n", safe);
            return -1;
        }
        k += argv[k][8] == '=' ? 1 : 2;
    }
    return k - 1;
}

/* The subcommand of argv[1], or the help/version of cavsim itself. */
static int dispatch(int argc, char **argv)
{
    int skip = load_plugins(argc, argv);
    if (skip < 0)
        return EXIT_INPUT;
    argv[skip] = argv[0];
    argc -= skip;
    argv += skip;
    if (argc < 2) {
        cli_help_main(stderr);
        return EXIT_INPUT;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
        cli_help_main(stdout);
        return 0;
    }
    if (strcmp(cmd, "--version") == 0 || strcmp(cmd, "version") == 0) {
        printf("cavsim %s (commit %s)\n", cavsim_version(), cavsim_commit());
        return 0;
    }
    int k = cli_command_find(cmd);
    if (k >= 0)
        return command_handler[k](argv[0], argc - 1, argv + 1);
    char safe[256];
    diag_escape(safe, sizeof safe, cmd);
    fprintf(stderr, "cavsim: unknown command '%s' (see 'cavsim --help')\n", safe);
    return EXIT_INPUT;
}

/*
 * Everything printed on stdout must have reached it: a full disk or a
 * closed pipe behind stdout is a failure (exit 1, with the reason), not a
 * silent loss.  stdio forgets the reason: once an implicit flush in the
 * middle of a long output has failed, the final fflush has nothing left to
 * write and errno says nothing.  So stdout is a stream whose every write(2)
 * goes through out_sink_write, which keeps the errno of the first that
 * failed; the sink lives in main.
 */
struct out_sink {
    int fd;
    int err; /* errno of the first failed write, 0 while none failed */
};

/* fopencookie's write: all of buf, or what was written (0 on an error,
 * which makes the stream's error flag set). */
static ssize_t out_sink_write(void *cookie, const char *buf, size_t n)
{
    struct out_sink *s = cookie;
    size_t done = 0;
    while (done < n) {
        ssize_t w = write(s->fd, buf + done, n - done);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0) {
            if (!s->err)
                s->err = w < 0 ? errno : EIO;
            break;
        }
        done += (size_t)w;
    }
    return (ssize_t)done;
}

/* stdout becomes a stream writing through s (buffered as stdio buffers fd
 * 1: by lines on a terminal, else in blocks of its st_blksize); returns the
 * stream stdout was, or NULL (stdout unchanged) if none could be made. */
static FILE *out_sink_open(struct out_sink *s)
{
    *s = (struct out_sink){STDOUT_FILENO, 0};
    FILE *f = fopencookie(s, "w", (cookie_io_functions_t){.write = out_sink_write});
    if (!f)
        return NULL;
    struct stat st;
    size_t size = fstat(s->fd, &st) == 0 && st.st_blksize > 0 ? (size_t)st.st_blksize : BUFSIZ;
    setvbuf(f, NULL, isatty(s->fd) ? _IOLBF : _IOFBF, size);
    FILE *was = stdout;
    stdout = f;
    return was;
}

/* Flushes stdout and closes was, the stream under it (so fd 1); returns 0,
 * or EXIT_RUNTIME after one line naming the first failed write's reason. */
static int close_stdout(const struct out_sink *s, FILE *was)
{
    errno = 0;
    bool failed = fflush(stdout) != 0 || ferror(stdout);
    int err = s->err ? s->err : errno;
    if (was) /* the sink stays open, empty: SUMO's C++ streams may hold it */
        stdout = was;
    errno = 0;
    if ((fflush(stdout) != 0 || ferror(stdout)) && !failed) {
        failed = true;
        err = errno;
    }
    if (fclose(stdout) != 0 && !failed) {
        failed = true;
        err = errno;
    }
    if (!failed)
        return 0;
    fprintf(stderr, "cavsim: stdout: write failed: %s\n",
            err ? strerror(err) : "error on the stream");
    return EXIT_RUNTIME;
}

int main(int argc, char **argv)
{
    opterr = 0; /* getopt's own message would be a second, unprefixed line */
    /* a file-size limit (ulimit -f) is a write error to report, not death */
    signal(SIGXFSZ, SIG_IGN);
    struct out_sink sink;
    FILE *was = out_sink_open(&sink);
    int status = dispatch(argc, argv);
    if (status != 0) { /* its one line is printed; nothing to add */
        fflush(stdout);
        fclose(was ? was : stdout);
    } else {
        status = close_stdout(&sink, was);
    }
    /* exit, not return: sink must outlive the flushes at exit (C++'s) */
    exit(status);
}
