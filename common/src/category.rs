//! Road categories: free-flow speed, jam speed and thickness (lanes x lane width) of an arc.
//!
//! Input files of the paper's kind (SSTD, DIMACS) carry no road class, so a category is chosen
//! from the arc's length: long arcs are highways, medium ones arterials, the rest local streets.
//! The table and the thresholds have defaults and can be overridden from TOML:
//!
//! ```toml
//! [classify]
//! highway_min_length_m = 2000.0
//! arterial_min_length_m = 500.0
//!
//! [[category]]
//! name = "highway"
//! free_flow_kmh = 100.0
//! jam_kmh = 10.0
//! lanes = 2
//! lane_width_m = 3.5
//! ```

use serde::Deserialize;
use std::path::Path;

use crate::bounded::compact;
use crate::load::osm::rules::OsmToml;
use crate::load::osm::OsmRules;
use crate::LoadError;

/// One road category. Speeds are stored in metres per second.
#[derive(Debug, Clone, PartialEq)]
pub struct Category {
    /// Name in configs and reports (`highway`, `arterial`, `local` by default).
    pub name: String,
    /// Speed on an empty road (m/s).
    pub free_flow_mps: f32,
    /// Speed in a jam (m/s); strictly positive so every travel time stays finite.
    pub jam_mps: f32,
    /// Lanes per direction.
    pub lanes: u32,
    /// Width of one lane (m).
    pub lane_width_m: f32,
}

impl Category {
    /// Thickness as the paper uses it: lanes x lane width (m).
    pub fn thickness_m(&self) -> f32 {
        self.lanes as f32 * self.lane_width_m
    }
}

/// Accepted free-flow speeds (km/h), inclusive: walking pace to well above any motorway.
pub const FREE_FLOW_KMH: (f32, f32) = (1.0, 500.0);
/// Slowest accepted jam speed (km/h); the fastest is the category's free-flow speed.
pub const JAM_KMH_MIN: f32 = 0.1;
/// Accepted lane counts.
pub const LANES: std::ops::RangeInclusive<u32> = 1..=16;
/// Accepted lane widths (m), inclusive.
pub const LANE_WIDTH_M: (f32, f32) = (0.5, 10.0);

/// Index of the default categories in [`CategoryTable::default`].
pub const HIGHWAY: u8 = 0;
/// Index of the default arterial category (arcs of at least `arterial_min_length_m`).
pub const ARTERIAL: u8 = 1;
/// Index of the default local-street category (every shorter arc).
pub const LOCAL: u8 = 2;

/// The categories of a network and the length thresholds that classify unlabelled arcs.
#[derive(Debug, Clone, PartialEq)]
pub struct CategoryTable {
    /// The categories; an arc's category is an index into this list.
    pub categories: Vec<Category>,
    /// Arcs at least this long (m) become category 0 when the input has no class.
    pub highway_min_length_m: f32,
    /// Arcs at least this long (m) become category 1 when the input has no class.
    pub arterial_min_length_m: f32,
    /// How an OpenStreetMap import maps highway classes to these categories and speeds (the
    /// config's `[osm]` table; docs/CONFIG.md, "OpenStreetMap import").
    pub osm: OsmRules,
}

impl Default for CategoryTable {
    fn default() -> Self {
        let cat = |name: &str, vf_kmh: f32, vj_kmh: f32, lanes: u32| Category {
            name: name.to_string(),
            free_flow_mps: vf_kmh / 3.6,
            jam_mps: vj_kmh / 3.6,
            lanes,
            lane_width_m: 3.5,
        };
        CategoryTable {
            categories: vec![
                cat("highway", 100.0, 10.0, 2),
                cat("arterial", 60.0, 7.0, 2),
                cat("local", 40.0, 5.0, 1),
            ],
            highway_min_length_m: 2000.0,
            arterial_min_length_m: 500.0,
            osm: OsmRules::default(),
        }
    }
}

/// One `[[category]]` entry of a TOML config.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct CategoryToml {
    /// Name of the category.
    pub name: String,
    /// Speed on an empty road (km/h).
    pub free_flow_kmh: f32,
    /// Speed in a jam (km/h); positive.
    pub jam_kmh: f32,
    /// Lanes per direction (default 1).
    #[serde(default = "one")]
    pub lanes: u32,
    /// Width of one lane (m, default 3.5).
    #[serde(default = "lane_width")]
    pub lane_width_m: f32,
}

