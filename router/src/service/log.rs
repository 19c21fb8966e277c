//! The router's log lines on stderr: plain text, or one JSON object per line (`--json-log`).
//! Only events are logged (start, rejected/stale snapshots, deadline misses), never per
//! request, so logging stays off the request path.

/// Where and how to log.
#[derive(Debug, Clone, Copy)]
pub struct Log {
    pub json: bool,
    /// Log every accepted snapshot too (otherwise only misses).
    pub verbose: bool,
}

impl Log {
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

    pub fn snapshot_accepted(&self, seq: u64, updates: usize, missed: bool) {
        if self.verbose || missed {
            self.event(
                if missed {
                    "deadline_missed"
                } else {
                    "snapshot_accepted"
                },
                &[
                    ("sequence", &seq.to_string()),
                    ("updates", &updates.to_string()),
                ],
            );
        }
    }
}
