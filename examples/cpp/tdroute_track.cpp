// Joins a running tdroute pipeline from C++ through the RAII wrapper (tdroute.hpp): asks a
// route, reads its first road's predicted profile from the zero-copy snapshot, tracks it and
// prints the replan updates. One JSON object per line (tests/tests/capi.rs reads them).
//
//   tdroute_track PREFIX NETWORK SPEC FROM TO UPDATES
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <poll.h>

#include "tdroute.hpp"

int main(int argc, char **argv) {
    if (argc != 7) {
        std::fprintf(stderr, "usage: %s PREFIX NETWORK SPEC FROM TO UPDATES\n", argv[0]);
        return 2;
    }
    try {
        const uint32_t from = std::strtoul(argv[4], nullptr, 10), to = std::strtoul(argv[5], nullptr, 10);
        const int want = std::atoi(argv[6]);
        tdroute::Client client(argv[1], argv[2]);
        auto route = client.ask(from, to);
        if (!route) {
            std::printf("{\"route\":null}\n");
            return 1;
        }
        std::printf("{\"route\":{\"travel_time_s\":%.17g,\"path_len\":%zu,\"snapshot_sequence\":%llu}}\n",
                    route->info.travel_time_s, route->path.size(),
                    (unsigned long long)route->info.snapshot_sequence);

        tdroute::Network net(argv[3]);
        tdroute::SnapshotReader reader(argv[1], argv[2]);
        const auto &view = reader.acquire(2000);
        if (route->path.size() >= 2) {
            if (auto arc = net.arc(route->path[0], route->path[1])) {
                auto profile = reader.profile(*arc);
                std::printf("{\"first_road\":{\"arc\":%u,\"slots\":%zu,\"now_s\":%.9g,\"sequence\":%llu}}\n",
                            *arc, profile.size(), profile[0], (unsigned long long)view.sequence);
            }
        }

        auto tracked = client.track(from, to);
        std::printf("{\"tracked\":{\"route_id\":%llu}}\n", (unsigned long long)tracked.info.route_id);
        std::fflush(stdout);
        pollfd p{client.update_fd(), POLLIN, 0};
        int got = 0;
        for (int spins = 0; got < want && spins < 200; spins++) {
            poll(&p, 1, 2000);
            while (auto u = client.next_update(0)) {
                std::printf("{\"update\":{\"route_id\":%llu,\"snapshot_sequence\":%llu,\"path_len\":%zu}}\n",
                            (unsigned long long)u->info.route_id,
                            (unsigned long long)u->info.snapshot_sequence, u->path.size());
                std::fflush(stdout);
                got++;
            }
        }
        try {
            client.cancel(tracked.info.route_id);
        } catch (const tdroute::Error &e) {
            if (e.code() != TDR_ERR_NOT_FOUND) throw;  // finished meanwhile
        }
        std::printf("{\"done\":{\"updates\":%d}}\n", got);
        return 0;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
