//! What `tdroute-router eval` reports over all pairs, computed from the per-pair records alone
//! (so a reader of the per-pair CSV recomputes exactly the same numbers).
//!
//! lambda, the paper's `mean(T_i - tau_i)`, in four variants:
//! - `lambda_paper_published`: `T` = static *planned* time, `tau` = Algorithm 1's *own* time.
//!   This is what the paper compared: both numbers are what each algorithm believes.
//! - `lambda_paper`: `T` = static *realized* time, `tau` = the paper route driven under fifo.
//! - `lambda_fifo`: `T` = static *realized* time, `tau` = the exact fifo time. Never negative.
//! - `lambda_fifo_planned`: `T` = static *planned* time, `tau` = the exact fifo time.
//!
//! The "saving" of a pair is `static_realized - tau` (fifo or paper route, all driven under fifo).

use serde::Serialize;
use tdroute_common::pair_csv::PairRecord;
use tdroute_common::stats::{mean, quantile_sorted};

/// Relative tolerance below which two travel times count as equal.
pub const REL_EPS: f64 = 1e-9;

fn better(a: f64, b: f64) -> bool {
    a < b - REL_EPS * b.abs().max(1.0)
}

/// Percentiles of one per-pair quantity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Distribution {
    /// Arithmetic mean.
    pub mean: f64,
    /// Smallest value (the 0 % quantile).
    pub min: f64,
    /// 5 % quantile.
    pub p5: f64,
    /// 25 % quantile.
    pub p25: f64,
    /// Median.
    pub p50: f64,
    /// 75 % quantile.
    pub p75: f64,
    /// 95 % quantile.
    pub p95: f64,
    /// 99 % quantile.
    pub p99: f64,
    /// Largest value (the 100 % quantile).
    pub max: f64,
}

impl Distribution {
    /// The distribution of `xs` (linear interpolation between order statistics; NaN for none).
    pub fn of(xs: &[f64]) -> Self {
        let mut v = xs.to_vec();
        v.sort_by(f64::total_cmp);
        let q = |p| quantile_sorted(&v, p);
        Distribution {
            mean: mean(&v),
            min: q(0.0),
            p5: q(0.05),
            p25: q(0.25),
            p50: q(0.5),
            p75: q(0.75),
            p95: q(0.95),
            p99: q(0.99),
            max: q(1.0),
        }
    }
}

/// How the paper-mode route compares with the exact route when both are driven under fifo.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperVsFifo {
    /// Pairs where the paper route arrives later than the fifo route.
    pub worse_count: usize,
    /// `worse_count` as a share of all pairs.
    pub worse_share: f64,
    /// Mean excess (s) over those pairs (0 when there are none).
    pub mean_excess_when_worse: f64,
    /// Largest excess (s) over those pairs (0 when there are none).
    pub max_excess: f64,
    /// Mean excess relative to the fifo time over those pairs.
    pub mean_rel_excess_when_worse: f64,
    /// Pairs where Algorithm 1's own time differs from its route driven under fifo.
    pub own_differs_count: usize,
}

/// The summary of one evaluation run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Pairs evaluated.
    pub pairs: usize,
    /// Mean of static planned minus Algorithm 1's own time: the figure the paper compares
    /// (docs/CLI.md, `eval`: "lambda = mean(T - tau)").
    pub lambda_paper_published: f64,
    /// Mean of static realized minus the paper route driven under fifo.
    pub lambda_paper: f64,
    /// Mean of static realized minus the exact fifo time (never negative).
    pub lambda_fifo: f64,
    /// Mean of static planned minus the exact fifo time.
    pub lambda_fifo_planned: f64,
    /// `static_realized - fifo` per pair.
    pub saving_fifo: Distribution,
    /// `static_realized - paper_fifo` per pair.
    pub saving_paper: Distribution,
    /// Saving relative to the static realized time, fifo route.
    pub rel_saving_fifo: Distribution,
    /// Pairs where the fifo route beats the static route (driven under fifo).
    pub share_improved_fifo: f64,
    /// Pairs where the paper route beats the static route (both driven under fifo).
    pub share_improved_paper: f64,
    /// Pairs where the paper route is *slower* than the static route, both driven under fifo.
    pub share_paper_worse_than_static: f64,
    /// The paper route against the exact fifo route.
    pub paper_vs_fifo: PaperVsFifo,
    /// Query latency (us) of the static mode.
    pub latency_us_static: Distribution,
    /// Query latency (us) of the paper mode (Algorithm 1).
    pub latency_us_paper: Distribution,
    /// Query latency (us) of the fifo mode.
    pub latency_us_fifo: Distribution,
}

