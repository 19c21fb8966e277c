//! The car rules of the OpenStreetMap import: which ways are roads a car may drive, in which
//! direction, at what free-flow speed, in which road category of the traffic model. The
//! defaults and the config's `[osm]` table are documented in docs/CONFIG.md ("OpenStreetMap
//! import") and docs/NETWORKS.md ("OpenStreetMap").

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use super::maxspeed::{self, MaxSpeed};
use crate::category::{CategoryTable, ARTERIAL, FREE_FLOW_KMH, HIGHWAY, LOCAL};
use crate::LoadError;

/// Which road category a highway class maps to.
#[derive(Debug, Clone, PartialEq)]
pub enum CategoryRef {
    /// An index into the category table, clamped to its last category (the defaults: highway
    /// 0, arterial 1, local 2, as length classification uses them).
    Index(u8),
    /// The category with this name (from the config; checked when the config is read).
    Name(String),
}

/// What one highway class becomes.
#[derive(Debug, Clone, PartialEq)]
pub struct ClassRule {
    /// The traffic model's road category of the class.
    pub category: CategoryRef,
    /// Free-flow speed (km/h) of a way of this class without a usable `maxspeed`.
    pub default_kmh: f64,
}

/// The import rules: the routable highway classes, and the implicit-limit table additions.
#[derive(Debug, Clone, PartialEq)]
pub struct OsmRules {
    /// Routable `highway` values and what they become (ordered, so the rules hash is stable).
    pub classes: BTreeMap<String, ClassRule>,
    /// `CC:zone` -> km/h, looked up before [`maxspeed::ZONES`].
    pub zone_kmh: BTreeMap<String, f64>,
}

/// The default classes: the roads of every car router (motorway to service and their links),
/// with the category and the speed (km/h) a way without `maxspeed` gets.
pub const DEFAULT_CLASSES: &[(&str, u8, f64)] = &[
    ("motorway", HIGHWAY, 120.0),
    ("motorway_link", HIGHWAY, 60.0),
    ("trunk", HIGHWAY, 90.0),
    ("trunk_link", HIGHWAY, 50.0),
    ("primary", ARTERIAL, 70.0),
    ("primary_link", ARTERIAL, 40.0),
    ("secondary", ARTERIAL, 60.0),
    ("secondary_link", ARTERIAL, 40.0),
    ("tertiary", LOCAL, 50.0),
    ("tertiary_link", LOCAL, 30.0),
    ("unclassified", LOCAL, 40.0),
    ("residential", LOCAL, 30.0),
    ("living_street", LOCAL, 10.0),
    ("service", LOCAL, 20.0),
    ("road", LOCAL, 30.0),
];

/// `access`-like values that keep a car out.
pub const DENIED: &[&str] = &["no", "private", "agricultural", "forestry", "emergency"];

/// The access keys, most specific first: the first one a way has decides.
pub const ACCESS_KEYS: &[&str] = &["motorcar", "motor_vehicle", "vehicle", "access"];

impl Default for OsmRules {
    fn default() -> Self {
        OsmRules {
            classes: DEFAULT_CLASSES
                .iter()
                .map(|&(name, cat, kmh)| {
                    (
                        name.to_string(),
                        ClassRule {
                            category: CategoryRef::Index(cat),
                            default_kmh: kmh,
                        },
                    )
                })
                .collect(),
            zone_kmh: BTreeMap::new(),
        }
    }
}

/// One `[osm.highway.CLASS]` table of a config.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub struct ClassToml {
    /// Name of a `[[category]]` (default: the class's default category).
    pub category: Option<String>,
    /// Speed without `maxspeed` (km/h).
    pub kmh: Option<f64>,
}

/// The `[osm]` table of a config (docs/CONFIG.md, "OpenStreetMap import").
#[derive(Deserialize, Debug, Clone, Default)]
#[serde(deny_unknown_fields)]
pub struct OsmToml {
    /// Highway classes to leave out (e.g. `["service"]`).
    #[serde(default)]
    pub exclude: Vec<String>,
    /// Classes to change or add.
    #[serde(default)]
    pub highway: BTreeMap<String, ClassToml>,
    /// Implicit limits to add or override (`"DE:rural" = 100`).
    #[serde(default)]
    pub zone_kmh: BTreeMap<String, f64>,
}

