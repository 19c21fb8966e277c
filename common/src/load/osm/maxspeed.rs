//! The `maxspeed` tag of an OpenStreetMap way, as the free-flow speed of its arcs.
//!
//! What is understood (docs/NETWORKS.md, "OpenStreetMap"):
//! - a number, km/h by default, or followed by a unit: `50`, `50 km/h`, `50kmh`, `50 kph`,
//!   `30 mph`, `10 knots`;
//! - several values separated by `;` (`50;30`): the lowest;
//! - `walk` (7 km/h);
//! - an implicit legal limit `CC:zone` (`DE:urban`, `FR:rural`, `GB:nsl_single`, ...), from the
//!   table [`ZONES`] or the config's `[osm.zone_kmh]`; an unknown country falls back on the
//!   zone alone (`urban` 50, `rural` 90, `living_street` 10), and `CC:zone30` / `CC:zone:30`
//!   read as 30;
//! - `none`, `signals`, `variable`, `unposted` and an empty value: no posted limit, so the
//!   highway class's default speed applies.
//!
//! Anything else, and any speed outside the categories' range (`FREE_FLOW_KMH`, 1 to 500
//! km/h), is "not understood": the class default applies and the importer counts it.

use std::collections::BTreeMap;

use crate::category::FREE_FLOW_KMH;

/// Kilometres per hour in one mile per hour.
pub const KMH_PER_MPH: f64 = 1.609_344;
/// Kilometres per hour in one knot.
pub const KMH_PER_KNOT: f64 = 1.852;
/// The speed `walk` means (km/h): walking pace, as living streets in Germany and Austria post.
pub const WALK_KMH: f64 = 7.0;

/// Common implicit legal limits (km/h), `CC:zone` as OpenStreetMap tags them. The config's
/// `[osm.zone_kmh]` adds to and overrides this table.
pub const ZONES: &[(&str, f64)] = &[
    ("AT:urban", 50.0),
    ("AT:rural", 100.0),
    ("AT:motorway", 130.0),
    ("BE:urban", 50.0),
    ("BE:rural", 70.0),
    ("BE-VLG:rural", 70.0),
    ("BE-WAL:rural", 90.0),
    ("BE:motorway", 120.0),
    ("CH:urban", 50.0),
    ("CH:rural", 80.0),
    ("CH:trunk", 100.0),
    ("CH:motorway", 120.0),
    ("DE:urban", 50.0),
    ("DE:rural", 100.0),
    ("DE:living_street", 7.0),
    ("DE:bicycle_road", 30.0),
    ("DE:motorway", 130.0),
    ("DK:urban", 50.0),
    ("DK:rural", 80.0),
    ("DK:motorway", 130.0),
    ("ES:urban", 50.0),
    ("ES:rural", 90.0),
    ("ES:motorway", 120.0),
    ("FI:urban", 50.0),
    ("FI:rural", 80.0),
    ("FI:motorway", 120.0),
    ("FR:urban", 50.0),
    ("FR:rural", 80.0),
    ("FR:motorway", 130.0),
    ("GB:nsl_single", 60.0 * KMH_PER_MPH),
    ("GB:nsl_dual", 70.0 * KMH_PER_MPH),
    ("GB:motorway", 70.0 * KMH_PER_MPH),
    ("IT:urban", 50.0),
    ("IT:rural", 90.0),
    ("IT:motorway", 130.0),
    ("NL:urban", 50.0),
    ("NL:rural", 80.0),
    ("NL:motorway", 100.0),
    ("PL:urban", 50.0),
    ("PL:rural", 90.0),
    ("PL:motorway", 140.0),
    ("RU:urban", 60.0),
    ("RU:rural", 90.0),
    ("RU:motorway", 110.0),
    ("SE:urban", 50.0),
    ("SE:rural", 70.0),
    ("US:urban", 25.0 * KMH_PER_MPH),
];

/// The zone part alone, for a country [`ZONES`] and the config do not list.
const GENERIC_ZONES: &[(&str, f64)] = &[
    ("urban", 50.0),
    ("rural", 90.0),
    ("living_street", 10.0),
    ("bicycle_road", 30.0),
];

/// What a `maxspeed` value says.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MaxSpeed {
    /// A posted or implicit limit (km/h, within the categories' range).
    Kmh(f64),
    /// No posted limit (`none`, `signals`, ...): the class default applies.
    Unposted,
    /// A value this importer does not understand: the class default applies, and it is counted.
    NotUnderstood,
}

