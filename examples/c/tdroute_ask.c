/* Joins a running tdroute pipeline from C: asks routes, tracks one and prints its replan
 * updates, reads the latest snapshot zero-copy. Output: one JSON object per line, so a test
 * (tests/tests/capi.rs) or a person can read it.
 *
 *   tdroute_ask --prefix P [--network NAME] [--spec SPEC] [--pair FROM TO ...]
 *               [--track FROM TO --updates N] [--save-snapshot FILE] [--timeout-ms MS]
 *
 * Build: launch_scripts/build_c_examples.sh (docs/C_API.md, "Linking"). */

#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tdroute.h"

#define MAX_PAIRS 64
#define PATH_CAP 4096

static int fail(const char *what, tdr_error e) {
    fprintf(stderr, "error: %s: %s (%s)\n", what, tdr_error_message(e), tdr_last_error_detail());
    return 1;
}

static void print_path(const uint32_t *path, size_t n) {
    printf("[");
    for (size_t i = 0; i < n; i++) printf(i ? ",%u" : "%u", path[i]);
    printf("]");
}

static unsigned long parse_u32(const char *s) {
    char *end = NULL;
    unsigned long v = strtoul(s, &end, 10);
    if (!s[0] || *end || v > 0xffffffffUL) {
        fprintf(stderr, "error: '%s': expected a node id (0..4294967295)\n", s);
        exit(2);
    }
    return v;
}

