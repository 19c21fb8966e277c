#!/usr/bin/env python3
"""Independent reference for tdroute's OpenStreetMap import (tests/tests/osm_reference.rs).

Parses an .osm.pbf file with pyosmium (PyPI `osmium`), applies the car rules documented in
docs/NETWORKS.md ("OpenStreetMap") in its own code, builds a networkx MultiDiGraph with haversine
lengths in metres, keeps the largest strongly connected component, and answers shortest
distances between OSM node ids.

    python3 tests/osm_reference.py FILE.osm.pbf < pairs.txt

pairs.txt: one `FROM_OSM_ID TO_OSM_ID` per line. Prints one JSON object:
{"nodes": N, "arcs": M, "distances_m": [d or null, ...]} (null: not both in the component).
"""

import json
import math
import sys

import networkx as nx
import osmium

CLASSES = {
    "motorway", "motorway_link", "trunk", "trunk_link", "primary", "primary_link",
    "secondary", "secondary_link", "tertiary", "tertiary_link", "unclassified",
    "residential", "living_street", "service", "road",
}
ACCESS_KEYS = ["motorcar", "motor_vehicle", "vehicle", "access"]
DENIED = {"no", "private", "agricultural", "forestry", "emergency"}
EARTH_RADIUS_M = 6_371_008.8
MIN_LENGTH_M = 0.1


def haversine(lon1, lat1, lon2, lat2):
    p1, p2 = math.radians(lat1), math.radians(lat2)
    dlat = p2 - p1
    dlon = math.radians(lon2 - lon1)
    h = math.sin(dlat / 2) ** 2 + math.cos(p1) * math.cos(p2) * math.sin(dlon / 2) ** 2
    return 2 * EARTH_RADIUS_M * math.asin(min(1.0, math.sqrt(h)))


def direction(tags):
    """'both', 'forward', 'backward', or None when the way is not for cars."""
    for k in ACCESS_KEYS:
        if k in tags:
            if tags[k].strip() in DENIED:
                return None
            break
    if tags.get("area") == "yes":
        return None
    oneway = tags.get("oneway", "").strip()
    if oneway in ("yes", "true", "1"):
        return "forward"
    if oneway in ("-1", "reverse"):
        return "backward"
    if oneway in ("no", "false", "0"):
        return "both"
    if oneway in ("reversible", "alternating"):
        return None
    if tags.get("highway") == "motorway" or tags.get("junction") in ("roundabout", "circular"):
        return "forward"
    return "both"


class Ways(osmium.SimpleHandler):
    def __init__(self):
        super().__init__()
        self.graph = nx.MultiDiGraph()

    def way(self, w):
        tags = {t.k: t.v for t in w.tags}
        if tags.get("highway") not in CLASSES:
            return
        d = direction(tags)
        if d is None:
            return
        nodes = list(w.nodes)
        for a, b in zip(nodes, nodes[1:]):
            if a.ref == b.ref:
                continue
            if not (a.location.valid() and b.location.valid()):
                continue
            length = max(MIN_LENGTH_M, haversine(a.lon, a.lat, b.lon, b.lat))
            if d in ("both", "forward"):
                self.graph.add_edge(a.ref, b.ref, length=length)
            if d in ("both", "backward"):
                self.graph.add_edge(b.ref, a.ref, length=length)


def main():
    h = Ways()
    h.apply_file(sys.argv[1], locations=True)
    g = h.graph
    largest = max(nx.strongly_connected_components(g), key=len)
    g = g.subgraph(largest)
    out = {"nodes": g.number_of_nodes(), "arcs": g.number_of_edges(), "distances_m": []}
    for line in sys.stdin:
        if not line.strip():
            continue
        a, b = (int(x) for x in line.split())
        if a in g and b in g:
            out["distances_m"].append(nx.dijkstra_path_length(g, a, b, weight="length"))
        else:
            out["distances_m"].append(None)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
