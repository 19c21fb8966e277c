//! The network's geometry in the compact binary form the page draws from, sent once per page
//! load (docs/VIEW.md, "Geometry"): node positions in a local planar frame (metres, `f32`,
//! relative to the network's centre so `f32` keeps sub-metre precision), then every arc's
//! tail and head in CSR order, so an arc's index is its column in a snapshot and in the delay
//! bytes.

use tdroute_common::{CoordSystem, RoadNetwork};

/// First 8 bytes of the geometry.
pub const GEOMETRY_MAGIC: [u8; 8] = *b"TDVGEO01";
/// Bytes before the node positions.
pub const GEOMETRY_HEADER: usize = 56;
/// `coord_kind` of planar coordinates (the built-in grids, OL/TG).
pub const COORD_PLANAR: u32 = 0;
/// `coord_kind` of longitude/latitude (cal, DIMACS, OSM).
pub const COORD_LONLAT: u32 = 1;

/// Metres per degree of latitude (and of longitude at the equator), the spherical figure.
const M_PER_DEG: f64 = std::f64::consts::PI / 180.0 * tdroute_common::network::EARTH_RADIUS_M;

/// How the node coordinates map to the page's planar frame: `x_m = (x - origin_x) * scale_x`,
/// `y_m = (y - origin_y) * scale_y`. For lon/lat the longitude scale is taken at the centre's
/// latitude (an equirectangular projection: good for a city or a state, not a continent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// `COORD_PLANAR` or `COORD_LONLAT`.
    pub coord_kind: u32,
    /// Network x (or longitude) at the frame's origin.
    pub origin_x: f64,
    /// Network y (or latitude) at the frame's origin.
    pub origin_y: f64,
    /// Metres per unit of x.
    pub scale_x: f64,
    /// Metres per unit of y.
    pub scale_y: f64,
}

impl Frame {
    /// The frame centred on the bounding box of the finite node coordinates (a network
    /// without any: the origin, unit scale).
    pub fn of(net: &RoadNetwork) -> Frame {
        let (mut lo_x, mut lo_y, mut hi_x, mut hi_y) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for u in 0..net.n_nodes() {
            let c = net.coord(u as u32);
            if c.x.is_finite() && c.y.is_finite() {
                lo_x = lo_x.min(c.x);
                hi_x = hi_x.max(c.x);
                lo_y = lo_y.min(c.y);
                hi_y = hi_y.max(c.y);
            }
        }
        let (ox, oy) = if lo_x <= hi_x {
            ((lo_x + hi_x) / 2.0, (lo_y + hi_y) / 2.0)
        } else {
            (0.0, 0.0)
        };
        match net.coord_system() {
            CoordSystem::LonLat => Frame {
                coord_kind: COORD_LONLAT,
                origin_x: ox,
                origin_y: oy,
                scale_x: M_PER_DEG * oy.to_radians().cos().max(1e-6),
                scale_y: M_PER_DEG,
            },
            CoordSystem::Planar { metres_per_unit } => {
                let s = if metres_per_unit.is_finite() && metres_per_unit > 0.0 {
                    metres_per_unit
                } else {
                    1.0
                };
                Frame {
                    coord_kind: COORD_PLANAR,
                    origin_x: ox,
                    origin_y: oy,
                    scale_x: s,
                    scale_y: s,
                }
            }
        }
    }

    /// A node coordinate in the frame (metres); one that is not finite there (NaN, or past
    /// `f32`'s range) maps to the origin, so the page never gets a NaN to draw.
    pub fn project(&self, x: f64, y: f64) -> (f32, f32) {
        let px = ((x - self.origin_x) * self.scale_x) as f32;
        let py = ((y - self.origin_y) * self.scale_y) as f32;
        if px.is_finite() && py.is_finite() {
            (px, py)
        } else {
            (0.0, 0.0)
        }
    }
}

/// The geometry bytes (little-endian): magic, `u32` version 1, `u32` n_nodes, `u32` n_arcs,
/// `u32` coord_kind, `f64` origin_x, origin_y, scale_x, scale_y, then `f32` x, y per node, then
/// `u32` tail per arc, then `u32` head per arc. Size `56 + 8 n + 8 m`.
pub fn encode(net: &RoadNetwork) -> Vec<u8> {
    let f = Frame::of(net);
    let (n, m) = (net.n_nodes(), net.n_arcs());
    let mut out = Vec::with_capacity(GEOMETRY_HEADER + 8 * n + 8 * m);
    out.extend_from_slice(&GEOMETRY_MAGIC);
    for v in [1u32, n as u32, m as u32, f.coord_kind] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for v in [f.origin_x, f.origin_y, f.scale_x, f.scale_y] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for u in 0..n {
        let c = net.coord(u as u32);
        let (x, y) = f.project(c.x, c.y);
        out.extend_from_slice(&x.to_le_bytes());
        out.extend_from_slice(&y.to_le_bytes());
    }
    for a in 0..m {
        out.extend_from_slice(&net.tail(a).to_le_bytes());
    }
    for a in 0..m {
        out.extend_from_slice(&net.head(a).to_le_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use tdroute_common::{CategoryTable, NetworkSpec};

    fn u32_at(b: &[u8], at: usize) -> u32 {
        u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
    }
    fn f32_at(b: &[u8], at: usize) -> f32 {
        f32::from_le_bytes(b[at..at + 4].try_into().unwrap())
    }

    #[test]
    fn encodes_every_node_and_arc_in_csr_order() {
        let spec: NetworkSpec = "builtin:small".parse().unwrap();
        let net = spec.load(&CategoryTable::default()).unwrap();
        let b = encode(&net);
        let (n, m) = (net.n_nodes(), net.n_arcs());
        assert_eq!(&b[..8], b"TDVGEO01");
        assert_eq!(u32_at(&b, 8), 1);
        assert_eq!(u32_at(&b, 12) as usize, n);
        assert_eq!(u32_at(&b, 16) as usize, m);
        assert_eq!(b.len(), GEOMETRY_HEADER + 8 * n + 8 * m);
        let f = Frame::of(&net);
        for u in [0, n / 2, n - 1] {
            let c = net.coord(u as u32);
            let x = f32_at(&b, GEOMETRY_HEADER + 8 * u) as f64;
            let y = f32_at(&b, GEOMETRY_HEADER + 8 * u + 4) as f64;
            assert!((x / f.scale_x + f.origin_x - c.x).abs() < 1e-3, "node {u}");
            assert!((y / f.scale_y + f.origin_y - c.y).abs() < 1e-3, "node {u}");
        }
        let tails = GEOMETRY_HEADER + 8 * n;
        let heads = tails + 4 * m;
        for a in 0..m {
            assert_eq!(u32_at(&b, tails + 4 * a), net.tail(a));
            assert_eq!(u32_at(&b, heads + 4 * a), net.head(a));
        }
    }

    #[test]
    fn lon_lat_frame_is_metres_at_the_centre() {
        let f = Frame {
            coord_kind: COORD_LONLAT,
            origin_x: 1.5,
            origin_y: 42.5,
            scale_x: M_PER_DEG * 42.5f64.to_radians().cos(),
            scale_y: M_PER_DEG,
        };
        // 0.01 degrees of latitude is about 1112 m anywhere.
        let (_, y) = f.project(1.5, 42.51);
        assert!((y - 1111.95).abs() < 1.0, "{y}");
        assert_eq!(f.project(f64::NAN, 1.0), (0.0, 0.0));
        assert_eq!(f.project(1e300, 1e300), (0.0, 0.0));
    }
}
