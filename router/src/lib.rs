//! tdroute-router: time-dependent routing on predicted travel-time snapshots.
