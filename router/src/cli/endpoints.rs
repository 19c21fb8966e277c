//! The ends of a route as a user names them: a node id (`--from N`), an OpenStreetMap node id
//! (`--from-osm ID`, networks imported from OSM) or a position (`--from-coord LAT,LON`, any
//! network with lon/lat coordinates: the nearest node), and the OSM ids and coordinates that
//! `--json` answers add for OSM networks (docs/CLI.md, "Route ends").

use serde_json::{json, Value};
use tdroute_common::bounded::parse_in;
use tdroute_common::{CoordSystem, NodeId, RoadNetwork};

/// A position farther than this from every node (m) is refused rather than snapped: it is a
/// typo (latitude and longitude swapped) or a point off the map, and a route from the nearest
/// node would silently answer another question.
pub const MAX_SNAP_M: f64 = 5_000.0;

/// `LAT,LON` in degrees, checked like every bounded flag (`bounded::parse_in`): latitude in
/// [-90, 90], longitude in [-180, 180], both finite. Returns (lat, lon).
pub fn parse_lat_lon(s: &str) -> Result<(f64, f64), String> {
    let (lat, lon) = s
        .split_once(',')
        .ok_or_else(|| "expected LAT,LON in degrees (e.g. 42.5078,1.5211)".to_string())?;
    let lat = parse_in(lat, -90.0..=90.0, "a latitude (degrees)")?;
    let lon = parse_in(lon, -180.0..=180.0, "a longitude (degrees)")?;
    Ok((lat, lon))
}

/// One end of a route, as given on the command line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Endpoint {
    /// A node id of the network.
    Node(NodeId),
    /// An OpenStreetMap node id.
    Osm(i64),
    /// A position: the nearest node.
    Coord {
        /// Latitude (degrees).
        lat: f64,
        /// Longitude (degrees).
        lon: f64,
    },
}

impl Endpoint {
    /// The end given by one of the three flags (clap lets at most one through).
    pub fn of(node: Option<NodeId>, osm: Option<i64>, coord: Option<(f64, f64)>) -> Option<Self> {
        node.map(Endpoint::Node)
            .or(osm.map(Endpoint::Osm))
            .or(coord.map(|(lat, lon)| Endpoint::Coord { lat, lon }))
    }

    /// Whether resolving it needs the network loaded (an OSM id or a position).
    pub fn needs_network(&self) -> bool {
        !matches!(self, Endpoint::Node(_))
    }

    /// The node it names in `net`; `flag` is the stem of the flags (`--from`, `--to`) for the
    /// message. A node id is passed through (the search checks it).
    pub fn resolve(&self, net: &RoadNetwork, flag: &str) -> Result<NodeId, String> {
        let names = EndNames {
            instead: format!("{flag} N"),
            osm: format!("{flag}-osm"),
            coord: format!("{flag}-coord"),
        };
        self.resolve_as(net, &names)
    }

    /// [`Endpoint::resolve`] with the messages naming the end as `names` says (a flag, or a
    /// column of a batch file).
    pub fn resolve_as(&self, net: &RoadNetwork, names: &EndNames) -> Result<NodeId, String> {
        let EndNames {
            instead,
            osm,
            coord,
        } = names;
        match *self {
            Endpoint::Node(u) => Ok(u),
            Endpoint::Osm(id) => {
                if !net.has_osm_ids() {
                    return Err(format!(
                        "{osm} {id}: network {} has no OpenStreetMap ids (only osm:FILE \
                         networks do): give {instead}",
                        net.name()
                    ));
                }
                net.node_of_osm_id(id).ok_or_else(|| {
                    format!(
                        "{osm} {id}: no node of network {} has this OpenStreetMap id \
                         (expected a node on a car road of its largest strongly connected \
                         component)",
                        net.name()
                    )
                })
            }
            Endpoint::Coord { lat, lon } => {
                if net.coord_system() != CoordSystem::LonLat {
                    return Err(format!(
                        "{coord} {lat},{lon}: network {} has planar coordinates, not \
                         longitude/latitude: give {instead}",
                        net.name()
                    ));
                }
                let (u, d) = net.nearest_node(lon, lat).ok_or_else(|| {
                    format!("{coord} {lat},{lon}: network {} has no nodes", net.name())
                })?;
                if d > MAX_SNAP_M {
                    return Err(format!(
                        "{coord} {lat},{lon}: the nearest node ({u}) is {:.1} km away: \
                         expected a position within {} km of the network",
                        d / 1e3,
                        MAX_SNAP_M / 1e3
                    ));
                }
                Ok(u)
            }
        }
    }
}

/// How messages name one end's three forms: `--from`, `--from-osm`, `--from-coord` on the
/// command line; `field from`, `field from_osm`, `fields from_lat,from_lon` in a batch file.
#[derive(Debug, Clone)]
pub struct EndNames {
    /// What to give instead where a form does not apply (`--from N`).
    pub instead: String,
    /// The OSM-id form.
    pub osm: String,
    /// The position form.
    pub coord: String,
}

/// Adds the OSM ids and coordinates of `path` to a route's JSON object `v`, for a network with
/// OSM ids: `from_osm`, `to_osm`, `path_osm_ids` and `path_lat_lon` (`[[lat, lon], ...]`, the
/// order `--from-coord` takes). Other networks' answers stay as they were.
pub fn add_geometry(v: &mut Value, net: &RoadNetwork, from: NodeId, to: NodeId, path: &[NodeId]) {
    if !net.has_osm_ids() {
        return;
    }
    v["from_osm"] = json!(net.osm_id(from));
    v["to_osm"] = json!(net.osm_id(to));
    let ids: Vec<Option<i64>> = path.iter().map(|&u| net.osm_id(u)).collect();
    v["path_osm_ids"] = json!(ids);
    let coords: Vec<[f64; 2]> = path
        .iter()
        .filter(|&&u| (u as usize) < net.n_nodes())
        .map(|&u| {
            let c = net.coord(u);
            [c.y, c.x]
        })
        .collect();
    v["path_lat_lon"] = json!(coords);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lat_lon_in_range_or_a_message_naming_the_part() {
        assert_eq!(parse_lat_lon("42.5,1.52"), Ok((42.5, 1.52)));
        assert_eq!(parse_lat_lon("-33.9, 18.4"), Ok((-33.9, 18.4)));
        assert_eq!(parse_lat_lon("90,-180"), Ok((90.0, -180.0)));
        for (bad, says) in [
            ("91,0", "latitude"),
            ("0,180.5", "longitude"),
            ("NaN,0", "latitude"),
            ("0,inf", "longitude"),
            ("1e300,0", "latitude"),
            ("42.5", "LAT,LON"),
            ("a,b", "latitude"),
            ("", "LAT,LON"),
        ] {
            let e = parse_lat_lon(bad).unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn a_planar_network_refuses_coordinates_and_osm_ids() {
        let net = tdroute_common::NetworkSpec::Builtin("small".into())
            .load(&tdroute_common::CategoryTable::default())
            .unwrap();
        let e = Endpoint::Coord { lat: 1.0, lon: 2.0 }
            .resolve(&net, "--from")
            .unwrap_err();
        assert!(
            e.starts_with("--from-coord 1,2: ") && e.contains("planar"),
            "{e}"
        );
        let e = Endpoint::Osm(5).resolve(&net, "--to").unwrap_err();
        assert!(
            e.starts_with("--to-osm 5: ") && e.contains("no OpenStreetMap ids"),
            "{e}"
        );
        assert_eq!(Endpoint::Node(3).resolve(&net, "--from"), Ok(3));
    }
}