impl OsmRules {
    /// The defaults with the config's `[osm]` table applied; names of categories are checked
    /// against `categories`, every speed against the categories' range. Errors name `origin`
    /// and the field.
    pub fn from_toml(
        t: OsmToml,
        categories: &CategoryTable,
        origin: &Path,
    ) -> Result<Self, LoadError> {
        let mut rules = OsmRules::default();
        let speed_ok =
            |k: f64| k.is_finite() && k >= FREE_FLOW_KMH.0 as f64 && k <= FREE_FLOW_KMH.1 as f64;
        let range = format!("km/h in [{}, {}]", FREE_FLOW_KMH.0, FREE_FLOW_KMH.1);
        for name in &t.exclude {
            if rules.classes.remove(name).is_none() && !t.highway.contains_key(name) {
                return Err(LoadError::file(
                    origin,
                    format!("[osm] exclude: '{name}' is not a routable highway class (expected one of {})", rules.class_list()),
                ));
            }
        }
        for (class, c) in t.highway {
            if t.exclude.contains(&class) {
                return Err(LoadError::file(
                    origin,
                    format!("[osm.highway.{class}]: the class is also in [osm] exclude"),
                ));
            }
            let mut rule = rules.classes.get(&class).cloned().unwrap_or(ClassRule {
                category: CategoryRef::Index(LOCAL),
                default_kmh: 30.0,
            });
            if let Some(name) = c.category {
                if !categories.categories.iter().any(|k| k.name == name) {
                    let names: Vec<&str> = categories
                        .categories
                        .iter()
                        .map(|k| k.name.as_str())
                        .collect();
                    return Err(LoadError::file(
                        origin,
                        format!("[osm.highway.{class}] category: expected one of the [[category]] names {names:?}, found '{name}'"),
                    ));
                }
                rule.category = CategoryRef::Name(name);
            }
            if let Some(k) = c.kmh {
                if !speed_ok(k) {
                    return Err(LoadError::file(
                        origin,
                        format!(
                            "[osm.highway.{class}] kmh: expected {range}, found {}",
                            crate::bounded::compact(k)
                        ),
                    ));
                }
                rule.default_kmh = k;
            }
            rules.classes.insert(class, rule);
        }
        for (zone, k) in t.zone_kmh {
            if !speed_ok(k) {
                return Err(LoadError::file(
                    origin,
                    format!(
                        "[osm.zone_kmh] \"{zone}\": expected {range}, found {}",
                        crate::bounded::compact(k)
                    ),
                ));
            }
            rules.zone_kmh.insert(zone, k);
        }
        Ok(rules)
    }

    fn class_list(&self) -> String {
        self.classes.keys().cloned().collect::<Vec<_>>().join(", ")
    }

    /// The category index of `rule` in `categories`.
    pub fn category_index(rule: &ClassRule, categories: &CategoryTable) -> u8 {
        let last = (categories.categories.len() - 1) as u8;
        match &rule.category {
            CategoryRef::Index(i) => (*i).min(last),
            CategoryRef::Name(n) => categories
                .categories
                .iter()
                .position(|c| &c.name == n)
                .map_or(last, |i| i as u8),
        }
    }
}

/// Which way a car may drive along a way's node list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Both ways.
    Both,
    /// In the order of the way's nodes only.
    Forward,
    /// Against it only (`oneway=-1`).
    Backward,
}

/// Why a way with a routable highway class is still not part of the car network.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Excluded {
    /// `access`, `vehicle`, `motor_vehicle` or `motorcar` is one of [`DENIED`].
    Access,
    /// `oneway=reversible` / `alternating`: the direction changes with the time of day.
    Reversible,
    /// `area=yes`: a square, not a road.
    Area,
}

/// What the rules make of a way with a routable class.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarWay<'a> {
    /// Directions a car may drive.
    pub direction: Direction,
    /// Free-flow speed along the node order (km/h).
    pub forward_kmh: f64,
    /// Free-flow speed against it (km/h).
    pub backward_kmh: f64,
    /// A `maxspeed` value (of any of the keys read) that was present but not understood.
    pub maxspeed_not_understood: Option<&'a str>,
}

