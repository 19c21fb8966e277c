//! Errors of the transport layer: each names the service and says what to do about it.
#![warn(missing_docs)]

/// A transport failure. `Display` names the service and the cause.
#[derive(Debug, thiserror::Error)]
#[allow(missing_docs)] // the variants are documented; their fields are named by the messages
pub enum IpcError {
    /// A service name iceoryx2 does not accept (prefix or network).
    #[error("bad service name: {0}")]
    BadName(String),
    /// The process's iceoryx2 node could not be created.
    #[error("cannot create iceoryx2 node: {0}")]
    Node(String),
    /// A service could not be created or opened.
    #[error("cannot create or open service {service}: {what}")]
    Service { service: String, what: String },
    /// A second snapshot publisher for the same network and prefix.
    #[error(
        "service {service} already has a publisher (only one predictor may publish snapshots \
         for a network and prefix); stop the other one or use another --prefix"
    )]
    PublisherExists { service: String },
    /// A second router for the same network and prefix.
    #[error(
        "service {service} already has a server (only one router may serve a network and \
         prefix); stop the other one or use another --prefix"
    )]
    ServerExists { service: String },
    /// /dev/shm cannot hold the service's worst case.
    #[error(
        "not enough shared memory for {service}: it may need up to {needed} bytes ({needed_mib} \
         MiB) but {path} has {available} bytes free; enlarge it (e.g. `mount -o remount,size=2G \
         /dev/shm`) or lower the number of subscribers/slots"
    )]
    ShmTooSmall {
        service: String,
        path: String,
        needed: u64,
        needed_mib: u64,
        available: u64,
    },
    /// The router already has as many clients as it admits.
    #[error(
        "service {service} has no room for another client ({what}): the router takes at most \
         `tdroute-router run --max-clients` clients at once; wait for one to disconnect or \
         restart the router with a larger --max-clients"
    )]
    Full { service: String, what: String },
    /// The service exists with limits smaller than this process needs.
    #[error(
        "service {service} exists with smaller limits than this process needs ({what}): it was \
         created by processes started earlier (clients started before the router, or left from \
         a router with a smaller --max-clients); stop them or use another --prefix"
    )]
    TooSmall { service: String, what: String },
    /// `statvfs` of the shared-memory filesystem failed.
    #[error("cannot query free space of {path}: {err}")]
    ShmQuery { path: String, err: String },
    /// An operation on a port (loan, send, receive, ...) failed.
    #[error("{op} on {service} failed: {what}")]
    Port {
        service: String,
        op: &'static str,
        what: String,
    },
    /// A snapshot loan longer than the publisher was created for.
    #[error("snapshot of {len} values does not fit the service's {max} values")]
    TooLarge { len: usize, max: usize },
    /// The WaitSet could not be created, attached to, or waited on.
    #[error("waiting failed: {0}")]
    Wait(String),
}

impl IpcError {
    /// Whether a wait ended because SIGINT/SIGTERM arrived (iceoryx2 reports it as an
    /// `InterruptSignal` / `TerminationRequest` failure of the wait), not because of a fault.
    pub fn is_interrupt(&self) -> bool {
        let what = match self {
            IpcError::Port { what, .. } | IpcError::Wait(what) => what,
            _ => return false,
        };
        what.contains("InterruptSignal") || what.contains("TerminationRequest")
    }

    /// A port or node limit of the service was reached ([`IpcError::Full`]), or an existing
    /// service is smaller than requested ([`IpcError::TooSmall`]); iceoryx2 0.10 names these
    /// `ExceedsMaxSupported*`, `ExceedsMaxNumberOfNodes` and `DoesNotSupportRequested*`.
    fn classify(service: &str, what: String) -> Option<Self> {
        let service = service.to_string();
        if what.contains("ExceedsMaxSupported") || what.contains("ExceedsMaxNumberOfNodes") {
            Some(IpcError::Full { service, what })
        } else if what.contains("DoesNotSupportRequested") {
            Some(IpcError::TooSmall { service, what })
        } else {
            None
        }
    }

    pub(crate) fn port(service: &str, op: &'static str, e: impl std::fmt::Debug) -> Self {
        let what = format!("{e:?}");
        if let Some(e) = Self::classify(service, what.clone()) {
            return e;
        }
        IpcError::Port {
            service: service.to_string(),
            op,
            what,
        }
    }
    /// A refused second publisher becomes [`IpcError::PublisherExists`].
    pub(crate) fn publisher(
        service: &str,
        e: iceoryx2::port::publisher::PublisherCreateError,
    ) -> Self {
        match e {
            iceoryx2::port::publisher::PublisherCreateError::ExceedsMaxSupportedPublishers => {
                IpcError::PublisherExists {
                    service: service.to_string(),
                }
            }
            e => IpcError::port(service, "create publisher", e),
        }
    }
    pub(crate) fn service(service: &str, e: impl std::fmt::Debug) -> Self {
        let what = format!("{e:?}");
        Self::classify(service, what.clone()).unwrap_or(IpcError::Service {
            service: service.to_string(),
            what,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interrupts_are_told_apart_from_faults() {
        let i = IpcError::port("a/b", "wait for events", "InterruptSignal");
        assert!(i.is_interrupt());
        assert!(IpcError::Wait("TerminationRequest".into()).is_interrupt());
        assert!(!IpcError::port("a/b", "receive", "ConnectionFailure").is_interrupt());
        assert!(!IpcError::BadName("InterruptSignal".into()).is_interrupt());
    }

    #[test]
    fn limits_become_full_or_too_small() {
        let e = IpcError::port(
            "p/n/replan",
            "create subscriber",
            "ExceedsMaxSupportedSubscribers",
        );
        assert!(matches!(e, IpcError::Full { .. }), "{e:?}");
        assert!(e.to_string().contains("--max-clients"), "{e}");
        let e = IpcError::service(
            "p/n/route",
            "RequestResponseOpenError(ExceedsMaxNumberOfNodes)",
        );
        assert!(matches!(e, IpcError::Full { .. }), "{e:?}");
        let e = IpcError::service("p/n/replan", "DoesNotSupportRequestedAmountOfSubscribers");
        assert!(matches!(e, IpcError::TooSmall { .. }), "{e:?}");
        assert!(matches!(
            IpcError::service("p/n/route", "IncompatibleTypes"),
            IpcError::Service { .. }
        ));
    }
}
