//! Every iceoryx2 service name, built in one place from a prefix and a network name.
//!
//! `{prefix}/{network}/{service}` with service one of `snapshot`, `snapshot-event`, `route`,
//! `status`, `request-event`, `replan`, `answer-event` (docs/WIRE.md). The prefix lets several
//! demos and tests share a machine without seeing each other's services.
//!
//! [`running_routers`] finds the routers of a prefix from these names, so that a client need not
//! be told the network when only one router runs (docs/CLI.md, "Finding the router").

use iceoryx2::node::{NodeState, NodeView};
use iceoryx2::prelude::*;

use super::IpcError;

/// Prefix used when neither `--prefix` nor `TDROUTE_PREFIX` says otherwise.
pub const DEFAULT_PREFIX: &str = "tdroute";
/// Environment variable overriding the default prefix.
pub const PREFIX_ENV: &str = "TDROUTE_PREFIX";
/// iceoryx2's limit on a service name (bytes).
const MAX_SERVICE_NAME: usize = 255;
/// The service a running router is found by (request-response; only a router serves it).
const ROUTE_SERVICE: &str = "route";
/// Start of the iceoryx2 node name of every router process (`tdroute-router run`): clients and
/// predictors open the same services under other node names, so this is how
/// [`running_routers`] tells a router's node from theirs.
pub const ROUTER_NODE_PREFIX: &str = "tdroute-router-";

/// The node name a router process uses: [`ROUTER_NODE_PREFIX`] and its process id. One
/// function for the router and for [`running_routers`], so the two cannot drift apart.
pub fn router_node_name(pid: u32) -> String {
    format!("{ROUTER_NODE_PREFIX}{pid}")
}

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

    /// The prefix as given (it is used unchanged in the names).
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
        self.name(ROUTE_SERVICE)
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

/// The network part of `service` if it is the route service of a network under `prefix`
/// (`{prefix}/{network}/route`, the network without `/`); `None` for any other name, including
/// the services of a longer prefix that starts with this one (`prefix/x/{network}/route`).
pub fn network_of_route_service<'a>(prefix: &str, service: &'a str) -> Option<&'a str> {
    let rest = service.strip_prefix(prefix)?.strip_prefix('/')?;
    let network = rest.strip_suffix(ROUTE_SERVICE)?.strip_suffix('/')?;
    (!network.is_empty() && !network.contains('/')).then_some(network)
}

/// The networks (as they appear in service names, [`ServiceNames::network`]) that a live router
/// serves under `prefix` right now: sorted, each once.
///
/// A network counts when its `route` service has a node that is alive and named by
/// [`router_node_name`]. So the services a killed router left in shared memory do not count
/// (iceoryx2 sees its node as dead), nor do services that only clients or a predictor hold open.
/// It reads what the services and nodes have registered in shared memory (no port is opened, no
/// request sent): a router that is alive but stuck still counts, and a call to it then times
/// out. The cost grows with the number of services on the machine (each one's static config is
/// read), about a millisecond for a few hundred.
pub fn running_routers(prefix: &str) -> Result<Vec<String>, IpcError> {
    // Validates the prefix the same way as every other name built from it.
    ServiceNames::new(prefix, "x")?;
    let mut found = Vec::new();
    <ipc::Service as Service>::list(&Config::default(), |details| {
        let name = details.static_details.name().as_str();
        let Some(network) = network_of_route_service(prefix, name) else {
            return CallbackProgression::Continue;
        };
        if !matches!(
            details.static_details.messaging_pattern(),
            iceoryx2::service::static_config::messaging_pattern::MessagingPattern::RequestResponse(
                _
            )
        ) {
            return CallbackProgression::Continue;
        }
        let served = details.dynamic_details.as_ref().is_some_and(|d| {
            d.nodes.iter().any(|n| match n {
                NodeState::Alive(view) => view
                    .details()
                    .as_ref()
                    .is_some_and(|d| d.name().as_str().starts_with(ROUTER_NODE_PREFIX)),
                _ => false,
            })
        });
        if served {
            found.push(network.to_string());
        }
        CallbackProgression::Continue
    })
    .map_err(|e| IpcError::Service {
        service: format!("{prefix}/*/{ROUTE_SERVICE}"),
        what: format!("cannot list the services: {e:?}"),
    })?;
    found.sort();
    found.dedup();
    Ok(found)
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
    fn the_route_service_names_its_network_under_exactly_this_prefix() {
        let n = ServiceNames::new("tests/1/a", "builtin:city").unwrap();
        assert_eq!(
            network_of_route_service("tests/1/a", &n.route()),
            Some("builtin_city")
        );
        for other in n.all().iter().filter(|s| **s != n.route()) {
            assert_eq!(
                network_of_route_service("tests/1/a", other),
                None,
                "{other}"
            );
        }
        // A shorter prefix does not see the longer one's network as "a/builtin_city".
        assert_eq!(network_of_route_service("tests/1", &n.route()), None);
        assert_eq!(network_of_route_service("tests/1/", &n.route()), None);
        assert_eq!(network_of_route_service("tests/1/ab", &n.route()), None);
        assert_eq!(
            network_of_route_service("tests/1/a", "tests/1/a/route"),
            None
        );
        assert_eq!(
            network_of_route_service("tests/1/a", "tests/1/a//route"),
            None
        );
        assert_eq!(
            network_of_route_service("tests/1/a", "tests/1/a/cityroute"),
            None
        );
    }

    #[test]
    fn no_router_runs_under_a_fresh_prefix_and_a_bad_prefix_is_refused() {
        let p = format!("tdtest/{}/names-none", std::process::id());
        assert_eq!(running_routers(&p).unwrap(), Vec::<String>::new());
        assert!(running_routers("a//b").is_err());
    }

    #[test]
    fn router_node_names_carry_the_prefix() {
        assert!(router_node_name(42).starts_with(ROUTER_NODE_PREFIX));
        assert!(router_node_name(42).ends_with("42"));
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
