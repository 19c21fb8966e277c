//! One row per measured stage, and the three ways they leave the measurement: a table on
//! stdout, `latency.json` and `latency.csv`.

use std::fmt::Write as _;

use hdrhistogram::Histogram;
use serde_json::{json, Value};
use tdroute_common::wire::LatencySummary;

/// Who measured a stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The router's HDR histograms, read through its status service.
    Router,
    /// This measurement's client, per answer or update.
    Client,
    /// The predictor's own summary at exit (p50, p99, max only).
    Predictor,
    /// The router's per-pass log lines (`tdroute-router run --verbose --json-log`).
    RouterLog,
}

impl Source {
    /// Name in the table, CSV and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Source::Router => "router",
            Source::Client => "client",
            Source::Predictor => "predictor",
            Source::RouterLog => "router_log",
        }
    }
}

/// Percentiles of one stage in ns; `None` where the source does not report that percentile.
#[derive(Debug, Clone, PartialEq)]
pub struct StageRow {
    /// Stage name (the router's stage names where it measures them).
    pub name: String,
    /// From which stamp to which, in words.
    pub span: String,
    /// Who measured it.
    pub source: Source,
    /// Samples.
    pub count: u64,
    /// Median (ns).
    pub p50_ns: u64,
    /// 90th percentile (ns).
    pub p90_ns: Option<u64>,
    /// 99th percentile (ns).
    pub p99_ns: u64,
    /// 99.9th percentile (ns).
    pub p999_ns: Option<u64>,
    /// Largest sample (ns).
    pub max_ns: u64,
}

impl StageRow {
    /// A row from the router's status summary of a stage.
    pub fn from_summary(name: &str, span: &str, source: Source, s: &LatencySummary) -> Self {
        StageRow {
            name: name.into(),
            span: span.into(),
            source,
            count: s.count,
            p50_ns: s.p50_ns,
            p90_ns: Some(s.p90_ns),
            p99_ns: s.p99_ns,
            p999_ns: Some(s.p999_ns),
            max_ns: s.max_ns,
        }
    }

    /// A row from a client-side histogram.
    pub fn from_hist(name: &str, span: &str, h: &Histogram<u64>) -> Self {
        let q = |q: f64| {
            if h.is_empty() {
                0
            } else {
                h.value_at_quantile(q)
            }
        };
        StageRow {
            name: name.into(),
            span: span.into(),
            source: Source::Client,
            count: h.len(),
            p50_ns: q(0.5),
            p90_ns: Some(q(0.9)),
            p99_ns: q(0.99),
            p999_ns: Some(q(0.999)),
            max_ns: if h.is_empty() { 0 } else { h.max() },
        }
    }

    fn us(ns: u64) -> f64 {
        ns as f64 / 1e3
    }

    /// Count, p50, p90, p99, p99.9 and max as text: microseconds with `decimals` places, and
    /// `missing` for a percentile the source does not report (the table's and the CSV's cells).
    fn cells(&self, decimals: usize, missing: &str) -> [String; 6] {
        let f = |ns: u64| format!("{:.*}", decimals, Self::us(ns));
        let o = |v: Option<u64>| v.map_or_else(|| missing.to_string(), f);
        [
            self.count.to_string(),
            f(self.p50_ns),
            o(self.p90_ns),
            f(self.p99_ns),
            o(self.p999_ns),
            f(self.max_ns),
        ]
    }

    /// The row as one JSON object (microseconds).
    pub fn to_json(&self) -> Value {
        let opt = |v: Option<u64>| v.map_or(Value::Null, |ns| json!(Self::us(ns)));
        json!({
            "stage": self.name, "span": self.span, "source": self.source.name(), "count": self.count,
            "p50_us": Self::us(self.p50_ns), "p90_us": opt(self.p90_ns), "p99_us": Self::us(self.p99_ns),
            "p999_us": opt(self.p999_ns), "max_us": Self::us(self.max_ns),
        })
    }
}

/// The table printed on stdout.
pub fn table(rows: &[StageRow]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<22} {:<9} {:>8} {:>11} {:>11} {:>11} {:>11} {:>11}  span",
        "stage (us)", "source", "count", "p50", "p90", "p99", "p99.9", "max"
    );
    for r in rows {
        let [count, p50, p90, p99, p999, max] = r.cells(1, "-");
        let _ = writeln!(
            s,
            "{:<22} {:<9} {count:>8} {p50:>11} {p90:>11} {p99:>11} {p999:>11} {max:>11}  {}",
            r.name,
            r.source.name(),
            r.span
        );
    }
    s
}

/// CSV with a header line; empty fields where a percentile is not reported.
pub fn csv(rows: &[StageRow]) -> String {
    let mut s = String::from("stage,source,count,p50_us,p90_us,p99_us,p999_us,max_us,span\n");
    for r in rows {
        let _ = writeln!(
            s,
            "{},{},{},\"{}\"",
            r.name,
            r.source.name(),
            r.cells(3, "").join(","),
            r.span.replace('"', "'")
        );
    }
    s
}