/// The way's car rules from its tags (`tag(key)` looks one up); `rule` is its class's.
pub fn car_way<'a>(
    tag: &dyn Fn(&str) -> Option<&'a str>,
    rule: &ClassRule,
    zones: &BTreeMap<String, f64>,
) -> Result<CarWay<'a>, Excluded> {
    if let Some(v) = ACCESS_KEYS.iter().find_map(|k| tag(k)) {
        if DENIED.contains(&v.trim()) {
            return Err(Excluded::Access);
        }
    }
    if tag("area") == Some("yes") {
        return Err(Excluded::Area);
    }
    let implied = tag("highway") == Some("motorway")
        || matches!(tag("junction"), Some("roundabout") | Some("circular"));
    let direction = match tag("oneway").map(str::trim) {
        Some("yes") | Some("true") | Some("1") => Direction::Forward,
        Some("-1") | Some("reverse") => Direction::Backward,
        Some("no") | Some("false") | Some("0") => Direction::Both,
        Some("reversible") | Some("alternating") => return Err(Excluded::Reversible),
        _ if implied => Direction::Forward,
        _ => Direction::Both,
    };
    let mut not_understood = None;
    let mut speed = |key: &str| -> Option<f64> {
        let value = tag(key)?;
        match maxspeed::parse(value, zones) {
            MaxSpeed::Kmh(k) => Some(k),
            MaxSpeed::Unposted => None,
            MaxSpeed::NotUnderstood => {
                not_understood = not_understood.or(Some(value));
                None
            }
        }
    };
    let both = speed("maxspeed")
        .or_else(|| speed("maxspeed:type"))
        .or_else(|| speed("source:maxspeed"))
        .or_else(|| speed("zone:maxspeed"));
    let forward = speed("maxspeed:forward")
        .or(both)
        .unwrap_or(rule.default_kmh);
    let backward = speed("maxspeed:backward")
        .or(both)
        .unwrap_or(rule.default_kmh);
    Ok(CarWay {
        direction,
        forward_kmh: forward,
        backward_kmh: backward,
        maxspeed_not_understood: not_understood,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn way(tags: &[(&'static str, &'static str)]) -> Result<CarWay<'static>, Excluded> {
        let rules = OsmRules::default();
        let class = tags.iter().find(|t| t.0 == "highway").unwrap().1;
        let tag = |k: &str| tags.iter().find(|t| t.0 == k).map(|t| t.1);
        car_way(&tag, &rules.classes[class], &rules.zone_kmh)
    }

    #[test]
    fn oneway_explicit_and_implied() {
        let d = |t: &[(&'static str, &'static str)]| way(t).unwrap().direction;
        assert_eq!(d(&[("highway", "residential")]), Direction::Both);
        assert_eq!(
            d(&[("highway", "residential"), ("oneway", "yes")]),
            Direction::Forward
        );
        assert_eq!(
            d(&[("highway", "residential"), ("oneway", "-1")]),
            Direction::Backward
        );
        assert_eq!(d(&[("highway", "motorway")]), Direction::Forward);
        assert_eq!(
            d(&[("highway", "motorway"), ("oneway", "no")]),
            Direction::Both
        );
        assert_eq!(
            d(&[("highway", "primary"), ("junction", "roundabout")]),
            Direction::Forward
        );
        assert_eq!(d(&[("highway", "motorway_link")]), Direction::Both);
        assert_eq!(
            way(&[("highway", "primary"), ("oneway", "reversible")]),
            Err(Excluded::Reversible)
        );
    }

    #[test]
    fn access_most_specific_key_decides() {
        assert_eq!(
            way(&[("highway", "service"), ("access", "private")]),
            Err(Excluded::Access)
        );
        assert_eq!(
            way(&[("highway", "service"), ("motor_vehicle", "no")]),
            Err(Excluded::Access)
        );
        assert!(way(&[
            ("highway", "service"),
            ("access", "no"),
            ("motor_vehicle", "yes")
        ])
        .is_ok());
        assert!(way(&[("highway", "service"), ("access", "destination")]).is_ok());
        assert_eq!(
            way(&[("highway", "service"), ("area", "yes")]),
            Err(Excluded::Area)
        );
    }

    #[test]
    fn speeds_from_maxspeed_direction_and_default() {
        let w = way(&[("highway", "residential")]).unwrap();
        assert_eq!((w.forward_kmh, w.backward_kmh), (30.0, 30.0));
        let w = way(&[("highway", "primary"), ("maxspeed", "50")]).unwrap();
        assert_eq!((w.forward_kmh, w.backward_kmh), (50.0, 50.0));
        let w = way(&[
            ("highway", "primary"),
            ("maxspeed", "50"),
            ("maxspeed:backward", "30"),
        ])
        .unwrap();
        assert_eq!((w.forward_kmh, w.backward_kmh), (50.0, 30.0));
        let w = way(&[("highway", "primary"), ("source:maxspeed", "DE:rural")]).unwrap();
        assert_eq!(w.forward_kmh, 100.0);
        let w = way(&[("highway", "primary"), ("maxspeed", "fast")]).unwrap();
        assert_eq!(w.forward_kmh, 70.0);
        assert_eq!(w.maxspeed_not_understood, Some("fast"));
    }

    #[test]
    fn config_changes_classes_and_refuses_bad_values() {
        let cats = CategoryTable::default();
        let o = Path::new("c.toml");
        let t: OsmToml = toml::from_str(
            "exclude = [\"service\"]\n[highway.track]\ncategory = \"local\"\nkmh = 15\n\
             [highway.primary]\nkmh = 80\n[zone_kmh]\n\"DE:rural\" = 90\n",
        )
        .unwrap();
        let r = OsmRules::from_toml(t, &cats, o).unwrap();
        assert!(!r.classes.contains_key("service"));
        assert_eq!(r.classes["track"].default_kmh, 15.0);
        assert_eq!(r.classes["primary"].default_kmh, 80.0);
        assert_eq!(r.classes["primary"].category, CategoryRef::Index(ARTERIAL));
        assert_eq!(r.zone_kmh["DE:rural"], 90.0);
        for (text, says) in [
            (
                "[highway.track]\nkmh = 1e300\n",
                "kmh: expected km/h in [1, 500], found 1e300",
            ),
            ("[highway.track]\nkmh = nan\n", "found NaN"),
            ("[highway.track]\ncategory = \"x\"\n", "found 'x'"),
            ("exclude = [\"footway\"]\n", "'footway' is not a routable"),
            (
                "[zone_kmh]\n\"DE:urban\" = 0\n",
                "\"DE:urban\": expected km/h",
            ),
        ] {
            let t: OsmToml = toml::from_str(text).unwrap();
            let e = OsmRules::from_toml(t, &cats, o).unwrap_err().to_string();
            assert!(e.starts_with("c.toml: ") && e.contains(says), "{text}: {e}");
        }
    }
}