int main(int argc, char **argv) {
    const char *prefix = NULL, *network = NULL, *spec = NULL, *save = NULL;
    uint32_t pairs[MAX_PAIRS][2];
    int n_pairs = 0, track = 0, updates = 0;
    uint32_t track_from = 0, track_to = 0, timeout_ms = 2000;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        int left = argc - i - 1;
        if (!strcmp(a, "--prefix") && left >= 1) prefix = argv[++i];
        else if (!strcmp(a, "--network") && left >= 1) network = argv[++i];
        else if (!strcmp(a, "--spec") && left >= 1) spec = argv[++i];
        else if (!strcmp(a, "--save-snapshot") && left >= 1) save = argv[++i];
        else if (!strcmp(a, "--timeout-ms") && left >= 1) timeout_ms = (uint32_t)parse_u32(argv[++i]);
        else if (!strcmp(a, "--updates") && left >= 1) updates = (int)parse_u32(argv[++i]);
        else if (!strcmp(a, "--pair") && left >= 2 && n_pairs < MAX_PAIRS) {
            pairs[n_pairs][0] = (uint32_t)parse_u32(argv[++i]);
            pairs[n_pairs][1] = (uint32_t)parse_u32(argv[++i]);
            n_pairs++;
        } else if (!strcmp(a, "--track") && left >= 2) {
            track = 1;
            track_from = (uint32_t)parse_u32(argv[++i]);
            track_to = (uint32_t)parse_u32(argv[++i]);
        } else {
            fprintf(stderr, "error: unexpected argument '%s' (see the comment at the top of %s)\n", a, __FILE__);
            return 2;
        }
    }
    if (!prefix) {
        fprintf(stderr, "error: --prefix is required\n");
        return 2;
    }

    tdr_client client = 0;
    tdr_error e = tdr_client_open(prefix, network, timeout_ms, &client);
    if (e != TDR_OK) return fail("open client", e);

    tdr_router_status st;
    e = tdr_status(client, &st);
    if (e != TDR_OK) return fail("status", e);
    printf("{\"status\":{\"has_snapshot\":%u,\"snapshot_sequence\":%llu,\"active_capacity\":%u}}\n",
           st.has_snapshot, (unsigned long long)st.snapshot_sequence, st.active_capacity);

    /* Zero-copy look at the snapshot the router routes on (and a file copy of it). */
    if (network) {
        tdr_snapshot_reader reader = 0;
        tdr_snapshot_view view;
        e = tdr_snapshot_reader_open(prefix, network, &reader);
        if (e != TDR_OK) return fail("open snapshot reader", e);
        e = tdr_snapshot_acquire(reader, timeout_ms, &view);
        if (e != TDR_OK) return fail("acquire snapshot", e);
        uint32_t arc = 0;
        double tt = -1.0;
        if (spec) {
            tdr_network net = 0;
            tdr_network_info info;
            e = tdr_network_open(spec, &net);
            if (e != TDR_OK) return fail("open network", e);
            if ((e = tdr_network_get_info(net, &info)) != TDR_OK) return fail("network info", e);
            if (info.fingerprint != view.fingerprint) {
                fprintf(stderr, "error: the snapshot is for another network\n");
                return 1;
            }
            /* The first road out of node 0, looked up by its ends. */
            for (uint32_t v = 0; v < info.n_nodes; v++)
                if (tdr_network_arc(net, 0, v, &arc) == TDR_OK) break;
            tt = view.values[(size_t)arc * view.n_slots];
            tdr_network_close(net);
        }
        printf("{\"snapshot\":{\"sequence\":%llu,\"n_arcs\":%u,\"n_slots\":%u,\"t0_s\":%.17g,"
               "\"slot_s\":%.17g,\"arc\":%u,\"arc_tt_s\":%.9g}}\n",
               (unsigned long long)view.sequence, view.n_arcs, view.n_slots, view.t0_s, view.slot_s,
               arc, tt);
        if (save && (e = tdr_snapshot_save(reader, save)) != TDR_OK) return fail("save snapshot", e);
        tdr_snapshot_release(reader);
        tdr_snapshot_reader_close(reader);
    }

    static uint32_t path[PATH_CAP];
    for (int i = 0; i < n_pairs; i++) {
        tdr_query q = {pairs[i][0], pairs[i][1], 0.0, 1, TDR_MODE_FIFO};
        tdr_route r;
        e = tdr_ask(client, &q, &r, path, PATH_CAP);
        if (e != TDR_OK && e != TDR_ERR_UNREACHABLE) return fail("ask", e);
        printf("{\"route\":{\"from\":%u,\"to\":%u,\"status\":%u,\"snapshot_sequence\":%llu,"
               "\"departure_s\":%.17g,\"arrival_s\":%.17g,\"travel_time_s\":%.17g,\"path\":",
               q.from, q.to, r.router_status, (unsigned long long)r.snapshot_sequence, r.departure_s,
               e == TDR_OK ? r.arrival_s : -1.0, e == TDR_OK ? r.travel_time_s : -1.0);
        print_path(path, e == TDR_OK ? r.path_len : 0);
        printf("}}\n");
    }

    if (track) {
        tdr_query q = {track_from, track_to, 0.0, 1, TDR_MODE_FIFO};
        tdr_route r;
        e = tdr_track(client, &q, &r, path, PATH_CAP);
        if (e != TDR_OK) return fail("track", e);
        printf("{\"tracked\":{\"route_id\":%llu,\"arrival_s\":%.17g}}\n",
               (unsigned long long)r.route_id, r.arrival_s);
        fflush(stdout);
        /* Wait for updates in our own poll loop, as an application's event loop would. */
        int fd = -1;
        if ((e = tdr_update_fd(client, &fd)) != TDR_OK) return fail("update fd", e);
        int got = 0, finished = 0;
        for (int spins = 0; got < updates && !finished && spins < 200; spins++) {
            struct pollfd p = {fd, POLLIN, 0};
            poll(&p, 1, (int)timeout_ms);
            tdr_update u;
            while ((e = tdr_next_update(client, 0, &u, path, PATH_CAP)) == TDR_OK) {
                printf("{\"update\":{\"route_id\":%llu,\"snapshot_sequence\":%llu,\"flags\":%u,"
                       "\"new_arrival_s\":%.17g,\"path_len\":%zu}}\n",
                       (unsigned long long)u.route_id, (unsigned long long)u.snapshot_sequence,
                       u.flags, u.new_arrival_s, u.path_len);
                fflush(stdout);
                got++;
                if (u.flags & 16) finished = 1;
            }
            if (e != TDR_ERR_TIMEOUT) return fail("next update", e);
        }
        if (!finished) {
            e = tdr_cancel(client, r.route_id);
            if (e != TDR_OK && e != TDR_ERR_NOT_FOUND) return fail("cancel", e);
            printf("{\"cancelled\":{\"route_id\":%llu,\"updates\":%d}}\n", (unsigned long long)r.route_id, got);
        }
    }
    tdr_client_close(client);
    return 0;
}
