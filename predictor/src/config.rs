//! Every parameter of the traffic model, with documented defaults (docs/CONFIG.md), readable from
//! a TOML file. Unknown keys are errors, and every error names the file and the field.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use tdroute_common::bounded::compact;
use tdroute_common::category::{CategoryToml, ClassifyToml};
use tdroute_common::load::osm::rules::OsmToml;
use tdroute_common::{CategoryTable, RoadNetwork};

use crate::speed_law::SpeedLaw;
use crate::turn::TurnTransform;

/// A bad configuration: `FILE: field: what was expected`.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError {
    /// The config file the error is in (empty for a config built in code).
    pub path: PathBuf,
    /// The field and what was expected of it.
    pub message: String,
}

impl ConfigError {
    fn new(path: &Path, message: impl Into<String>) -> Self {
        ConfigError {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.path.as_os_str().is_empty() {
            write!(f, "config: {}", self.message)
        } else {
            write!(f, "{}: {}", self.path.display(), self.message)
        }
    }
}
impl std::error::Error for ConfigError {}

/// A vehicle category (Table 2: thickness, maximum speed), with the share of vehicles it has.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleCategory {
    /// Name used in reports and the config's `[[vehicle]]` tables.
    pub name: String,
    /// Relative share of the fleet (any non-negative numbers; normalised).
    pub share: f32,
    /// Width of the vehicle (m): the paper's vehicle thickness.
    pub thickness_m: f32,
    /// Length of the vehicle including its gap to the one ahead at a standstill (m); only the
    /// continuous law's occupancy uses it.
    pub length_m: f32,
    /// Top speed of the category (km/h): a vehicle never drives faster than this, whatever the
    /// road allows.
    pub max_speed_kmh: f32,
}

/// External traffic at open nodes (the paper's Gaussian process, see docs/MODEL.md).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InflowConfig {
    /// Mean of the first draw at every open node (vehicles per period).
    pub initial_mean: f32,
    /// Standard deviation of every draw; the paper's range [0, 3].
    pub sigma: f32,
    /// Seconds between draws; each draw's count enters at once. `period_s = dt_s` is the paper's
    /// every-step process.
    pub period_s: f64,
    /// Upper clamp of a draw (the lower clamp is 0), which keeps the random walk bounded.
    pub max_count: u32,
}

impl Default for InflowConfig {
    fn default() -> Self {
        InflowConfig {
            initial_mean: 2.0,
            sigma: 1.0,
            period_s: 60.0,
            max_count: 5,
        }
    }
}

/// The ranges [`ModelConfig::validate`] accepts beyond the road categories' own
/// (`tdroute_common::category`), listed in docs/CONFIG.md. They keep the model's arithmetic
/// finite (every product of a weight, a length and a speed fits an `f32`) and its loops bounded
/// (`dt_s` sets the steps per simulated second, `inflow.max_count` the vehicles per draw).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Largest `alpha` and `beta` (occupancy thresholds; the continuous law's occupancy is a
    /// fraction of the road surface, the paper law's a few metres at most).
    pub occupancy_max: f64,
    /// Simulation step range (s).
    pub dt_s: (f64, f64),
    /// Largest `exit_weight` and vehicle `share`.
    pub weight_max: f64,
    /// Largest vehicle width (m); every vehicle size and speed must be positive.
    pub vehicle_thickness_m: f64,
    /// Largest vehicle length (m, including its gap at a standstill).
    pub vehicle_length_m: f64,
    /// Largest vehicle maximum speed (km/h).
    pub vehicle_speed_kmh: f64,
    /// Longest `inflow.period_s` (s).
    pub inflow_period_s_max: f64,
    /// Largest `inflow.max_count`.
    pub inflow_max_count: u32,
}

/// The documented bounds of every model key (docs/CONFIG.md).
pub const BOUNDS: Bounds = Bounds {
    occupancy_max: 1000.0,
    dt_s: (0.01, 600.0),
    weight_max: 1e6,
    vehicle_thickness_m: 10.0,
    vehicle_length_m: 100.0,
    vehicle_speed_kmh: 500.0,
    inflow_period_s_max: 86_400.0,
    inflow_max_count: 10_000,
};

