//! Errors of the transport layer: each names the service and says what to do about it.

/// A transport failure. `Display` names the service and the cause.
#[derive(Debug, thiserror::Error)]
pub enum IpcError {
    #[error("bad service name: {0}")]
    BadName(String),
    #[error("cannot create iceoryx2 node: {0}")]
    Node(String),
    #[error("cannot create or open service {service}: {what}")]
    Service { service: String, what: String },
    #[error(
        "service {service} already has a publisher (only one predictor may publish snapshots \
         for a network and prefix); stop the other one or use another --prefix"
    )]
    PublisherExists { service: String },
    #[error(
        "service {service} already has a server (only one router may serve a network and \
         prefix); stop the other one or use another --prefix"
    )]
    ServerExists { service: String },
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
    #[error("cannot query free space of {path}: {err}")]
    ShmQuery { path: String, err: String },
    #[error("{op} on {service} failed: {what}")]
    Port {
        service: String,
        op: &'static str,
        what: String,
    },
    #[error("snapshot of {len} values does not fit the service's {max} values")]
    TooLarge { len: usize, max: usize },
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

    pub(crate) fn port(service: &str, op: &'static str, e: impl std::fmt::Debug) -> Self {
        IpcError::Port {
            service: service.to_string(),
            op,
            what: format!("{e:?}"),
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
        IpcError::Service {
            service: service.to_string(),
            what: format!("{e:?}"),
        }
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
}
