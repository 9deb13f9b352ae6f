/*
 * sumo_spawn.h - starting SUMO's programs (sumo, sumo-gui, netconvert) as
 * children that die with cavsim and inherit nothing from it.
 *
 * The rule (issue 23): every child cavsim starts dies with it, whatever
 * signal ends it and whenever; no descriptor of cavsim leaks into a child;
 * nothing is left in the temporary directory.  So a child started here
 *   - gets SIGKILL when the thread that started it ends (Linux
 *     PR_SET_PDEATHSIG; the parent is checked again after the prctl, so a
 *     cavsim killed between fork and prctl leaves no child either).  That
 *     thread is the calling one: cavsim calls this from its main thread (a
 *     sweep worker's main thread), which ends only with the process;
 *     libsumo's threads never start a child;
 *   - has exactly descriptors 0 (/dev/null), 1 and 2 (both out_fd): every
 *     other one is closed before exec, whatever its close-on-exec flag;
 *   - starts with every signal at its default action and none blocked
 *     (an ignored SIGPIPE, SIGINT or SIGTERM of cavsim is not passed on).
 * Its messages go to an unnamed file (sumo_spawn_log): it has no name in
 * $TMPDIR at any moment, so a cavsim killed at any point leaves none.
 *
 * Used by the SUMO shim (C++, compiled into each shim module) and by
 * sumo_net.c; nothing here prints.
 */
#ifndef CAVSIM_SUMO_SPAWN_H
#define CAVSIM_SUMO_SPAWN_H

#include <stddef.h>
#include <sys/types.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Start file (looked up in PATH when it has no '/') with argv and envp
 * (NULL-terminated; argv[0] is what the child sees as its name).  Its stdin
 * is /dev/null, its stdout and stderr out_fd.  Returns the child's pid, or
 * -errno: why it could not be started (fork failed, or exec failed in the
 * child: ENOENT for a program not found, EACCES, ...).  The caller reaps
 * the child (waitpid). */
pid_t sumo_spawn(const char *file, char *const argv[], char *const envp[], int out_fd);

/* A new unnamed file, open read-write and close-on-exec, for a child's
 * messages: O_TMPFILE in $TMPDIR (else /tmp), or where the file system
 * lacks it, a mkstemp file "cavsim-sumo-XXXXXX" unlinked at once.  Returns
 * the descriptor or -errno. */
int sumo_spawn_log(void);

/* The whole of the file open at fd (read from offset 0, the descriptor's
 * offset unchanged), NUL-terminated, in a malloc'ed buffer the caller
 * frees; *len its length without the NUL.  NULL if it cannot be read. */
char *sumo_spawn_log_text(int fd, size_t *len);

#ifdef __cplusplus
}
#endif

#endif
