//! Numbers in input files at their extremes: a declared count the file cannot back, a node id
//! of u32 range, a length finite in f64 but not in f32. Each is refused with `FILE:LINE` before
//! anything is allocated for it (the memory-limited runs of the binaries are in
//! `tests/tests/bad_input_*.rs`).

mod support;

use support::{assert_err, TempDir};
use tdroute_common::load::{dimacs, profile, sstd, MAX_LENGTH_M};
use tdroute_common::CategoryTable;

#[test]
fn dimacs_node_count_beyond_the_file_is_refused_at_the_problem_line() {
    let d = TempDir::new("bounds-dimacs");
    d.write("h.gr", "p sp 4000000000 2\na 1 2 10\na 2 1 10\n");
    let e = dimacs::load(&d.path("h"), &CategoryTable::default()).unwrap_err();
    assert_err(
        &e,
        &d.path("h.gr"),
        Some(1),
        &["field n: 4000000000 nodes", "bytes of the file"],
    );
    // As many nodes as the file has bytes still load (isolated nodes are legal DIMACS).
    let text = "p sp 30 1\na 1 2 10\n";
    assert_eq!(text.len(), 19);
    d.write("ok.gr", &text.replace("30", "19"));
    let net = dimacs::load(&d.path("ok"), &CategoryTable::default()).unwrap();
    assert_eq!(net.n_nodes(), 19);
    d.write("over.gr", &text.replace("30", "20"));
    let e = dimacs::load(&d.path("over"), &CategoryTable::default()).unwrap_err();
    assert_err(&e, &d.path("over.gr"), Some(1), &["field n: 20 nodes"]);
    // A coordinate file backs the nodes it lists.
    let mut co = String::from("p aux sp co 20\n");
    for i in 1..=20 {
        co += &format!("v {i} {} 1000000\n", i * 1000);
    }
    d.write("over.co", &co);
    let net = dimacs::load(&d.path("over"), &CategoryTable::default()).unwrap();
    assert_eq!(net.n_nodes(), 20);
}

#[test]
fn dimacs_weight_longer_than_the_longest_arc_is_refused_with_its_line() {
    let d = TempDir::new("bounds-w");
    // 10^8 decimetres = 10^7 m is the longest arc; one more decimetre is refused.
    d.write("g.gr", "p sp 3 2\na 1 2 100000000\na 2 3 100000001\n");
    let e = dimacs::load(&d.path("g"), &CategoryTable::default()).unwrap_err();
    assert_err(
        &e,
        &d.path("g.gr"),
        Some(3),
        &["field w: weight 100000001", "at most 1e7 m"],
    );
    d.write("u.gr", "p sp 2 1\na 1 2 18446744073709551615\n");
    let e = dimacs::load(&d.path("u"), &CategoryTable::default()).unwrap_err();
    assert_err(&e, &d.path("u.gr"), Some(2), &["field w"]);
}

#[test]
fn sstd_length_infinite_in_f32_is_refused_with_its_line() {
    let d = TempDir::new("bounds-sstd");
    // Planar (x beyond 180): length = L2Distance x 1 m. 1e39 is finite in f64, not in f32.
    d.write("p.cnode", "0 200 0\n1 300 0\n2 400 0\n");
    d.write("p.cedge", "0 0 1 100\n1 1 2 1e39\n");
    let e = sstd::load(&d.path("p"), &CategoryTable::default()).unwrap_err();
    assert_err(
        &e,
        &d.path("p.cedge"),
        Some(2),
        &["field L2Distance: '1e39'", "at most 1e7 m"],
    );
    // The bound is on metres: a scale that takes a fine distance beyond it is refused too.
    d.write("q.cnode", "0 200 0\n1 300 0\n");
    d.write("q.cedge", "0 0 1 100\n");
    let e =
        sstd::load_with_scale(&d.path("q"), &CategoryTable::default(), Some(1e300)).unwrap_err();
    assert_err(&e, &d.path("q.cedge"), Some(1), &["x 1e300 m per unit"]);
    let net = sstd::load_with_scale(&d.path("q"), &CategoryTable::default(), Some(1e5)).unwrap();
    assert_eq!(net.length_m(0) as f64, MAX_LENGTH_M);
}

#[test]
fn profile_node_id_beyond_the_file_is_refused_with_its_line() {
    let d = TempDir::new("bounds-prof");
    let p = d.write(
        "p.csv",
        "from,to,time,travel_time\n0,1,0,5\n1,4000000000,0,5\n",
    );
    let e = profile::load(&p).unwrap_err();
    assert_err(
        &e,
        &p,
        Some(3),
        &["node id 4000000000", "larger than the file"],
    );
    // u32::MAX itself is the same error, not an overflow.
    let p = d.write(
        "m.csv",
        "from,to,time,travel_time\n4294967295,0,0,5\n0,1,0,5\n",
    );
    assert_err(profile::load(&p).unwrap_err(), &p, Some(2), &["4294967295"]);
    // Unused ids below the bound are isolated nodes, as before.
    let p = d.write("gap.csv", "from,to,time,travel_time\n0,9,0,5\n");
    let (net, _) = profile::load(&p).unwrap();
    assert_eq!(net.n_nodes(), 10);
}

#[test]
fn streams_are_read_and_directories_refused() {
    let d = TempDir::new("bounds-read");
    // A directory where a file is expected.
    std::fs::create_dir_all(d.path("dir.csv")).unwrap();
    let e = profile::load(&d.path("dir.csv")).unwrap_err();
    assert_err(&e, &d.path("dir.csv"), None, &["directory"]);
    // A device never ends (or is not text): refused before reading.
    let e = profile::load(std::path::Path::new("/dev/zero")).unwrap_err();
    assert_err(
        &e,
        std::path::Path::new("/dev/zero"),
        None,
        &["is a device"],
    );
    // A FIFO (length unknown in advance) is read in chunks to its end.
    let fifo = d.path("f.csv");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: `c` is a valid NUL-terminated path that outlives the call.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut text = String::from("from,to,time,travel_time\n");
            // More than one read chunk (1 MiB) of comment-free rows.
            while text.len() < 3 << 20 {
                text += "0,1,0,5\n";
            }
            std::fs::write(&fifo, text).unwrap();
        })
    };
    let (net, snap) = profile::load(&fifo).unwrap();
    writer.join().unwrap();
    assert_eq!((net.n_arcs(), snap.header.n_slots), (1, 1));
}