fn share(n: usize, of: usize) -> f64 {
    if of == 0 {
        f64::NAN
    } else {
        n as f64 / of as f64
    }
}

impl Summary {
    /// The summary of the per-pair records of one run.
    pub fn of(records: &[PairRecord]) -> Self {
        let n = records.len();
        let col = |f: &dyn Fn(&PairRecord) -> f64| records.iter().map(f).collect::<Vec<f64>>();
        let saving_fifo = col(&|r| r.static_realized - r.fifo);
        let saving_paper = col(&|r| r.static_realized - r.paper_fifo);
        let worse: Vec<&PairRecord> = records
            .iter()
            .filter(|r| better(r.fifo, r.paper_fifo))
            .collect();
        let excess: Vec<f64> = worse.iter().map(|r| r.paper_fifo - r.fifo).collect();
        let rel_excess: Vec<f64> = worse
            .iter()
            .map(|r| (r.paper_fifo - r.fifo) / r.fifo)
            .collect();
        let or0 = |x: f64| if x.is_nan() { 0.0 } else { x };
        Summary {
            pairs: n,
            lambda_paper_published: mean(&col(&|r| r.static_planned - r.paper_own)),
            lambda_paper: mean(&saving_paper),
            lambda_fifo: mean(&saving_fifo),
            lambda_fifo_planned: mean(&col(&|r| r.static_planned - r.fifo)),
            saving_fifo: Distribution::of(&saving_fifo),
            saving_paper: Distribution::of(&saving_paper),
            rel_saving_fifo: Distribution::of(&col(&|r| {
                (r.static_realized - r.fifo) / r.static_realized
            })),
            share_improved_fifo: share(
                records
                    .iter()
                    .filter(|r| better(r.fifo, r.static_realized))
                    .count(),
                n,
            ),
            share_improved_paper: share(
                records
                    .iter()
                    .filter(|r| better(r.paper_fifo, r.static_realized))
                    .count(),
                n,
            ),
            share_paper_worse_than_static: share(
                records
                    .iter()
                    .filter(|r| better(r.static_realized, r.paper_fifo))
                    .count(),
                n,
            ),
            paper_vs_fifo: PaperVsFifo {
                worse_count: worse.len(),
                worse_share: share(worse.len(), n),
                mean_excess_when_worse: or0(mean(&excess)),
                max_excess: excess.iter().copied().fold(0.0, f64::max),
                mean_rel_excess_when_worse: or0(mean(&rel_excess)),
                own_differs_count: records
                    .iter()
                    .filter(|r| {
                        better(r.paper_own, r.paper_fifo) || better(r.paper_fifo, r.paper_own)
                    })
                    .count(),
            },
            latency_us_static: Distribution::of(&col(&|r| r.static_us)),
            latency_us_paper: Distribution::of(&col(&|r| r.paper_us)),
            latency_us_fifo: Distribution::of(&col(&|r| r.fifo_us)),
        }
    }