fn one() -> u32 {
    1
}
fn lane_width() -> f32 {
    3.5
}

/// The `[classify]` table of a TOML config.
#[derive(Deserialize, Default, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct ClassifyToml {
    /// Arcs at least this long (m) are highways (default 2,000).
    pub highway_min_length_m: Option<f32>,
    /// Arcs at least this long (m) are arterials (default 500).
    pub arterial_min_length_m: Option<f32>,
}

/// A TOML config that holds only road settings. A component with more settings (the predictor)
/// embeds the two fields in its own `deny_unknown_fields` struct and calls
/// [`CategoryTable::from_parts`].
#[derive(Deserialize, Default, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct RoadConfigToml {
    /// The `[classify]` table, if given.
    #[serde(default)]
    pub classify: Option<ClassifyToml>,
    /// The `[[category]]` tables, if given (they replace the defaults).
    #[serde(default)]
    pub category: Option<Vec<CategoryToml>>,
    /// The `[osm]` table, if given.
    #[serde(default)]
    pub osm: Option<OsmToml>,
}

impl CategoryTable {
    /// Category `c` of this table. Panics only on an index the table itself never hands out.
    pub fn get(&self, c: u8) -> &Category {
        &self.categories[c as usize]
    }

    /// The category an unlabelled arc of `length_m` metres gets.
    pub fn classify(&self, length_m: f32) -> u8 {
        let last = (self.categories.len() - 1) as u8;
        if length_m >= self.highway_min_length_m {
            HIGHWAY
        } else if length_m >= self.arterial_min_length_m {
            ARTERIAL.min(last)
        } else {
            LOCAL.min(last)
        }
    }

    /// Applies the road part of a parsed config on top of the defaults.
    pub fn from_parts(
        classify: Option<ClassifyToml>,
        category: Option<Vec<CategoryToml>>,
        origin: &Path,
    ) -> Result<Self, LoadError> {
        let mut table = CategoryTable::default();
        if let Some(list) = category {
            if list.is_empty() {
                return Err(LoadError::file(
                    origin,
                    "[[category]] is empty: give at least one category",
                ));
            }
            if list.len() > 255 {
                return Err(LoadError::file(
                    origin,
                    "at most 255 categories are supported",
                ));
            }
            let mut categories = Vec::with_capacity(list.len());
            for (i, c) in list.into_iter().enumerate() {
                let cat = Category {
                    name: c.name,
                    free_flow_mps: c.free_flow_kmh / 3.6,
                    jam_mps: c.jam_kmh / 3.6,
                    lanes: c.lanes,
                    lane_width_m: c.lane_width_m,
                };
                check_category(i, &cat, (c.free_flow_kmh, c.jam_kmh))
                    .map_err(|m| LoadError::file(origin, m))?;
                categories.push(cat);
            }
            table.categories = categories;
        }
        if let Some(cl) = classify {
            if let Some(v) = cl.highway_min_length_m {
                table.highway_min_length_m = v;
            }
            if let Some(v) = cl.arterial_min_length_m {
                table.arterial_min_length_m = v;
            }
        }
        table.validate(origin)?;
        Ok(table)
    }

    /// Parses a whole TOML document that holds only road settings (`[classify]`,
    /// `[[category]]`, `[osm]`).
    pub fn from_toml_str(text: &str, origin: &Path) -> Result<Self, LoadError> {
        let parsed: RoadConfigToml = toml::from_str(text)
            .map_err(|e| LoadError::file(origin, format!("invalid road config: {e}")))?;
        Self::from_parts(parsed.classify, parsed.category, origin)?.with_osm(parsed.osm, origin)
    }

    /// This table with the OpenStreetMap rules of a config's `[osm]` table (the defaults
    /// without one); category names in it must be names of this table's categories.
    pub fn with_osm(mut self, osm: Option<OsmToml>, origin: &Path) -> Result<Self, LoadError> {
        if let Some(t) = osm {
            self.osm = OsmRules::from_toml(t, &self, origin)?;
        }
        Ok(self)
    }