/// All parameters of the traffic model. `Default` gives the documented defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelConfig {
    /// Occupancy up to which an arc is in free flow.
    pub alpha: f32,
    /// Occupancy beyond which an arc is jammed; `alpha < beta`.
    pub beta: f32,
    /// Simulation step (s).
    pub dt_s: f64,
    /// Occupancy -> speed law (Algorithm 2: continuous by default, or as printed).
    pub speed_law: SpeedLaw,
    /// Occupancy -> next-arc weight transform (Algorithm 3, docs/MODEL.md).
    pub turn_transform: TurnTransform,
    /// Lowest next-arc weight (0, 1]: a jammed arc keeps this much.
    pub jam_weight: f32,
    /// Weight of leaving the network (edge id -1) at an open node, next to arcs weighing <= 1.
    pub exit_weight: f32,
    /// The vehicle categories and their shares of the fleet.
    pub vehicles: Vec<VehicleCategory>,
    /// External traffic at open nodes.
    pub inflow: InflowConfig,
    /// Node ids open to external traffic; `None` keeps the network's own flags (boundary nodes).
    pub open_nodes: Option<Vec<u32>>,
    /// Road categories (`[classify]`, `[[category]]`) networks are loaded with.
    pub categories: CategoryTable,
}

impl Default for ModelConfig {
    fn default() -> Self {
        ModelConfig {
            alpha: 0.1,
            beta: 0.35,
            dt_s: 1.0,
            speed_law: SpeedLaw::Continuous,
            turn_transform: TurnTransform::Greenshields,
            jam_weight: 0.05,
            exit_weight: 1.0,
            vehicles: default_vehicles(),
            inflow: InflowConfig::default(),
            open_nodes: None,
            categories: CategoryTable::default(),
        }
    }
}

fn default_vehicles() -> Vec<VehicleCategory> {
    vec![
        VehicleCategory {
            name: "car".into(),
            share: 0.85,
            thickness_m: 1.8,
            length_m: 7.5,
            max_speed_kmh: 130.0,
        },
        VehicleCategory {
            name: "truck".into(),
            share: 0.15,
            thickness_m: 2.5,
            length_m: 15.0,
            max_speed_kmh: 90.0,
        },
    ]
}

/// The TOML document: every model key, plus the road tables of `tdroute_common::category`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelToml {
    alpha: Option<f32>,
    beta: Option<f32>,
    dt_s: Option<f64>,
    speed_law: Option<SpeedLaw>,
    turn_transform: Option<TurnTransform>,
    jam_weight: Option<f32>,
    exit_weight: Option<f32>,
    vehicle: Option<Vec<VehicleCategory>>,
    inflow: Option<InflowConfig>,
    open_nodes: Option<Vec<u32>>,
    classify: Option<ClassifyToml>,
    category: Option<Vec<CategoryToml>>,
    /// The real-time profile (`tdroute_common::realtime_profile`); read by `run`, checked here
    /// only for unknown keys and types.
    #[allow(dead_code)]
    realtime: Option<tdroute_common::realtime_profile::RealtimeToml>,
    osm: Option<OsmToml>,
}