/// Parses one `maxspeed` value; `zones` is the config's `[osm.zone_kmh]` (looked up first).
pub fn parse(value: &str, zones: &BTreeMap<String, f64>) -> MaxSpeed {
    let v = value.trim();
    if v.is_empty() {
        return MaxSpeed::Unposted;
    }
    if v.contains(';') {
        // Several values (per lane, or a list): the lowest understood one.
        let mut lowest: Option<f64> = None;
        for part in v.split(';') {
            match parse(part, zones) {
                MaxSpeed::Kmh(k) => lowest = Some(lowest.map_or(k, |l: f64| l.min(k))),
                MaxSpeed::Unposted => {}
                MaxSpeed::NotUnderstood => return MaxSpeed::NotUnderstood,
            }
        }
        return lowest.map_or(MaxSpeed::Unposted, MaxSpeed::Kmh);
    }
    let lower = v.to_ascii_lowercase();
    match lower.as_str() {
        "none" | "signals" | "variable" | "unposted" | "no" => return MaxSpeed::Unposted,
        "walk" => return MaxSpeed::Kmh(WALK_KMH),
        _ => {}
    }
    if let Some(k) = zones.get(v) {
        return in_range(*k);
    }
    if let Some(&(_, k)) = ZONES.iter().find(|(z, _)| *z == v) {
        return in_range(k);
    }
    if let Some((_, zone)) = v.split_once(':') {
        return zone_speed(zone);
    }
    number_with_unit(&lower)
}

/// `zone` of `CC:zone` for a country without an entry: the generic zones, `zone30`, `zone:30`.
fn zone_speed(zone: &str) -> MaxSpeed {
    let z = zone.to_ascii_lowercase();
    if let Some(&(_, k)) = GENERIC_ZONES.iter().find(|(g, _)| *g == z) {
        return MaxSpeed::Kmh(k);
    }
    if z == "motorway" || z == "trunk" {
        return MaxSpeed::Unposted;
    }
    let digits = z.trim_start_matches("zone").trim_start_matches(':');
    if digits.len() < z.len() && !digits.is_empty() && digits.bytes().all(|b| b.is_ascii_digit()) {
        return digits
            .parse::<f64>()
            .map_or(MaxSpeed::NotUnderstood, in_range);
    }
    MaxSpeed::NotUnderstood
}

/// `50`, `50 km/h`, `30 mph`, `10 knots` (lower case).
fn number_with_unit(v: &str) -> MaxSpeed {
    let end = v
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(v.len());
    let (num, unit) = v.split_at(end);
    let Ok(n) = num.parse::<f64>() else {
        return MaxSpeed::NotUnderstood;
    };
    let factor = match unit.trim() {
        "" | "km/h" | "kmh" | "kph" | "kmph" => 1.0,
        "mph" => KMH_PER_MPH,
        "knots" | "kn" => KMH_PER_KNOT,
        _ => return MaxSpeed::NotUnderstood,
    };
    in_range(n * factor)
}

fn in_range(kmh: f64) -> MaxSpeed {
    if kmh.is_finite() && (FREE_FLOW_KMH.0 as f64..=FREE_FLOW_KMH.1 as f64).contains(&kmh) {
        MaxSpeed::Kmh(kmh)
    } else {
        MaxSpeed::NotUnderstood
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(v: &str) -> MaxSpeed {
        parse(v, &BTreeMap::new())
    }

    #[test]
    fn numbers_and_units() {
        assert_eq!(p("50"), MaxSpeed::Kmh(50.0));
        assert_eq!(p(" 50 km/h"), MaxSpeed::Kmh(50.0));
        assert_eq!(p("50kmh"), MaxSpeed::Kmh(50.0));
        assert_eq!(p("7.5"), MaxSpeed::Kmh(7.5));
        assert_eq!(p("30 mph"), MaxSpeed::Kmh(30.0 * KMH_PER_MPH));
        assert_eq!(p("30mph"), MaxSpeed::Kmh(30.0 * KMH_PER_MPH));
        assert_eq!(p("10 knots"), MaxSpeed::Kmh(10.0 * KMH_PER_KNOT));
        assert_eq!(p("50;30"), MaxSpeed::Kmh(30.0));
        assert_eq!(p("walk"), MaxSpeed::Kmh(WALK_KMH));
    }

    #[test]
    fn implicit_limits() {
        assert_eq!(p("DE:urban"), MaxSpeed::Kmh(50.0));
        assert_eq!(p("DE:rural"), MaxSpeed::Kmh(100.0));
        assert_eq!(p("FR:rural"), MaxSpeed::Kmh(80.0));
        assert_eq!(p("GB:nsl_single"), MaxSpeed::Kmh(60.0 * KMH_PER_MPH));
        assert_eq!(p("AD:urban"), MaxSpeed::Kmh(50.0));
        assert_eq!(p("XX:rural"), MaxSpeed::Kmh(90.0));
        assert_eq!(p("DE:zone30"), MaxSpeed::Kmh(30.0));
        assert_eq!(p("DE:zone:20"), MaxSpeed::Kmh(20.0));
        assert_eq!(p("XX:motorway"), MaxSpeed::Unposted);
        let mut zones = BTreeMap::new();
        zones.insert("DE:rural".to_string(), 90.0);
        assert_eq!(parse("DE:rural", &zones), MaxSpeed::Kmh(90.0));
    }

    #[test]
    fn unposted_and_not_understood() {
        for v in ["none", "signals", "variable", "", "  "] {
            assert_eq!(p(v), MaxSpeed::Unposted, "{v}");
        }
        for v in [
            "0",
            "-30",
            "NaN",
            "inf",
            "1e300",
            "501",
            "fast",
            "50 furlongs",
            "5.5.5",
            "DE:bogus",
            "50;fast",
        ] {
            assert_eq!(p(v), MaxSpeed::NotUnderstood, "{v}");
        }
    }
}
