/*
 * fuzz_common.h -- helpers shared by the libFuzzer targets (tests/fuzz/fuzz_*.c).
 *
 * The parsers take NUL-terminated text or a path; libFuzzer hands raw bytes. fuzz_text
 * makes a NUL-terminated copy (an embedded NUL simply ends the text, as it would for a
 * file read by the C library); fuzz_file puts the bytes into an anonymous in-memory file
 * (memfd, no disk I/O, nothing to clean up) and names it by /proc/self/fd/N so that the
 * path-taking loaders read exactly those bytes through their ordinary code path.
 */
#ifndef SAW_FUZZ_COMMON_H
#define SAW_FUZZ_COMMON_H

#define _GNU_SOURCE
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

static inline char *fuzz_text(const uint8_t *data, size_t size)
{
    char *s = malloc(size + 1);
    if (!s)
        abort();
    memcpy(s, data, size);
    s[size] = '\0';
    return s;
}

/* One memfd per process, rewritten for each input: returns its path or aborts. */
static inline const char *fuzz_file(const uint8_t *data, size_t size)
{
    static int fd = -1;
    static char path[64];
    if (fd < 0) {
        fd = memfd_create("saw-fuzz", 0);
        if (fd < 0) {
            perror("memfd_create");
            abort();
        }
        snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
    }
    if (ftruncate(fd, 0) != 0 || pwrite(fd, data, size, 0) != (ssize_t)size) {
        perror("fuzz_file");
        abort();
    }
    return path;
}

#endif
