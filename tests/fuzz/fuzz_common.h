/*
 * fuzz_common.h -- helpers shared by the libFuzzer targets (tests/fuzz/fuzz_*.c).
 *
 * The parsers take NUL-terminated text or a path; libFuzzer hands raw bytes. fuzz_text
 * makes a NUL-terminated copy (an embedded NUL simply ends the text, as it would for a
 * file read by the C library); fuzz_file puts the bytes into an anonymous in-memory file
 * (memfd, no disk I/O, nothing to clean up) and names it by /proc/self/fd/N so that the
 * path-taking loaders read exactly those bytes through their ordinary code path.
 * HDF5 resolves the real path of what it opens, which a memfd does not have
 * ("/memfd:... (deleted)"), so fuzz_tmpfs_file writes a named file on tmpfs (/dev/shm,
 * memory too; /tmp if absent) instead, removed at exit.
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

static char fuzz_tmpfs_path[128];

static inline void fuzz_tmpfs_remove(void)
{
    if (fuzz_tmpfs_path[0])
        unlink(fuzz_tmpfs_path);
}

static inline const char *fuzz_tmpfs_file(const uint8_t *data, size_t size)
{
    if (!fuzz_tmpfs_path[0]) {
        const char *dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        snprintf(fuzz_tmpfs_path, sizeof fuzz_tmpfs_path, "%s/saw-fuzz-%ld.h5", dir,
                 (long)getpid());
        atexit(fuzz_tmpfs_remove);
    }
    FILE *fp = fopen(fuzz_tmpfs_path, "wb");
    if (!fp || fwrite(data, 1, size, fp) != size || fclose(fp) != 0) {
        perror(fuzz_tmpfs_path);
        abort();
    }
    return fuzz_tmpfs_path;
}

#endif
