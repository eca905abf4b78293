/*
 * table_restamp.h -- test helper: recompute the SHA-256 of an edited table file, as anyone
 * who edits a table on purpose can (docs/tables.md "Integrity"). The tests use it to reach
 * the loader's structural checks behind the digest. It is written from the documented
 * scheme, independently of runtime/table.c: the digest is the SHA-256 of the file with the
 * 64 hex digits after "sha256 " (line 3 of the user block) left out; the rest of the user
 * block (header text, zero padding) is kept as it is.
 */
#ifndef SAW_TESTS_TABLE_RESTAMP_H
#define SAW_TESTS_TABLE_RESTAMP_H

#include <nettle/sha2.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Offset of the digest field in buf (after "sha256 " on the third line), or -1. */
static long restamp_field(const unsigned char *buf, size_t len)
{
    const char *p = (const char *)buf;
    size_t n = len < 512 ? len : 512;
    int lines = 0;
    for (size_t i = 0; i < n; i++)
        if (p[i] == '\n' && ++lines == 2)
            return i + 8 <= n && memcmp(p + i + 1, "sha256 ", 7) == 0 ? (long)(i + 8) : -1;
    return -1;
}

/* Recompute the digest of the file at path in place. Returns 0, or -1 (not a table). */
static int restamp(const char *path)
{
    FILE *f = fopen(path, "r+b");
    if (!f)
        return -1;
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *buf = malloc((size_t)len);
    long field = -1;
    if (buf && fread(buf, 1, (size_t)len, f) == (size_t)len)
        field = restamp_field(buf, (size_t)len);
    if (field < 0 || field + 64 > len) {
        free(buf);
        fclose(f);
        return -1;
    }
    uint8_t d[SHA256_DIGEST_SIZE];
    struct sha256_ctx c;
    sha256_init(&c);
    sha256_update(&c, (size_t)field, buf);
    sha256_update(&c, (size_t)(len - field - 64), buf + field + 64);
    sha256_digest(&c, sizeof d, d);
    char hex[65];
    for (int i = 0; i < SHA256_DIGEST_SIZE; i++)
        snprintf(hex + 2 * i, 3, "%02x", d[i]);
    fseek(f, field, SEEK_SET);
    int ok = fwrite(hex, 1, 64, f) == 64;
    free(buf);
    return fclose(f) == 0 && ok ? 0 : -1;
}

#endif