/// The replanning passes in the router's JSON log (`snapshot_accepted` and `deadline_missed`
/// lines of `--verbose`): `(received_ns, replan_ns)` of each, in log order.
pub fn replan_passes(log: &str) -> Vec<(u64, u64)> {
    let num = |v: &Value| v.as_str().and_then(|s| s.parse::<u64>().ok());
    log.lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .filter(|v| v["event"] == "snapshot_accepted" || v["event"] == "deadline_missed")
        .filter_map(|v| Some((num(&v["received_ns"])?, num(&v["replan_ns"])?)))
        .collect()
}

/// The predictor's exit summary (`{"event":"summary", STAGE: {count, p50_ns, p99_ns, max_ns}}`
/// in its JSON log) as rows; stages it does not report are skipped.
pub fn predictor_rows(log: &str) -> Vec<StageRow> {
    let Some(v) = log
        .lines()
        .rev()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .find(|v| v["event"] == "summary")
    else {
        return Vec::new();
    };
    let spans = [
        ("advance", "simulation advanced to the publish time"),
        ("rollout", "horizon rolled out into the loaned sample"),
        ("seal", "checksum computed, producer timestamp taken"),
        ("send", "producer timestamp -> sent and notified"),
        ("publish", "whole publish cycle"),
    ];
    let mut rows = Vec::new();
    for (name, span) in spans {
        let s = &v[name];
        let (Some(count), Some(p50), Some(p99), Some(max)) = (
            s["count"].as_u64(),
            s["p50_ns"].as_u64(),
            s["p99_ns"].as_u64(),
            s["max_ns"].as_u64(),
        ) else {
            continue;
        };
        rows.push(StageRow {
            name: format!("predictor_{name}"),
            span: span.into(),
            source: Source::Predictor,
            count,
            p50_ns: p50,
            p90_ns: None,
            p99_ns: p99,
            p999_ns: None,
            max_ns: max,
        });
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_render_in_every_format() {
        let mut h = Histogram::<u64>::new_with_bounds(1, 1_000_000_000, 3).unwrap();
        for v in 1..=1000u64 {
            h.record(v * 1000).unwrap();
        }
        let a = StageRow::from_hist("round_trip", "sent -> received", &h);
        assert_eq!(a.count, 1000);
        assert!((499_000..=501_000).contains(&a.p50_ns), "{a:?}");
        assert!((989_000..=991_000).contains(&a.p99_ns), "{a:?}");
        let b = StageRow::from_summary(
            "replan",
            "received -> last update",
            Source::Router,
            &LatencySummary {
                count: 3,
                p50_ns: 2_000,
                p90_ns: 3_000,
                p99_ns: 4_000,
                p999_ns: 5_000,
                max_ns: 6_000,
            },
        );
        let rows = [a, b];
        let c = csv(&rows);
        let lines: Vec<&str> = c.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines[2].starts_with("replan,router,3,2.000,3.000,4.000,5.000,6.000,"));
        assert!(table(&rows).lines().nth(2).unwrap().contains("replan"));
        assert_eq!(rows[1].to_json()["p999_us"], 5.0);
    }

    #[test]
    fn predictor_summary_is_parsed_and_missing_stages_skipped() {
        let log = "publishing ...\n{\"event\":\"publish\",\"sequence\":1}\n\
                   {\"event\":\"summary\",\"rollout\":{\"count\":4,\"p50_ns\":10,\"p99_ns\":20,\"max_ns\":30}}\n";
        let rows = predictor_rows(log);
        assert_eq!(rows.len(), 1);
        assert_eq!(rows[0].name, "predictor_rollout");
        assert_eq!(
            (rows[0].count, rows[0].p99_ns, rows[0].p90_ns),
            (4, 20, None)
        );
        assert!(predictor_rows("no json here").is_empty());
    }

    /// The router's per-pass lines, accepted and missed, are read; other events, text lines
    /// and lines without the times are not.
    #[test]
    fn replan_passes_are_read_from_the_router_log() {
        let log = r#"{"event":"started","services":"x/cal/route","t_ns":1}
{"event":"snapshot_accepted","received_ns":"100","replan_ns":"30","sequence":"2","t_ns":2,"updates":"9"}
tdroute-router: snapshot_accepted sequence=3 updates=9
{"event":"deadline_missed","received_ns":"200","replan_ns":"70","sequence":"3","t_ns":3,"updates":"9"}
{"event":"snapshot_accepted","sequence":"4","t_ns":4,"updates":"9"}
{"event":"snapshot_rejected","received_ns":"300","replan_ns":"1","sequence":"5","t_ns":5}
"#;
        assert_eq!(replan_passes(log), vec![(100, 30), (200, 70)]);
    }
}
