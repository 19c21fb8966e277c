//! How a network is named on every command line: `builtin[:NAME]`, `sstd:PREFIX`, `dimacs:PREFIX`.

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use crate::{load, CategoryTable, LoadError, RoadNetwork};

/// Which network a command means, parsed from `builtin[:NAME]`, `sstd:PREFIX` or
/// `dimacs:PREFIX` (docs/NETWORKS.md), so every tool names networks the same way and the
/// service names derive from it.
#[derive(Debug, Clone, PartialEq)]
pub enum NetworkSpec {
    /// A synthetic network compiled into the binary (see [`load::builtin`]).
    Builtin(String),
    /// The SSTD 2005 pair `PREFIX.cnode` / `PREFIX.cedge`.
    Sstd(PathBuf),
    /// DIMACS 9th challenge `PREFIX.gr[.gz]` with optional `PREFIX.co[.gz]`.
    Dimacs(PathBuf),
}

impl NetworkSpec {
    /// Loads the network with the given category table.
    pub fn load(&self, categories: &CategoryTable) -> Result<RoadNetwork, LoadError> {
        match self {
            NetworkSpec::Builtin(name) => load::builtin::load(name, categories),
            NetworkSpec::Sstd(prefix) => load::sstd::load(prefix, categories),
            NetworkSpec::Dimacs(prefix) => load::dimacs::load(prefix, categories),
        }
    }

    /// Whether `categories` suits this network before loading it: a built-in network needs
    /// [`load::builtin::CATEGORIES_USED`] categories, file networks any number. The error is
    /// about the config the table came from (`[[category]]: ...`): the caller prefixes that
    /// file's name, as for every other config error.
    pub fn check_categories(&self, categories: &CategoryTable) -> Result<(), String> {
        match self {
            NetworkSpec::Builtin(_) => load::builtin::check_categories(categories),
            NetworkSpec::Sstd(_) | NetworkSpec::Dimacs(_) => Ok(()),
        }
    }

    /// The short name processes put into service names (`ipc::ServiceNames`): the built-in
    /// network's name, or the last path component of a file prefix (`sstd:/data/cal` -> `cal`).
    /// Predictor and router started with the same spec therefore meet on the same services.
    pub fn name(&self) -> String {
        match self {
            NetworkSpec::Builtin(n) => n.clone(),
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
            _ => Err(format!(
                "network spec '{s}': expected builtin[:NAME], sstd:PREFIX or dimacs:PREFIX"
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
        assert!("osm:foo"
            .parse::<NetworkSpec>()
            .unwrap_err()
            .contains("expected builtin"));
    }
}
