//! How a network is named on every command line: `builtin[:NAME]`, `sstd:PREFIX`, `dimacs:PREFIX`,
//! `osm:FILE.osm.pbf`.

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use crate::{load, CategoryTable, LoadError, RoadNetwork};

/// Which network a command means, parsed from `builtin[:NAME]`, `sstd:PREFIX`,
/// `dimacs:PREFIX` or `osm:FILE` (docs/NETWORKS.md), so every tool names networks the same way
/// and the service names derive from it.
#[derive(Debug, Clone, PartialEq)]
pub enum NetworkSpec {
    /// A synthetic network compiled into the binary (see [`load::builtin`]).
    Builtin(String),
    /// The SSTD 2005 pair `PREFIX.cnode` / `PREFIX.cedge`.
    Sstd(PathBuf),
    /// DIMACS 9th challenge `PREFIX.gr[.gz]` with optional `PREFIX.co[.gz]`.
    Dimacs(PathBuf),
    /// An OpenStreetMap PBF extract (the file itself, not a prefix), imported under the car
    /// rules and cached ([`load::osm`]).
    Osm(PathBuf),
}

impl NetworkSpec {
    /// Loads the network with the given category table. An OpenStreetMap import prints its
    /// one-line report (what was kept and dropped, the cache) on stderr.
    pub fn load(&self, categories: &CategoryTable) -> Result<RoadNetwork, LoadError> {
        match self {
            NetworkSpec::Builtin(name) => load::builtin::load(name, categories),
            NetworkSpec::Sstd(prefix) => load::sstd::load(prefix, categories),
            NetworkSpec::Dimacs(prefix) => load::dimacs::load(prefix, categories),
            NetworkSpec::Osm(file) => {
                let dir = load::osm::cache::default_dir();
                let (net, report) = load::osm::load_with(file, categories, &dir)?;
                eprintln!("{report}");
                Ok(net)
            }
        }
    }

    /// Whether `categories` suits this network before loading it: a built-in network needs
    /// [`load::builtin::CATEGORIES_USED`] categories, file networks any number. The error is
    /// about the config the table came from (`[[category]]: ...`): the caller prefixes that
    /// file's name, as for every other config error.
    pub fn check_categories(&self, categories: &CategoryTable) -> Result<(), String> {
        match self {
            NetworkSpec::Builtin(_) => load::builtin::check_categories(categories),
            NetworkSpec::Sstd(_) | NetworkSpec::Dimacs(_) | NetworkSpec::Osm(_) => Ok(()),
        }
    }

    /// The short name processes put into service names (`ipc::ServiceNames`): the built-in
    /// network's name, or the last path component of a file prefix (`sstd:/data/cal` -> `cal`),
    /// or an OSM file's name without `.osm.pbf` (`osm:x/monaco-latest.osm.pbf` ->
    /// `monaco-latest`). Predictor and router started with the same spec therefore meet on the
    /// same services.
    pub fn name(&self) -> String {
        match self {
            NetworkSpec::Builtin(n) => n.clone(),
            NetworkSpec::Osm(p) => load::osm::network_name(p),
            NetworkSpec::Sstd(p) | NetworkSpec::Dimacs(p) => p
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .filter(|f| !f.is_empty())
                .unwrap_or_else(|| p.display().to_string()),
        }
    }
}

impl FromStr for NetworkSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (kind, rest) = match s.split_once(':') {
            Some((k, r)) => (k, Some(r)),
            None => (s, None),
        };
        let need_path = |r: Option<&str>| match r {
            Some(p) if !p.is_empty() => Ok(PathBuf::from(p)),
            _ => Err(format!(
                "network spec '{s}': expected '{kind}:PREFIX' with a path prefix"
            )),
        };
        match kind {
            "builtin" => Ok(NetworkSpec::Builtin(
                rest.filter(|r| !r.is_empty())
                    .unwrap_or(load::builtin::DEFAULT)
                    .to_string(),
            )),
            "sstd" => need_path(rest).map(NetworkSpec::Sstd),
            "dimacs" => need_path(rest).map(NetworkSpec::Dimacs),
            "osm" => match rest {
                Some(p) if !p.is_empty() => Ok(NetworkSpec::Osm(PathBuf::from(p))),
                _ => Err(format!(
                    "network spec '{s}': expected 'osm:FILE' with the path of an .osm.pbf file"
                )),
            },
            _ => Err(format!(
                "network spec '{s}': expected builtin[:NAME], sstd:PREFIX, dimacs:PREFIX or \
                 osm:FILE.osm.pbf"
            )),
        }
    }
}

impl fmt::Display for NetworkSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            NetworkSpec::Builtin(n) => write!(f, "builtin:{n}"),
            NetworkSpec::Sstd(p) => write!(f, "sstd:{}", p.display()),
            NetworkSpec::Dimacs(p) => write!(f, "dimacs:{}", p.display()),
            NetworkSpec::Osm(p) => write!(f, "osm:{}", p.display()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_names() {
        let name = |s: &str| s.parse::<NetworkSpec>().unwrap().name();
        assert_eq!(name("builtin:small"), "small");
        assert_eq!(name("sstd:/data/tpq/cal"), "cal");
        assert_eq!(name("dimacs:../d/USA-road-d.NY"), "USA-road-d.NY");
        assert_eq!(name("osm:../d/osm/monaco-latest.osm.pbf"), "monaco-latest");
        assert_eq!(name("osm:city.pbf"), "city");
        assert_eq!(name("osm:.osm.pbf"), ".osm.pbf");
    }

    #[test]
    fn parses_every_form() {
        assert_eq!(
            "builtin".parse(),
            Ok(NetworkSpec::Builtin(load::builtin::DEFAULT.into()))
        );
        assert_eq!(
            "builtin:small".parse(),
            Ok(NetworkSpec::Builtin("small".into()))
        );
        assert_eq!(
            "sstd:../d/cal".parse(),
            Ok(NetworkSpec::Sstd("../d/cal".into()))
        );
        assert_eq!(
            "dimacs:x/USA-road-d.DE".parse(),
            Ok(NetworkSpec::Dimacs("x/USA-road-d.DE".into()))
        );
        assert!("sstd:"
            .parse::<NetworkSpec>()
            .unwrap_err()
            .contains("PREFIX"));
        assert_eq!(
            "osm:x/a.osm.pbf".parse(),
            Ok(NetworkSpec::Osm("x/a.osm.pbf".into()))
        );
        assert_eq!(
            "osm:x/a.osm.pbf"
                .parse::<NetworkSpec>()
                .unwrap()
                .to_string(),
            "osm:x/a.osm.pbf"
        );
        assert!("osm:"
            .parse::<NetworkSpec>()
            .unwrap_err()
            .contains("osm:FILE"));
        assert!("pbf:foo"
            .parse::<NetworkSpec>()
            .unwrap_err()
            .contains("osm:FILE.osm.pbf"));
    }
}
