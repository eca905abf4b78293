/*
 * saw/error.h -- status codes and the caller-owned error record shared by every module.
 *
 * Fallible functions return an int status: SAW_OK (0) or a negative SAW_E_* code, and fill
 * a caller-owned saw_error with a one-line message that names the file, key or point and
 * what was legal ("wing.ini:14: GJ_Nm2: must be > 0, got -3.2e4"). Library code never
 * prints or exits; programs print err.msg and exit non-zero.
 */
#ifndef SAW_ERROR_H
#define SAW_ERROR_H

#include <stddef.h>

enum {
    SAW_OK = 0,
    SAW_E_NOMEM = -1,    /* allocation failed */
    SAW_E_INVAL = -2,    /* invalid argument or input (config, file, flag) */
    SAW_E_IO = -3,       /* file system error */
    SAW_E_HDF5 = -4,     /* HDF5 library error or malformed table */
    SAW_E_SINGULAR = -5, /* matrix singular / not positive definite */
    SAW_E_NOCONV = -6,   /* iteration did not converge */
    SAW_E_DOMAIN = -7,   /* value outside the valid domain (off-grid query, NaN input) */
    SAW_E_INTR = -8      /* interrupted by a signal */
};

#define SAW_ERROR_MSG_MAX 512

typedef struct saw_error {
    int code;                    /* last status set, SAW_OK if none */
    char msg[SAW_ERROR_MSG_MAX]; /* one line, no trailing newline */
} saw_error;

/* Reset err to SAW_OK with an empty message (NULL-safe). */
void saw_error_clear(saw_error *err);

/* Set err->code = code and format err->msg (printf-style); returns code so that callers
 * can write `return saw_error_set(err, SAW_E_INVAL, "...")`. NULL-safe. */
int saw_error_set(saw_error *err, int code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Prefix an existing message with "prefix: " (e.g. a file name); returns err->code. */
int saw_error_prefix(saw_error *err, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Short name of a status code ("SAW_E_INVAL"). */
const char *saw_error_name(int code);

#endif
