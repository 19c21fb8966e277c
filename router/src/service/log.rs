//! The router's log lines on stderr: plain text, or one JSON object per line (`--json-log`).
//! Only events are logged (start, rejected/stale snapshots, deadline misses), never per
//! request, so logging stays off the request path.

use super::core::PassEnd;

/// Where and how to log.
#[derive(Debug, Clone, Copy)]
pub struct Log {
    /// One JSON object per line instead of `key=value` text.
    pub json: bool,
    /// Log every accepted snapshot too (otherwise only misses).
    pub verbose: bool,
}

impl Log {
    /// Writes event `what` with its `fields` to stderr.
    pub fn event(&self, what: &str, fields: &[(&str, &str)]) {
        if self.json {
            let mut m = serde_json::Map::new();
            m.insert("event".into(), what.into());
            m.insert("t_ns".into(), tdroute_common::clock::now_ns().into());
            for (k, v) in fields {
                m.insert((*k).into(), (*v).into());
            }
            eprintln!("{}", serde_json::Value::Object(m));
        } else {
            let rest: Vec<String> = fields.iter().map(|(k, v)| format!("{k}={v}")).collect();
            eprintln!("tdroute-router: {what} {}", rest.join(" "));
        }
    }

    /// A replanning pass ended: logged if it missed its deadline, or always when verbose (with
    /// its times, so a measurement can pick passes by when their snapshot arrived).
    pub fn snapshot_accepted(&self, end: &PassEnd) {
        if self.verbose || end.deadline_missed {
            self.event(
                if end.deadline_missed {
                    "deadline_missed"
                } else {
                    "snapshot_accepted"
                },
                &[
                    ("sequence", &end.sequence.to_string()),
                    ("updates", &end.updates.to_string()),
                    ("received_ns", &end.received_ns.to_string()),
                    ("replan_ns", &end.replan_ns.to_string()),
                ],
            );
        }
    }
}
