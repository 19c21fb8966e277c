//! tdroute-router: time-dependent routing on predicted travel-time snapshots.
pub mod plot;