impl ModelConfig {
    /// Reads and validates a TOML config file (docs/CONFIG.md); errors name the file and field.
    pub fn from_toml_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ConfigError::new(path, format!("cannot read config: {e}")))?;
        Self::from_toml_str(&text, path)
    }

    /// Parses and validates a TOML config; `origin` names the file in errors.
    pub fn from_toml_str(s: &str, origin: &Path) -> Result<Self, ConfigError> {
        let t: ModelToml = toml::from_str(s)
            .map_err(|e| ConfigError::new(origin, format!("invalid config: {e}")))?;
        let d = ModelConfig::default();
        let categories = CategoryTable::from_parts(t.classify, t.category, origin)
            .and_then(|c| c.with_osm(t.osm, origin))
            .map_err(|e| ConfigError::new(origin, e.message))?;
        let cfg = ModelConfig {
            alpha: t.alpha.unwrap_or(d.alpha),
            beta: t.beta.unwrap_or(d.beta),
            dt_s: t.dt_s.unwrap_or(d.dt_s),
            speed_law: t.speed_law.unwrap_or(d.speed_law),
            turn_transform: t.turn_transform.unwrap_or(d.turn_transform),
            jam_weight: t.jam_weight.unwrap_or(d.jam_weight),
            exit_weight: t.exit_weight.unwrap_or(d.exit_weight),
            vehicles: t.vehicle.unwrap_or(d.vehicles),
            inflow: t.inflow.unwrap_or(d.inflow),
            open_nodes: t.open_nodes,
            categories,
        };
        cfg.validate_at(origin)?;
        Ok(cfg)
    }

    /// The road categories (free-flow/jam speed, thickness) networks are loaded with.
    pub fn categories(&self) -> &CategoryTable {
        &self.categories
    }

    /// Replaces the road categories (e.g. for a test network built by hand).
    pub fn set_categories(&mut self, categories: CategoryTable) {
        self.categories = categories;
    }

    /// Checks every parameter's range, so that a config built in code fails with a message naming
    /// the field instead of producing NaN speeds later.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_at(Path::new(""))
    }

    fn validate_at(&self, origin: &Path) -> Result<(), ConfigError> {
        let err = |m: String| Err(ConfigError::new(origin, m));
        let b = &BOUNDS;
        // `x` within [lo, hi] (NaN never is).
        let within = |x: f64, (lo, hi): (f64, f64)| x >= lo && x <= hi;
        if !within(self.alpha as f64, (0.0, b.occupancy_max)) {
            return err(format!(
                "alpha = {}: expected a number >= 0 and at most {}",
                compact(self.alpha),
                b.occupancy_max
            ));
        }
        if !(self.alpha < self.beta && self.beta as f64 <= b.occupancy_max) {
            return err(format!(
                "alpha = {} and beta = {}: expected alpha < beta <= {}",
                compact(self.alpha),
                compact(self.beta),
                b.occupancy_max
            ));
        }
        if !within(self.dt_s, b.dt_s) {
            return err(format!(
                "dt_s = {}: expected a positive number of seconds in [{}, {}]",
                compact(self.dt_s),
                b.dt_s.0,
                b.dt_s.1
            ));
        }
        if !(self.jam_weight > 0.0 && self.jam_weight <= 1.0) {
            return err(format!(
                "jam_weight = {}: expected a number in (0, 1]",
                compact(self.jam_weight)
            ));
        }
        if !within(self.exit_weight as f64, (0.0, b.weight_max)) {
            return err(format!(
                "exit_weight = {}: expected a number >= 0 and at most {}",
                compact(self.exit_weight),
                b.weight_max
            ));
        }
        self.categories
            .validate(origin)
            .map_err(|e| ConfigError::new(origin, e.message))?;
        if self.vehicles.is_empty() || self.vehicles.len() > 255 {
            return err("[[vehicle]]: expected 1 to 255 vehicle categories".into());
        }
        let max_jam_kmh = self
            .categories
            .categories
            .iter()
            .map(|c| c.jam_mps * 3.6)
            .fold(0.0f32, f32::max);
        let mut share_sum = 0.0;
        for (i, v) in self.vehicles.iter().enumerate() {
            let at = |f: &str, what: &str| err(format!("vehicle {i} ({}): {f} {what}", v.name));
            let range = |f: &str, x: f32, hi: f64, unit: &str| {
                at(
                    f,
                    &format!(
                        "must be a positive number: expected {unit} in (0, {hi}], found {}",
                        compact(x)
                    ),
                )
            };
            if !within(v.share as f64, (0.0, b.weight_max)) {
                return at(
                    "share",
                    &format!(
                        "must be a number >= 0 and at most {}, found {}",
                        b.weight_max,
                        compact(v.share)
                    ),
                );
            }
            let positive_to = |x: f32, hi: f64| x > 0.0 && x as f64 <= hi;
            if !positive_to(v.thickness_m, b.vehicle_thickness_m) {
                return range(
                    "thickness_m",
                    v.thickness_m,
                    b.vehicle_thickness_m,
                    "metres",
                );
            }
            if !positive_to(v.length_m, b.vehicle_length_m) {
                return range("length_m", v.length_m, b.vehicle_length_m, "metres");
            }
            if !positive_to(v.max_speed_kmh, b.vehicle_speed_kmh) {
                return range(
                    "max_speed_kmh",
                    v.max_speed_kmh,
                    b.vehicle_speed_kmh,
                    "km/h",
                );
            }
            if v.max_speed_kmh < max_jam_kmh - 1e-3 {
                return at(
                    "max_speed_kmh",
                    &format!(
                        "= {} is below the highest road jam speed {max_jam_kmh} km/h; \
                         a vehicle must be able to drive at jam speed",
                        v.max_speed_kmh
                    ),
                );
            }
            share_sum += v.share;
        }
        if share_sum <= 0.0 {
            return err("[[vehicle]]: the shares must not all be 0".into());
        }
        let f = &self.inflow;
        if !(f.initial_mean.is_finite() && f.initial_mean >= 0.0) {
            return err(format!(
                "inflow.initial_mean = {}: expected a number >= 0",
                compact(f.initial_mean)
            ));
        }
        if !(0.0..=3.0).contains(&f.sigma) {
            return err(format!(
                "inflow.sigma = {}: expected a number in [0, 3]",
                compact(f.sigma)
            ));
        }
        if !(f.period_s >= self.dt_s && f.period_s <= b.inflow_period_s_max) {
            return err(format!(
                "inflow.period_s = {}: expected a number >= dt_s ({}) and at most {}",
                compact(f.period_s),
                compact(self.dt_s),
                b.inflow_period_s_max
            ));
        }
        if f.max_count > b.inflow_max_count {
            return err(format!(
                "inflow.max_count = {}: expected at most {} vehicles per open node and draw",
                f.max_count, b.inflow_max_count
            ));
        }
        Ok(())
    }

    /// Checks the parts that depend on the network (open node ids). [`crate::Simulation::new`]
    /// panics on what this refuses, so call it on user input first.
    pub fn check_network(&self, net: &RoadNetwork) -> Result<(), ConfigError> {
        if let Some(list) = &self.open_nodes {
            if let Some(&bad) = list.iter().find(|&&u| u as usize >= net.n_nodes()) {
                return Err(ConfigError::new(
                    Path::new(""),
                    format!(
                        "open_nodes: node {bad} does not exist (the network has nodes 0..={})",
                        net.n_nodes().saturating_sub(1)
                    ),
                ));
            }
        }
        // An OpenStreetMap import appends categories for the speeds it needs after the
        // config's own (docs/NETWORKS.md): the config's must be the network's first ones.
        if !net
            .categories()
            .categories
            .starts_with(&self.categories.categories)
        {
            return Err(ConfigError::new(
                Path::new(""),
                "the network was loaded with other road categories than this config holds",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<ModelConfig, ConfigError> {
        ModelConfig::from_toml_str(s, Path::new("m.toml"))
    }

    #[test]
    fn empty_config_is_the_default() {
        assert_eq!(parse("").unwrap(), ModelConfig::default());
        ModelConfig::default().validate().unwrap();
    }

    #[test]
    fn every_key_parses() {
        let c = parse(
            r#"
            alpha = 0.2
            beta = 0.5
            dt_s = 0.5
            speed_law = "paper"
            turn_transform = "uniform"
            jam_weight = 0.1
            exit_weight = 2.0
            open_nodes = [1, 2]
            [inflow]
            sigma = 0.5
            [[vehicle]]
            name = "bike"
            share = 1.0
            thickness_m = 0.8
            length_m = 2.0
            max_speed_kmh = 30.0
            [[category]]
            name = "slow"
            free_flow_kmh = 30.0
            jam_kmh = 5.0
            "#,
        )
        .unwrap();
        assert_eq!(c.speed_law, SpeedLaw::Paper);
        assert_eq!(c.turn_transform, TurnTransform::Uniform);
        assert_eq!(c.open_nodes, Some(vec![1, 2]));
        assert_eq!(c.inflow.sigma, 0.5);
        assert_eq!(c.inflow.max_count, InflowConfig::default().max_count);
        assert_eq!(c.vehicles[0].name, "bike");
        assert_eq!(c.categories().categories.len(), 1);
    }

    #[test]
    fn bad_configs_name_the_field() {
        let cases = [
            ("alpha = 0.5\nbeta = 0.5", "expected alpha < beta"),
            ("alpha = 0.6\nbeta = 0.5", "expected alpha < beta"),
            ("alfa = 0.1", "unknown field `alfa`"),
            ("[inflow]\nsgima = 1.0", "unknown field `sgima`"),
            ("[inflow]\nsigma = 4.0", "inflow.sigma"),
            ("dt_s = 0.0", "dt_s"),
            ("speed_law = \"fast\"", "unknown variant `fast`"),
            (
                "[[vehicle]]\nname='x'\nshare=1\nthickness_m=1.8\nlength_m=5\nmax_speed_kmh=-10",
                "max_speed_kmh must be a positive",
            ),
            (
                "[[vehicle]]\nname='x'\nshare=1\nthickness_m=1.8\nlength_m=5\nmax_speed_kmh=5",
                "below the highest road jam speed",
            ),
            (
                "[[category]]\nname='a'\nfree_flow_kmh=-50\njam_kmh=5",
                "free_flow_kmh must be a positive",
            ),
            (
                "[[category]]\nname='a'\nfree_flow_kmh=50\njam_kmh=-5",
                "jam_kmh must be a positive",
            ),
        ];
        for (text, want) in cases {
            let e = parse(text).unwrap_err().to_string();
            assert!(e.starts_with("m.toml: "), "{e}");
            assert!(e.contains(want), "{text:?}: {e}");
        }
    }

    #[test]
    fn syntax_errors_give_the_line() {
        let e = parse("alpha = 0.1\nbeta = = 3").unwrap_err().to_string();
        assert!(e.contains("line 2"), "{e}");
    }
}