    /// The road tables (`[classify]`, `[[category]]`) of a config file that may hold other
    /// components' tables too, such as the predictor's model keys: the router reads the same file
    /// as the predictor, so both agree on free-flow speeds. Only the road tables are read and
    /// checked here; the other keys are the predictor's to check. Without road tables the result
    /// is the default table.
    pub fn from_config_file(path: &Path) -> Result<Self, LoadError> {
        let text = std::fs::read_to_string(path).map_err(|e| LoadError::io(path, &e))?;
        let mut table: toml::Table = text
            .parse()
            .map_err(|e| LoadError::file(path, format!("invalid TOML: {e}")))?;
        let classify = match table.remove("classify") {
            Some(v) => Some(
                v.try_into::<ClassifyToml>()
                    .map_err(|e| LoadError::file(path, format!("[classify]: {e}")))?,
            ),
            None => None,
        };
        let category = match table.remove("category") {
            Some(v) => Some(
                v.try_into::<Vec<CategoryToml>>()
                    .map_err(|e| LoadError::file(path, format!("[[category]]: {e}")))?,
            ),
            None => None,
        };
        let osm = match table.remove("osm") {
            Some(v) => Some(
                v.try_into::<OsmToml>()
                    .map_err(|e| LoadError::file(path, format!("[osm]: {e}")))?,
            ),
            None => None,
        };
        Self::from_parts(classify, category, path)?.with_osm(osm, path)
    }

    /// Checks every speed and threshold; the error names the category and the field.
    ///
    /// The ranges ([`FREE_FLOW_KMH`], [`JAM_KMH_MIN`], [`LANES`], [`LANE_WIDTH_M`]) keep every
    /// travel time derived from them finite: an arc of at most
    /// [`crate::load::MAX_LENGTH_M`] at the slowest jam speed takes 3.6e8 s, far inside `f32`.
    pub fn validate(&self, origin: &Path) -> Result<(), LoadError> {
        for (i, c) in self.categories.iter().enumerate() {
            check_category(i, c, (c.free_flow_mps * 3.6, c.jam_mps * 3.6))
                .map_err(|m| LoadError::file(origin, m))?;
        }
        let (h, a) = (self.highway_min_length_m, self.arterial_min_length_m);
        if !(h.is_finite() && a.is_finite() && a >= 0.0 && h >= a) {
            return Err(LoadError::file(
                origin,
                "[classify]: need 0 <= arterial_min_length_m <= highway_min_length_m",
            ));
        }
        Ok(())
    }
}

/// Checks one category against the documented ranges; `shown` = (free-flow, jam) speed in
/// km/h as the user wrote them, for the message. The comparisons are on m/s, as stored.
fn check_category(i: usize, c: &Category, shown: (f32, f32)) -> Result<(), String> {
    let at = |field: &str, what: String| format!("category {i} ({}): {field} {what}", c.name);
    if !(c.free_flow_mps.is_finite()
        && c.free_flow_mps >= FREE_FLOW_KMH.0 / 3.6
        && c.free_flow_mps <= FREE_FLOW_KMH.1 / 3.6)
    {
        return Err(at(
            "free_flow_kmh",
            format!(
                "must be a positive number: expected km/h in [{}, {}], found {}",
                FREE_FLOW_KMH.0,
                FREE_FLOW_KMH.1,
                compact(shown.0)
            ),
        ));
    }
    if !(c.jam_mps.is_finite() && c.jam_mps >= JAM_KMH_MIN / 3.6) {
        return Err(at(
            "jam_kmh",
            format!(
                "must be a positive number: expected km/h in [{JAM_KMH_MIN}, free_flow_kmh], \
                 found {}",
                compact(shown.1)
            ),
        ));
    }
    if c.jam_mps > c.free_flow_mps {
        return Err(at("jam_kmh", "must not exceed free_flow_kmh".into()));
    }
    if !LANES.contains(&c.lanes) {
        return Err(at(
            "lanes",
            format!(
                "must be at least 1: expected {}..={}, found {}",
                LANES.start(),
                LANES.end(),
                c.lanes
            ),
        ));
    }
    if !(c.lane_width_m.is_finite()
        && c.lane_width_m >= LANE_WIDTH_M.0
        && c.lane_width_m <= LANE_WIDTH_M.1)
    {
        return Err(at(
            "lane_width_m",
            format!(
                "must be a positive number: expected metres in [{}, {}], found {}",
                LANE_WIDTH_M.0,
                LANE_WIDTH_M.1,
                compact(c.lane_width_m)
            ),
        ));
    }
    Ok(())
}
