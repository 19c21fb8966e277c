//! `tdroute-router view`: a web view of a running pipeline (docs/VIEW.md).
//!
//! The view is one more client of the router: its IPC thread ([`pipeline`]) subscribes to the
//! snapshots and to every replan update, asks the router's status at a fixed period and sends
//! the page's route requests through `tdroute-client`; a small synchronous HTTP server
//! ([`http`], `tiny_http`) serves the page ([`page`], embedded in the binary: no CDN, no
//! tiles), the network's geometry once ([`geometry`]), each snapshot's delay factors as one
//! byte per arc of the viewed slot ([`delays`]) and a push channel of server-sent events
//! ([`push`]). Everything the HTTP threads read is in [`state`].
//!
//! Why it cannot slow the router: every channel from the pipeline to the view is latest-wins
//! or has safe overflow (the router and the predictor never wait for it), the status is asked
//! at a fixed period whatever the number of browsers, route requests go through a queue of
//! [`pipeline::QUEUE`] and are sent one at a time, and browsers are served from the view's own
//! copy of the state, so a slow or stuck browser holds up only its own push thread.

pub mod delays;
pub mod geometry;
pub mod http;
pub mod page;
pub mod pipeline;
pub mod push;
pub mod state;

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use tdroute_common::ipc::ServiceNames;
use tdroute_common::RoadNetwork;

/// What `tdroute-router view` was asked for.
#[derive(Debug, Clone)]
pub struct ViewConfig {
    /// Where to listen (loopback unless the user allowed more).
    pub listen: SocketAddr,
    /// The router's service names.
    pub names: ServiceNames,
    /// How often the router's status is asked.
    pub status_period: Duration,
    /// How long one call to the router may take.
    pub timeout: Duration,
}

/// Serves the view of `net` until SIGINT/SIGTERM. `on_listen` is called once with the bound
/// address (the command prints the URL). Returns an error message if it cannot listen or
/// cannot open the pipeline's services.
pub fn serve(
    net: RoadNetwork,
    cfg: &ViewConfig,
    on_listen: impl FnOnce(SocketAddr),
) -> Result<(), String> {
    let shared = Arc::new(state::Shared::new(Arc::new(net)));
    let (server, addr) = http::bind(cfg.listen)?;
    let (inbox, outbox) = pipeline::queue().map_err(|e| e.to_string())?;
    let workers = http::spawn_workers(server, shared.clone(), Arc::new(inbox));
    on_listen(addr);
    let r = pipeline::run(
        &shared,
        &pipeline::PipelineConfig {
            names: cfg.names.clone(),
            status_period: cfg.status_period,
            timeout: cfg.timeout,
        },
        outbox,
    );
    for w in workers {
        let _ = w.join();
    }
    r
}
