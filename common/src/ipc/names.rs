//! Every iceoryx2 service name, built in one place from a prefix and a network name.
//!
//! `{prefix}/{network}/{service}` with service one of `snapshot`, `snapshot-event`, `route`,
//! `status`, `request-event`, `replan`, `answer-event` (docs/WIRE.md). The prefix lets several
//! demos and tests share a machine without seeing each other's services.

use super::IpcError;

/// Prefix used when neither `--prefix` nor `TDROUTE_PREFIX` says otherwise.
pub const DEFAULT_PREFIX: &str = "tdroute";
/// Environment variable overriding the default prefix.
pub const PREFIX_ENV: &str = "TDROUTE_PREFIX";
/// iceoryx2's limit on a service name (bytes).
const MAX_SERVICE_NAME: usize = 255;

/// The prefix to use: the `--prefix` flag if given, else `$TDROUTE_PREFIX` if set and not
/// empty, else [`DEFAULT_PREFIX`].
pub fn resolve_prefix(flag: Option<&str>) -> String {
    if let Some(p) = flag {
        return p.to_string();
    }
    match std::env::var(PREFIX_ENV) {
        Ok(p) if !p.is_empty() => p,
        _ => DEFAULT_PREFIX.to_string(),
    }
}

/// Service names of one (prefix, network) pair.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ServiceNames {
    prefix: String,
    network: String,
}

impl ServiceNames {
    /// `prefix` may contain `/` (e.g. `tests/1234`) but no empty segment; `network` is any
    /// network name or spec (characters other than `[A-Za-z0-9._-]` become `_`, so a spec like
    /// `builtin:city` names the service `builtin_city`).
    pub fn new(prefix: &str, network: &str) -> Result<Self, IpcError> {
        let bad = |why: &str| IpcError::BadName(format!("prefix {prefix:?}: {why}"));
        if prefix.is_empty() {
            return Err(bad("is empty"));
        }
        if prefix.split('/').any(|s| s.is_empty()) {
            return Err(bad(
                "has an empty path segment (leading, trailing or double '/')",
            ));
        }
        if !prefix.chars().all(|c| c.is_ascii_graphic()) {
            return Err(bad("must be printable ASCII without spaces"));
        }
        if network.is_empty() {
            return Err(IpcError::BadName("network name is empty".into()));
        }
        let network: String = network
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let names = ServiceNames {
            prefix: prefix.to_string(),
            network,
        };
        let longest = names.name("request-event");
        if longest.len() > MAX_SERVICE_NAME {
            return Err(IpcError::BadName(format!(
                "service name {longest:?} is {} bytes, iceoryx2 allows {MAX_SERVICE_NAME}",
                longest.len()
            )));
        }
        Ok(names)
    }

    /// The names for a network given by its command-line spec: the network part is
    /// [`crate::NetworkSpec::name`], so every process started with the same spec (even a
    /// different path to the same files) meets on the same services.
    pub fn for_spec(prefix: &str, spec: &crate::NetworkSpec) -> Result<Self, IpcError> {
        Self::new(prefix, &spec.name())
    }

    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    /// The network part as it appears in the names (sanitised).
    pub fn network(&self) -> &str {
        &self.network
    }

    fn name(&self, service: &str) -> String {
        format!("{}/{}/{}", self.prefix, self.network, service)
    }

    /// Pub-sub, `[f32]` payload with `SnapshotHeader` user header.
    pub fn snapshot(&self) -> String {
        self.name("snapshot")
    }
    /// Event: snapshot publisher <-> subscribers wake-ups.
    pub fn snapshot_event(&self) -> String {
        self.name("snapshot-event")
    }
    /// Request-response `RouteRequest -> RouteResponse`.
    pub fn route(&self) -> String {
        self.name("route")
    }
    /// Request-response `StatusRequest -> RouterStatus`.
    pub fn status(&self) -> String {
        self.name("status")
    }
    /// Event: clients wake the router after sending a request.
    pub fn request_event(&self) -> String {
        self.name("request-event")
    }
    /// Pub-sub `ReplanUpdate`.
    pub fn replan(&self) -> String {
        self.name("replan")
    }
    /// Event: the router wakes clients after an answer or replan update.
    pub fn answer_event(&self) -> String {
        self.name("answer-event")
    }

    /// Every name, for docs and tests.
    pub fn all(&self) -> [String; 7] {
        [
            self.snapshot(),
            self.snapshot_event(),
            self.route(),
            self.status(),
            self.request_event(),
            self.replan(),
            self.answer_event(),
        ]
    }
}

/// Converts to an iceoryx2 service name.
pub(crate) fn service_name(name: &str) -> Result<iceoryx2::prelude::ServiceName, IpcError> {
    iceoryx2::prelude::ServiceName::new(name)
        .map_err(|e| IpcError::BadName(format!("{name:?} is not a valid service name: {e:?}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_carry_prefix_and_network() {
        let n = ServiceNames::new("tdroute", "builtin:city").unwrap();
        assert_eq!(n.snapshot(), "tdroute/builtin_city/snapshot");
        assert_eq!(n.snapshot_event(), "tdroute/builtin_city/snapshot-event");
        assert_eq!(n.route(), "tdroute/builtin_city/route");
        let all = n.all();
        let unique: std::collections::HashSet<_> = all.iter().collect();
        assert_eq!(unique.len(), all.len());
        for s in &all {
            service_name(s).unwrap();
        }
    }

    #[test]
    fn spec_names_ignore_the_directory() {
        let spec = |s: &str| s.parse::<crate::NetworkSpec>().unwrap();
        assert_eq!(spec("dimacs:../x/USA-road-d.NY").name(), "USA-road-d.NY");
        let a = ServiceNames::for_spec("p", &spec("sstd:/a/cal")).unwrap();
        assert_eq!(a, ServiceNames::for_spec("p", &spec("sstd:cal")).unwrap());
    }

    #[test]
    fn bad_prefixes_are_refused_with_a_reason() {
        for p in ["", "/x", "x/", "a//b", "has space"] {
            let e = ServiceNames::new(p, "city").unwrap_err().to_string();
            assert!(e.contains("prefix"), "{p:?}: {e}");
        }
        assert!(ServiceNames::new("x", "").is_err());
        let long = "p".repeat(300);
        assert!(ServiceNames::new(&long, "city")
            .unwrap_err()
            .to_string()
            .contains("iceoryx2 allows"));
    }

    #[test]
    fn prefix_resolution_order() {
        assert_eq!(resolve_prefix(Some("flag")), "flag");
        // The environment is process-global: only read it here, set nothing.
        let expected = match std::env::var(PREFIX_ENV) {
            Ok(p) if !p.is_empty() => p,
            _ => DEFAULT_PREFIX.to_string(),
        };
        assert_eq!(resolve_prefix(None), expected);
    }
}
