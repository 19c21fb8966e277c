// A small RAII wrapper over the tdroute C API (include/tdroute.h, docs/C_API.md) for C++20:
// handles close themselves, errors become tdroute::Error exceptions carrying the code, paths
// come back as std::vector or are written into a caller's std::span.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "tdroute.h"

namespace tdroute {

class Error : public std::runtime_error {
  public:
    Error(const char *what, tdr_error code)
        : std::runtime_error(std::string(what) + ": " + tdr_error_message(code) + " (" +
                             tdr_last_error_detail() + ")"),
          code_(code) {}
    tdr_error code() const { return code_; }

  private:
    tdr_error code_;
};

inline void check(const char *what, tdr_error e) {
    if (e != TDR_OK) throw Error(what, e);
}

struct Route {
    tdr_route info;
    std::vector<uint32_t> path;
};

struct Update {
    tdr_update info;
    std::vector<uint32_t> path;
};

/// One client of one router; not copyable (the handle belongs to this thread), movable.
class Client {
  public:
    /// `network` empty: the one router running under `prefix`.
    Client(const std::string &prefix, const std::string &network, uint32_t timeout_ms = 2000) {
        check("open client",
              tdr_client_open(prefix.c_str(), network.empty() ? nullptr : network.c_str(),
                              timeout_ms, &h_));
    }
    ~Client() {
        if (h_) tdr_client_close(h_);
    }
    Client(const Client &) = delete;
    Client &operator=(const Client &) = delete;
    Client(Client &&o) noexcept : h_(std::exchange(o.h_, 0)) {}
    Client &operator=(Client &&o) noexcept {
        if (this != &o) {
            if (h_) tdr_client_close(h_);
            h_ = std::exchange(o.h_, 0);
        }
        return *this;
    }

    /// A route, or std::nullopt when the router says unreachable; other refusals throw.
    std::optional<Route> ask(uint32_t from, uint32_t to, uint32_t mode = TDR_MODE_FIFO) {
        return call(from, to, mode, false);
    }
    /// Asks and tracks: updates then come from next_update().
    Route track(uint32_t from, uint32_t to, uint32_t mode = TDR_MODE_FIFO) {
        auto r = call(from, to, mode, true);
        if (!r) throw Error("track", TDR_ERR_UNREACHABLE);
        return *r;
    }
    /// The path into a caller's buffer, no allocation: the node count, or throws when the
    /// buffer is too small (the first nodes are written).
    size_t ask_into(uint32_t from, uint32_t to, std::span<uint32_t> path, tdr_route &out) {
        tdr_query q{from, to, 0.0, 1, TDR_MODE_FIFO};
        check("ask", tdr_ask(h_, &q, &out, path.data(), path.size()));
        return out.path_len;
    }
    void cancel(uint64_t route_id) { check("cancel", tdr_cancel(h_, route_id)); }
    std::optional<Update> next_update(uint32_t timeout_ms) {
        Update u{};
        u.path.resize(kPathCap);
        tdr_error e = tdr_next_update(h_, timeout_ms, &u.info, u.path.data(), u.path.size());
        if (e == TDR_ERR_TIMEOUT) return std::nullopt;
        check("next update", e);
        u.path.resize(u.info.path_len);
        return u;
    }
    int update_fd() {
        int fd = -1;
        check("update fd", tdr_update_fd(h_, &fd));
        return fd;
    }
    tdr_router_status status() {
        tdr_router_status s{};
        check("status", tdr_status(h_, &s));
        return s;
    }

  private:
    static constexpr size_t kPathCap = 4096;
    std::optional<Route> call(uint32_t from, uint32_t to, uint32_t mode, bool track) {
        tdr_query q{from, to, 0.0, 1, mode};
        Route r{};
        r.path.resize(kPathCap);
        tdr_error e = (track ? tdr_track : tdr_ask)(h_, &q, &r.info, r.path.data(), r.path.size());
        if (e == TDR_ERR_UNREACHABLE) return std::nullopt;
        check(track ? "track" : "ask", e);
        r.path.resize(r.info.path_len);
        return r;
    }
    tdr_client h_ = 0;
};

/// The latest snapshot, borrowed zero-copy while this object lives (or until acquire() again).
class SnapshotReader {
  public:
    SnapshotReader(const std::string &prefix, const std::string &network) {
        check("open snapshot reader",
              tdr_snapshot_reader_open(prefix.c_str(), network.c_str(), &h_));
    }
    ~SnapshotReader() {
        if (h_) tdr_snapshot_reader_close(h_);
    }
    SnapshotReader(const SnapshotReader &) = delete;
    SnapshotReader &operator=(const SnapshotReader &) = delete;

    /// The view; its values span is valid until the next acquire() or this reader's end.
    const tdr_snapshot_view &acquire(uint32_t timeout_ms) {
        check("acquire snapshot", tdr_snapshot_acquire(h_, timeout_ms, &view_));
        return view_;
    }
    std::span<const float> values() const { return {view_.values, view_.n_values}; }
    std::span<const float> profile(uint32_t arc) const {
        return values().subspan(size_t(arc) * view_.n_slots, view_.n_slots);
    }

  private:
    tdr_snapshot_reader h_ = 0;
    tdr_snapshot_view view_{};
};

/// A road network, to map a road (u, v) to its snapshot column.
class Network {
  public:
    explicit Network(const std::string &spec) { check("open network", tdr_network_open(spec.c_str(), &h_)); }
    ~Network() {
        if (h_) tdr_network_close(h_);
    }
    Network(const Network &) = delete;
    Network &operator=(const Network &) = delete;
    tdr_network_info info() const {
        tdr_network_info i{};
        check("network info", tdr_network_get_info(h_, &i));
        return i;
    }
    std::optional<uint32_t> arc(uint32_t u, uint32_t v) const {
        uint32_t a = 0;
        tdr_error e = tdr_network_arc(h_, u, v, &a);
        if (e == TDR_ERR_NO_ARC) return std::nullopt;
        check("network arc", e);
        return a;
    }

  private:
    tdr_network h_ = 0;
};

}  // namespace tdroute
