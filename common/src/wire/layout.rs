//! Byte layouts of every wire type, computed from the code with `offset_of!`, so that
//! docs/WIRE.md (checked against these tables by a test) can never drift from the structs.

use iceoryx2::prelude::ZeroCopySend;

/// One field of a wire struct.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Field {
    /// Field name, as in Rust and docs/WIRE.md.
    pub name: &'static str,
    /// Rust type, path stripped (`u64`, `[u32; 2048]`, `PathList`).
    pub ty: String,
    /// Byte offset from the start of the struct.
    pub offset: usize,
    /// Size in bytes.
    pub size: usize,
}

/// The layout of one wire struct.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// The iceoryx2 type name other languages must use.
    pub type_name: &'static str,
    /// Size of the struct in bytes.
    pub size: usize,
    /// Alignment of the struct in bytes.
    pub align: usize,
    /// The fields, by offset.
    pub fields: Vec<Field>,
}

impl Layout {
    /// Whether the fields tile the struct exactly: each starts where the previous ended and the
    /// last ends at `size`, i.e. there is no implicit padding anywhere.
    pub fn is_padding_free(&self) -> bool {
        let mut end = 0;
        for f in &self.fields {
            if f.offset != end {
                return false;
            }
            end = f.offset + f.size;
        }
        end == self.size
    }

    /// The table as it appears in docs/WIRE.md (without the free-text units column).
    pub fn markdown_rows(&self) -> Vec<(usize, usize, &'static str, String)> {
        self.fields
            .iter()
            .map(|f| (f.offset, f.size, f.name, f.ty.clone()))
            .collect()
    }
}

/// Strips module paths from a `std::any::type_name`, keeping array syntax.
fn short_type(full: &str) -> String {
    let mut out = String::new();
    let mut word = String::new();
    for c in full.chars() {
        if c.is_alphanumeric() || c == '_' || c == ':' {
            word.push(c);
        } else {
            out.push_str(word.rsplit("::").next().unwrap_or(""));
            word.clear();
            out.push(c);
        }
    }
    out.push_str(word.rsplit("::").next().unwrap_or(""));
    out
}

#[doc(hidden)]
pub fn field_type<T, F>(_: fn(&T) -> &F) -> (String, usize) {
    (
        short_type(std::any::type_name::<F>()),
        std::mem::size_of::<F>(),
    )
}

#[doc(hidden)]
#[allow(unsafe_code)] // the crate's unsafe modules: see the crate docs
pub fn type_name_of<T: ZeroCopySend>() -> &'static str {
    // SAFETY: `type_name` is only `unsafe` because implementors must not lie about ZeroCopySend;
    // calling it is harmless.
    unsafe { <T as ZeroCopySend>::type_name() }
}

macro_rules! layout {
    ($t:ty { $($f:ident),* $(,)? }) => {{
        Layout {
            type_name: type_name_of::<$t>(),
            size: std::mem::size_of::<$t>(),
            align: std::mem::align_of::<$t>(),
            fields: vec![$({
                let (ty, size) = field_type(|x: &$t| &x.$f);
                Field { name: stringify!($f), ty, offset: std::mem::offset_of!($t, $f), size }
            }),*],
        }
    }};
}

/// Every struct that crosses a process boundary, in the order docs/WIRE.md lists them.
pub fn all() -> Vec<Layout> {
    use crate::snapshot::{ModelParams, SnapshotHeader};
    use crate::wire::*;
    vec![
        layout!(SnapshotHeader {
            magic,
            version,
            header_size,
            fingerprint,
            sequence,
            producer_timestamp_ns,
            t0_s,
            slot_s,
            n_slots,
            n_arcs,
            checksum,
            flags,
            params
        }),
        layout!(ModelParams {
            seed,
            alpha,
            beta,
            sim_dt_s,
            n_vehicles,
            speed_law,
            turn_transform,
            reserved
        }),
        layout!(RouteRequest {
            request_id,
            from,
            to,
            departure_s,
            mode,
            flags,
            client_id,
            client_send_ns
        }),
        layout!(PathList {
            len,
            total_len,
            nodes
        }),
        layout!(RouteResponse {
            request_id,
            client_id,
            status,
            flags,
            snapshot_sequence,
            departure_s,
            arrival_s,
            travel_time_s,
            compute_ns,
            router_received_ns,
            router_answered_ns,
            path
        }),
        layout!(ReplanUpdate {
            route_id,
            client_id,
            snapshot_sequence,
            old_arrival_s,
            new_arrival_s,
            status,
            flags,
            snapshot_received_ns,
            published_ns,
            path
        }),
        layout!(StatusRequest {
            request_id,
            client_send_ns
        }),
        layout!(LatencySummary {
            count,
            p50_ns,
            p90_ns,
            p99_ns,
            p999_ns,
            max_ns
        }),
        layout!(RouterStatus {
            request_id,
            router_timestamp_ns,
            snapshot_sequence,
            snapshot_age_ns,
            has_snapshot,
            stale,
            snapshots_accepted,
            snapshots_rejected,
            active_routes,
            active_capacity,
            requests_answered,
            requests_failed,
            updates_published,
            deadline_ns,
            deadline_misses,
            latency,
            stale_events,
            publish_failures,
            routes_cancelled,
            routes_expired,
            routes_finished,
            max_clients,
            connected_clients,
            snapshots_superseded,
            snapshots_withdrawn,
            realtime
        }),
        layout!(ThreadSched {
            role,
            index,
            policy,
            priority,
            cpu_mask
        }),
        layout!(RealtimeStatus {
            flags,
            n_threads,
            threads,
            locked_bytes,
            steady_since_ns,
            steady_minor_faults,
            steady_major_faults,
            steady_allocations,
            replan_ns_per_route,
            route_capacity,
            capacity_basis,
            capacity_refusals,
            late_passes,
            routes_carried
        }),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_type_strips_paths() {
        assert_eq!(short_type("u64"), "u64");
        assert_eq!(short_type("[u32; 2048]"), "[u32; 2048]");
        assert_eq!(
            short_type("tdroute_common::wire::path::PathList"),
            "PathList"
        );
        assert_eq!(
            short_type("[tdroute_common::wire::status::LatencySummary; 8]"),
            "[LatencySummary; 8]"
        );
    }

    #[test]
    fn every_wire_type_is_padding_free_and_lists_every_byte() {
        for l in all() {
            assert!(
                l.is_padding_free(),
                "{} has implicit padding: {l:#?}",
                l.type_name
            );
            assert!(l.type_name.starts_with("tdroute::"), "{}", l.type_name);
        }
    }

    #[test]
    fn type_names_are_unique() {
        let names: std::collections::HashSet<_> = all().iter().map(|l| l.type_name).collect();
        assert_eq!(names.len(), all().len());
    }
}