    /// The names of [`Self::csv_columns`], in order: the summary CSV's header is known before
    /// any pair is evaluated (so `eval` checks an existing file's header before the run).
    pub fn csv_column_names() -> Vec<&'static str> {
        Summary::of(&[])
            .csv_columns()
            .into_iter()
            .map(|c| c.0)
            .collect()
    }

    /// The one-row-per-run summary CSV columns: (name, value), in order.
    pub fn csv_columns(&self) -> Vec<(&'static str, f64)> {
        vec![
            ("pairs", self.pairs as f64),
            ("lambda_paper_published", self.lambda_paper_published),
            ("lambda_paper", self.lambda_paper),
            ("lambda_fifo", self.lambda_fifo),
            ("lambda_fifo_planned", self.lambda_fifo_planned),
            ("saving_fifo_p5", self.saving_fifo.p5),
            ("saving_fifo_p50", self.saving_fifo.p50),
            ("saving_fifo_p95", self.saving_fifo.p95),
            ("saving_fifo_max", self.saving_fifo.max),
            ("rel_saving_fifo_mean", self.rel_saving_fifo.mean),
            ("share_improved_fifo", self.share_improved_fifo),
            ("share_improved_paper", self.share_improved_paper),
            (
                "share_paper_worse_than_static",
                self.share_paper_worse_than_static,
            ),
            (
                "paper_worse_than_fifo_share",
                self.paper_vs_fifo.worse_share,
            ),
            (
                "paper_worse_than_fifo_mean_excess",
                self.paper_vs_fifo.mean_excess_when_worse,
            ),
            (
                "paper_worse_than_fifo_max_excess",
                self.paper_vs_fifo.max_excess,
            ),
            ("static_us_p50", self.latency_us_static.p50),
            ("static_us_p99", self.latency_us_static.p99),
            ("paper_us_p50", self.latency_us_paper.p50),
            ("paper_us_p99", self.latency_us_paper.p99),
            ("fifo_us_p50", self.latency_us_fifo.p50),
            ("fifo_us_p99", self.latency_us_fifo.p99),
        ]
    }

    /// A short human-readable report.
    pub fn human(&self) -> String {
        let s = &self.saving_fifo;
        let p = &self.paper_vs_fifo;
        format!(
            "pairs: {}\n\
             lambda (s), mean(T - tau):\n\
             \x20 paper, as published (T = static planned, tau = Algorithm 1's own time): {:.3}\n\
             \x20 paper, driven      (T = static realized, tau = paper route under fifo): {:.3}\n\
             \x20 fifo,  driven      (T = static realized, tau = exact fifo time):       {:.3}\n\
             \x20 fifo vs planned    (T = static planned,  tau = exact fifo time):       {:.3}\n\
             saving of the fifo route over static (s): p5 {:.2}  p25 {:.2}  p50 {:.2}  p75 {:.2}  p95 {:.2}  max {:.2}\n\
             pairs improved: fifo {:.1} %, paper {:.1} % (paper worse than static in {:.1} %)\n\
             paper route slower than the exact fifo route (both under fifo): {} pairs ({:.1} %), \
             mean excess {:.2} s ({:.2} %), max {:.2} s\n\
             Algorithm 1's own time differs from its route driven under fifo in {} pairs\n\
             latency p50/p99 (us): static {:.1}/{:.1}  paper {:.1}/{:.1}  fifo {:.1}/{:.1}",
            self.pairs,
            self.lambda_paper_published,
            self.lambda_paper,
            self.lambda_fifo,
            self.lambda_fifo_planned,
            s.p5,
            s.p25,
            s.p50,
            s.p75,
            s.p95,
            s.max,
            100.0 * self.share_improved_fifo,
            100.0 * self.share_improved_paper,
            100.0 * self.share_paper_worse_than_static,
            p.worse_count,
            100.0 * p.worse_share,
            p.mean_excess_when_worse,
            100.0 * p.mean_rel_excess_when_worse,
            p.max_excess,
            p.own_differs_count,
            self.latency_us_static.p50,
            self.latency_us_static.p99,
            self.latency_us_paper.p50,
            self.latency_us_paper.p99,
            self.latency_us_fifo.p50,
            self.latency_us_fifo.p99,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(planned: f64, realized: f64, own: f64, paper: f64, fifo: f64) -> PairRecord {
        PairRecord {
            static_planned: planned,
            static_realized: realized,
            paper_own: own,
            paper_fifo: paper,
            fifo,
            ..PairRecord::default()
        }
    }

    #[test]
    fn lambdas_shares_and_paper_excess() {
        let rs = vec![
            rec(46.0, 50.0, 36.0, 40.0, 38.0),
            rec(10.0, 10.0, 10.0, 10.0, 10.0),
            rec(20.0, 30.0, 25.0, 31.0, 24.0),
        ];
        let s = Summary::of(&rs);
        assert_eq!(s.pairs, 3);
        assert!((s.lambda_paper_published - (10.0 + 0.0 - 5.0) / 3.0).abs() < 1e-12);
        assert!((s.lambda_paper - (10.0 + 0.0 - 1.0) / 3.0).abs() < 1e-12);
        assert!((s.lambda_fifo - (12.0 + 0.0 + 6.0) / 3.0).abs() < 1e-12);
        assert!((s.lambda_fifo_planned - (8.0 + 0.0 - 4.0) / 3.0).abs() < 1e-12);
        assert!((s.share_improved_fifo - 2.0 / 3.0).abs() < 1e-12);
        assert!((s.share_improved_paper - 1.0 / 3.0).abs() < 1e-12);
        assert!((s.share_paper_worse_than_static - 1.0 / 3.0).abs() < 1e-12);
        assert_eq!(s.paper_vs_fifo.worse_count, 2);
        assert!((s.paper_vs_fifo.mean_excess_when_worse - 4.5).abs() < 1e-12);
        assert_eq!(s.paper_vs_fifo.max_excess, 7.0);
        assert_eq!(s.paper_vs_fifo.own_differs_count, 2);
        assert_eq!(s.saving_fifo.p50, 6.0);
        let cols = s.csv_columns();
        assert_eq!(cols[3], ("lambda_fifo", s.lambda_fifo));
        assert_eq!(cols.len(), 22);
    }
}
