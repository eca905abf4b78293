/*
 * mutate_table.c -- mutation test of the table loader (`make mutate`; a short run is part of
 * tests/test_table.c): seeded single-byte and single-bit mutations of a real table, anywhere
 * in the file (tests/mutate.h). Every mutated copy goes through saw_table_load in this
 * process and, every --every-th one, through the real programs (saw-sim info and lookup in
 * turn) in a child killed after --limit seconds. Each must be refused -- one line naming the
 * file, a non-zero exit below 128, no sanitizer report, the file unchanged -- within the
 * limit: 0 accepted, 0 crashes, 0 hangs. Deterministic for a given --seed.
 *
 *   mutate_table --table T.h5 [--count N] [--seed S] [--saw-sim PATH --every K]
 *                [--dir D] [--limit SECONDS]
 *
 * Prints one summary line and the first failures; exits 0 if every mutation was refused,
 * 1 otherwise, 2 on bad usage.
 */
#include "mutate.h"

#include <getopt.h>
#include <sys/stat.h>

/* The mutation under test, for the alarm handler (a hang inside the loader). */
static volatile sig_atomic_t cur_index = -1;

static void on_alarm(int sig)
{
    (void)sig;
    char msg[96] = "mutate_table: the loader hung (alarm) on mutation ";
    size_t n = strlen(msg);
    char digits[24];
    int k = 0;
    long v = (long)cur_index;
    do
        digits[k++] = (char)('0' + v % 10);
    while ((v /= 10) > 0 && k < 20);
    while (k > 0)
        msg[n++] = digits[--k];
    msg[n++] = '\n';
    (void)!write(2, msg, n);
    _exit(1);
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static unsigned char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = n > 0 ? malloc((size_t)n) : NULL;
    if (b && fread(b, 1, (size_t)n, f) != (size_t)n) {
        free(b);
        b = NULL;
    }
    fclose(f);
    *len = (size_t)n;
    return b;
}

int main(int argc, char **argv)
{
    const char *table = NULL, *saw_sim = NULL, *dir = "build/mutate";
    long count = 200, every = 0;
    unsigned long long seed = 1;
    double limit = 5.0;
    static const struct option opts[] = {
        {"table", required_argument, NULL, 't'}, {"count", required_argument, NULL, 'n'},
        {"seed", required_argument, NULL, 's'},  {"saw-sim", required_argument, NULL, 'p'},
        {"every", required_argument, NULL, 'e'}, {"dir", required_argument, NULL, 'd'},
        {"limit", required_argument, NULL, 'l'}, {NULL, 0, NULL, 0}};
    int ch;
    while ((ch = getopt_long(argc, argv, "", opts, NULL)) != -1) {
        switch (ch) {
        case 't':
            table = optarg;
            break;
        case 'n':
            count = atol(optarg);
            break;
        case 's':
            seed = strtoull(optarg, NULL, 10);
            break;
        case 'p':
            saw_sim = optarg;
            break;
        case 'e':
            every = atol(optarg);
            break;
        case 'd':
            dir = optarg;
            break;
        case 'l':
            limit = atof(optarg);
            break;
        default:
            return 2;
        }
    }
    if (!table || count < 1 || (saw_sim && every < 1) || !(limit > 0)) {
        fprintf(stderr, "usage: mutate_table --table T.h5 [--count N] [--seed S] "
                        "[--saw-sim PATH --every K] [--dir D] [--limit SECONDS]\n");
        return 2;
    }
    size_t len = 0;
    unsigned char *orig = slurp(table, &len);
    if (!orig) {
        fprintf(stderr, "mutate_table: cannot read %s\n", table);
        return 2;
    }
    saw_error e;
    saw_table *t = NULL;
    if (saw_table_load(&t, table, NULL, &e) != SAW_OK) {
        fprintf(stderr, "mutate_table: the unmutated table is refused: %s\n", e.msg);
        return 1;
    }
    saw_table_free(t);
    mkdir(dir, 0777);
    char path[1024], errf[1024];
    snprintf(path, sizeof path, "%s/mutated-%ld.h5", dir, (long)getpid());
    snprintf(errf, sizeof errf, "%s/stderr-%ld.txt", dir, (long)getpid());
    signal(SIGALRM, on_alarm);

    if (mutate_write(path, orig, len) != 0) {
        fprintf(stderr, "mutate_table: cannot write %s\n", path);
        return 2;
    }
    uint64_t state = seed;
    long failures = 0, programs = 0, bits = 0;
    double t0 = now_s(), slowest = 0;
    for (long i = 0; i < count; i++) {
        mutation m = mutate_pick(orig, len, &state);
        bits += __builtin_popcount((unsigned)(m.was ^ m.now)) == 1;
        if (mutate_put(path, m.at, m.now) != 0) {
            fprintf(stderr, "mutate_table: cannot write %s\n", path);
            return 2;
        }
        char why[600];
        cur_index = (sig_atomic_t)i;
        alarm((unsigned)limit + 1);
        double ts = now_s();
        const char *bad = mutate_load(path, orig, len, &m, why);
        double dt = now_s() - ts;
        alarm(0);
        if (dt > slowest)
            slowest = dt;
        if (!bad && dt > limit)
            bad = "hang: the loader took longer than the limit";
        const char *cmd = "load";
        if (!bad && saw_sim && i % every == 0) {
            cmd = programs++ % 2 ? "lookup" : "info";
            bad = mutate_program(saw_sim, cmd, path, orig, len, &m, errf, limit, why);
        }
        if (bad && failures++ < 20)
            fprintf(stderr, "mutation %ld (seed %llu): byte %zu 0x%02x -> 0x%02x, %s: %s\n", i,
                    seed, m.at, m.was, m.now, cmd, bad);
        if (mutate_put(path, m.at, m.was) != 0) {
            fprintf(stderr, "mutate_table: cannot restore %s\n", path);
            return 2;
        }
    }
    double wall = now_s() - t0;
    unlink(path);
    unlink(errf);
    printf("mutate_table: %s (%zu bytes): %ld mutations (%ld single-bit), %ld through "
           "saw-sim info/lookup; %ld not refused properly; %.1f s (slowest load %.3f s)\n",
           table, len, count, bits, programs, failures, wall, slowest);
    free(orig);
    return failures ? 1 : 0;
}
