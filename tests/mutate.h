/*
 * mutate.h -- seeded single-byte and single-bit mutations of a table file, and the verdict
 * on one mutated copy: through the loader in this process (mutate_load) or through a real
 * program, saw-sim info or lookup, in a child with a time limit (mutate_program). Shared by
 * tests/test_table.c (a short run in `make test`) and tests/mutate_table.c (`make mutate`).
 *
 * A mutation changes one byte anywhere in the file: half the time one bit of it, else the
 * whole byte to another value; the position is uniform over the file, or (one time in
 * two) uniform over its first and last 16 KiB, where HDF5 keeps most of its metadata in a
 * large table. Every mutated table must be refused, with one line naming the file, without
 * a crash, a hang, a sanitizer report or a change to the file.
 */
#ifndef SAW_TESTS_MUTATE_H
#define SAW_TESTS_MUTATE_H

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "saw/table.h"

typedef struct mutation {
    size_t at;         /* [bytes] offset of the changed byte */
    unsigned char was; /* its value in the real table */
    unsigned char now; /* its value in the mutated copy */
} mutation;

/* splitmix64 (Steele, Lea & Flood 2014): deterministic for a given seed on every platform. */
static inline uint64_t mutate_rand(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/* Pick the next mutation of buf[0..len) (len > 0); buf itself is not changed. */
static inline mutation mutate_pick(const unsigned char *buf, size_t len, uint64_t *state)
{
    const size_t edge = 16384;
    size_t at;
    uint64_t r = mutate_rand(state);
    if ((r & 1) || len <= 2 * edge)
        at = (size_t)(mutate_rand(state) % len);
    else {
        at = (size_t)(mutate_rand(state) % (2 * edge));
        if (at >= edge)
            at = len - 2 * edge + at;
    }
    mutation m = {at, buf[at], buf[at]};
    if (r & 2)
        m.now = (unsigned char)(m.was ^ (1u << (mutate_rand(state) % 8)));
    else
        m.now = (unsigned char)(m.was ^ (1 + mutate_rand(state) % 255)); /* any other value */
    return m;
}

/* Write the real table to path (once), then apply and undo mutations in place. */
static inline int mutate_write(const char *path, const unsigned char *buf, size_t len)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    int ok = fwrite(buf, 1, len, f) == len;
    return fclose(f) == 0 && ok ? 0 : -1;
}

static inline int mutate_put(const char *path, size_t at, unsigned char value)
{
    int fd = open(path, O_WRONLY | O_CLOEXEC);
    int ok = fd >= 0 && pwrite(fd, &value, 1, (off_t)at) == 1;
    if (fd >= 0)
        ok &= close(fd) == 0;
    return ok ? 0 : -1;
}

/* 1 if the file at path holds exactly orig[0..len) with mutation m applied. */
static inline int mutate_same(const char *path, const unsigned char *orig, size_t len,
                              const mutation *m)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return 0;
    static unsigned char chunk[1 << 16];
    size_t off = 0, n;
    int same = 1;
    while (same && (n = fread(chunk, 1, sizeof chunk, f)) > 0) {
        if (off + n > len) {
            same = 0;
            break;
        }
        if (m->at >= off && m->at < off + n) {
            same = chunk[m->at - off] == m->now;
            chunk[m->at - off] = m->was; /* compare the rest with the original */
        }
        same = same && memcmp(chunk, orig + off, n) == 0;
        off += n;
    }
    fclose(f);
    return same && off == len;
}

/* The loader on the mutated copy at path (orig with m applied). Returns NULL if it was
 * refused properly, else what went wrong (in why). */
static inline const char *mutate_load(const char *path, const unsigned char *orig, size_t len,
                                      const mutation *m, char why[600])
{
    saw_table *t = NULL;
    saw_error e;
    saw_error_clear(&e);
    int rc = saw_table_load(&t, path, NULL, &e);
    if (rc == SAW_OK) {
        saw_table_free(t);
        snprintf(why, 600, "accepted");
    } else if (t != NULL || !strstr(e.msg, path) || strchr(e.msg, '\n')) {
        snprintf(why, 600, "refused without one line naming the file: '%s'", e.msg);
    } else if (!mutate_same(path, orig, len, m)) {
        snprintf(why, 600, "the file changed");
    } else {
        return NULL;
    }
    return why;
}

/* Run prog ("info" or "lookup", one CSV row on stdin) on the mutated copy at path, killed
 * after limit_s. Returns NULL if it refused properly, else what went wrong (in why). errf
 * is a scratch file for the child's stderr. */
static inline const char *mutate_program(const char *saw_sim, const char *cmd, const char *path,
                                         const unsigned char *orig, size_t len, const mutation *m,
                                         const char *errf, double limit_s, char why[600])
{
    int efd = open(errf, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    int in[2];
    if (efd < 0 || pipe(in) != 0) {
        snprintf(why, 600, "cannot set up the child: %s", strerror(errno));
        return why;
    }
    pid_t pid = fork();
    if (pid == 0) {
        dup2(in[0], 0);
        int nul = open("/dev/null", O_WRONLY);
        dup2(nul, 1);
        dup2(efd, 2);
        close(in[1]);
        execl(saw_sim, saw_sim, cmd, path, (char *)NULL);
        _exit(127);
    }
    close(in[0]);
    close(efd);
    static const char row[] = "tef_deg,lef_deg,alpha_deg,speed_m_s\n0,0,2,40\n";
    signal(SIGPIPE, SIG_IGN);
    if (write(in[1], row, sizeof row - 1) < 0 && errno != EPIPE) {
        /* the program may exit before reading stdin: not a failure */
    }
    close(in[1]);
    int st = 0, done = 0;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (;;) {
        pid_t w = waitpid(pid, &st, WNOHANG);
        if (w == pid) {
            done = 1;
            break;
        }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        if ((double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec) > limit_s)
            break;
        struct timespec nap = {0, 2000000};
        nanosleep(&nap, NULL);
    }
    if (!done) {
        kill(pid, SIGKILL);
        waitpid(pid, &st, 0);
        snprintf(why, 600, "hang: still running after %g s", limit_s);
        return why;
    }
    char err[4096] = "";
    FILE *f = fopen(errf, "r");
    size_t n = f ? fread(err, 1, sizeof err - 1, f) : 0;
    err[n] = '\0';
    if (f)
        fclose(f);
    char head[40];
    snprintf(head, sizeof head, "saw-sim %s: ", cmd);
    const char *nl = strchr(err, '\n');
    if (WIFSIGNALED(st))
        snprintf(why, 600, "killed by signal %d: %.400s", WTERMSIG(st), err);
    else if (WEXITSTATUS(st) == 0)
        snprintf(why, 600, "accepted (exit 0)");
    else if (WEXITSTATUS(st) >= 128)
        snprintf(why, 600, "exit %d: %.400s", WEXITSTATUS(st), err);
    else if (strstr(err, "Sanitizer") || strstr(err, "runtime error"))
        snprintf(why, 600, "sanitizer report: %.400s", err);
    else if (!nl || nl[1] != '\0' || strncmp(err, head, strlen(head)) != 0 || !strstr(err, path))
        snprintf(why, 600, "not one line '%s... %.100s ...': '%.400s'", head, path, err);
    else if (!mutate_same(path, orig, len, m))
        snprintf(why, 600, "the file changed");
    else
        return NULL;
    return why;
}

#endif
