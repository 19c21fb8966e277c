/* Round trips through the C API: N asks of one pair against a running router, timed around
 * each tdr_ask call with CLOCK_MONOTONIC. Prints one JSON line (p50, p99, mean in us).
 * launch_scripts/capi_bench.sh runs it next to the Rust client's bench on the same router.
 *
 *   tdroute_bench PREFIX NETWORK FROM TO N */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "tdroute.h"

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    if (argc != 6) {
        fprintf(stderr, "usage: %s PREFIX NETWORK FROM TO N\n", argv[0]);
        return 2;
    }
    int n = atoi(argv[5]);
    if (n <= 0 || n > 10000000) {
        fprintf(stderr, "error: N '%s': expected 1..=10000000\n", argv[5]);
        return 2;
    }
    tdr_client c = 0;
    tdr_error e = tdr_client_open(argv[1], argv[2], 2000, &c);
    if (e != TDR_OK) {
        fprintf(stderr, "error: open: %s (%s)\n", tdr_error_message(e), tdr_last_error_detail());
        return 1;
    }
    double *us = malloc(sizeof(double) * (size_t)n);
    static uint32_t path[4096];
    tdr_query q = {(uint32_t)strtoul(argv[3], NULL, 10), (uint32_t)strtoul(argv[4], NULL, 10), 0.0, 1,
                   TDR_MODE_FIFO};
    for (int i = -100; i < n; i++) { /* 100 warm-up asks */
        struct timespec a, b;
        tdr_route r;
        clock_gettime(CLOCK_MONOTONIC, &a);
        e = tdr_ask(c, &q, &r, path, 4096);
        clock_gettime(CLOCK_MONOTONIC, &b);
        if (e != TDR_OK) {
            fprintf(stderr, "error: ask: %s (%s)\n", tdr_error_message(e), tdr_last_error_detail());
            return 1;
        }
        if (i >= 0) us[i] = (double)(b.tv_sec - a.tv_sec) * 1e6 + (double)(b.tv_nsec - a.tv_nsec) / 1e3;
    }
    double sum = 0;
    for (int i = 0; i < n; i++) sum += us[i];
    qsort(us, (size_t)n, sizeof(double), cmp);
    printf("{\"client\":\"c\",\"n\":%d,\"p50_us\":%.2f,\"p99_us\":%.2f,\"mean_us\":%.2f}\n", n,
           us[n / 2], us[(size_t)((n - 1) * 0.99)], sum / n);
    free(us);
    tdr_client_close(c);
    return 0;
}
