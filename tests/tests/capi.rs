//! The C API against a live predictor + router on `builtin`: the C example's answers equal
//! `tdroute-router route --snapshot` on the snapshot it read zero-copy, the C++ example tracks a
//! route and receives its updates through its own poll loop, the C example runs clean under
//! valgrind, and bad input from C is an error code (called here through the same functions).
//!
//! The examples are built by `launch_scripts/build_c_examples.sh` (release, its own profile
//! directory, so no lock is shared with the `cargo test` running this), which this test runs.

use std::ffi::CStr;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::Duration;

use tdroute::api::*;
use tdroute::*;
use tdroute_common::alloc_count::{self, CountingAllocator};
use tdroute_tests::{
    assert_no_services_left, eventually, offline_route, prefix, start_builtin_pipeline, Proc,
    Scratch,
};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Runs the build script once per test binary and returns the examples' folder.
fn examples() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let out = Command::new(root().join("launch_scripts/build_c_examples.sh"))
            .output()
            .expect("run launch_scripts/build_c_examples.sh");
        assert!(
            out.status.success(),
            "build_c_examples.sh failed:\n{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        root().join("target/release/c-examples")
    })
}

/// A predictor and a router on `builtin` (network name `city`) under a prefix of their own.
struct Pipeline {
    prefix: String,
    predictor: Proc,
    router: Proc,
}

impl Pipeline {
    fn start(tag: &str, publish_period_s: &str) -> Pipeline {
        let p = prefix(tag);
        let (predictor, router) = start_builtin_pipeline(&p, publish_period_s);
        tdroute_common::ipc::set_log_level_warn();
        let mut c = tdroute_client::RouterClient::connect(&p, "city").unwrap();
        eventually(Duration::from_secs(60), || {
            c.status().ok().filter(|s| s.has_snapshot == 1)
        })
        .expect("the router has a snapshot");
        Pipeline {
            prefix: p,
            predictor,
            router,
        }
    }

    fn stop(mut self) {
        assert_eq!(self.router.terminate(Duration::from_secs(10)), Some(0));
        assert_eq!(self.predictor.terminate(Duration::from_secs(10)), Some(0));
        assert_no_services_left(&self.prefix, "city");
    }
}

fn json_lines(out: &std::process::Output) -> Vec<serde_json::Value> {
    assert!(
        out.status.success(),
        "example failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{l}: {e}")))
        .collect()
}

const PAIRS: [(u32, u32); 6] = [
    (3, 296),
    (0, 150),
    (17, 42),
    (280, 5),
    (100, 101),
    (64, 200),
];

#[test]
fn c_example_answers_equal_the_offline_router_on_the_snapshot_it_read() {
    let dir = examples();
    // One snapshot for the whole test: the next comes after 10 minutes.
    let pipe = Pipeline::start("capi-eq", "600");
    let scratch = Scratch::new("capi-eq");
    let snap = scratch.path("live.tdsnap");
    let mut cmd = Command::new(dir.join("tdroute_ask"));
    cmd.args([
        "--prefix",
        &pipe.prefix,
        "--network",
        "city",
        "--spec",
        "builtin",
    ])
    .arg("--save-snapshot")
    .arg(&snap);
    for (a, b) in PAIRS {
        cmd.args(["--pair", &a.to_string(), &b.to_string()]);
    }
    let lines = json_lines(&cmd.output().unwrap());
    let seq = lines[1]["snapshot"]["sequence"].as_u64().unwrap();
    assert!(
        lines[1]["snapshot"]["arc_tt_s"].as_f64().unwrap() > 0.0,
        "{}",
        lines[1]
    );
    let routes: Vec<&serde_json::Value> = lines.iter().filter_map(|l| l.get("route")).collect();
    assert_eq!(routes.len(), PAIRS.len());
    for r in routes {
        assert_eq!(r["status"], 0, "{r}");
        assert_eq!(
            r["snapshot_sequence"].as_u64(),
            Some(seq),
            "routed on the snapshot read"
        );
        let (from, to) = (r["from"].as_u64().unwrap(), r["to"].as_u64().unwrap());
        let offline = offline_route(&snap, from, to, r["departure_s"].as_f64().unwrap());
        assert_eq!(
            offline["path"], r["path"],
            "{from} -> {to}: {offline} vs {r}"
        );
        let (a, b) = (
            offline["travel_time"].as_f64().unwrap(),
            r["travel_time_s"].as_f64().unwrap(),
        );
        assert!(
            (a - b).abs() <= 1e-9 * a.abs().max(1.0),
            "{from} -> {to}: {a} vs {b}"
        );
    }
    pipe.stop();
}

#[test]
fn cpp_example_tracks_a_route_and_receives_updates_in_its_poll_loop() {
    let dir = examples();
    let pipe = Pipeline::start("capi-cpp", "0.5");
    let out = Command::new(dir.join("tdroute_track"))
        .args([&pipe.prefix, "city", "builtin", "3", "296", "2"])
        .output()
        .unwrap();
    let lines = json_lines(&out);
    let id = lines
        .iter()
        .find_map(|l| l["tracked"]["route_id"].as_u64())
        .expect("tracked");
    let updates: Vec<&serde_json::Value> = lines.iter().filter_map(|l| l.get("update")).collect();
    assert!(updates.len() >= 2, "{lines:?}");
    assert!(
        updates.iter().all(|u| u["route_id"].as_u64() == Some(id)),
        "{updates:?}"
    );
    let first = lines
        .iter()
        .find_map(|l| l.get("first_road"))
        .expect("first road read");
    assert_eq!(
        first["slots"].as_u64().map(|s| s > 0),
        Some(true),
        "{first}"
    );
    assert!(first["now_s"].as_f64().unwrap() > 0.0, "{first}");
    pipe.stop();
}

#[test]
fn c_example_runs_clean_under_valgrind() {
    let dir = examples();
    let pipe = Pipeline::start("capi-vg", "0.5");
    let out = Command::new("valgrind")
        .args([
            "--error-exitcode=99",
            "--leak-check=full",
            "--errors-for-leak-kinds=definite",
            "--quiet",
        ])
        .arg(dir.join("tdroute_ask"))
        .args([
            "--prefix",
            &pipe.prefix,
            "--network",
            "city",
            "--spec",
            "builtin",
            "--timeout-ms",
            "10000",
            "--pair",
            "3",
            "296",
            "--track",
            "3",
            "296",
            "--updates",
            "1",
        ])
        .output()
        .expect("valgrind is installed (Debian's valgrind)");
    let lines = json_lines(&out);
    assert!(
        lines
            .iter()
            .any(|l| l.get("update").is_some() || l.get("cancelled").is_some()),
        "{lines:?}"
    );
    pipe.stop();
}

fn detail() -> String {
    // SAFETY: the detail is this thread's NUL-terminated string, alive until the next failure.
    unsafe { CStr::from_ptr(tdr_last_error_detail()) }
        .to_string_lossy()
        .into_owned()
}

fn query(from: u32, to: u32) -> tdr_query {
    tdr_query {
        from,
        to,
        depart_s: 0.0,
        depart_now: 1,
        mode: TDR_MODE_FIFO,
    }
}

#[test]
fn bad_input_from_c_is_an_error_code_and_the_steady_state_does_not_allocate() {
    let pipe = Pipeline::start("capi-bad", "0.5");
    let p = std::ffi::CString::new(pipe.prefix.clone()).unwrap();
    let mut c: tdr_client = 0;
    let mut r = tdr_route::default();
    let mut path = [0u32; 512];
    // SAFETY (whole block): every pointer passed is NULL on purpose or points at a live local of
    // the right type and size, as the C contract asks.
    unsafe {
        assert_eq!(
            tdr_client_open(p.as_ptr(), c"city".as_ptr(), 2000, &mut c),
            tdr_error::TDR_OK
        );
        let ok = tdr_ask(c, &query(3, 296), &mut r, path.as_mut_ptr(), path.len());
        assert_eq!(ok, tdr_error::TDR_OK, "{}", detail());
        let n = r.path_len;
        assert!(n > 2);
        assert_eq!((path[0], path[n - 1]), (3, 296));
        // Too small a buffer: the route and the first node come back, with the code.
        let mut one = [u32::MAX; 1];
        assert_eq!(
            tdr_ask(c, &query(3, 296), &mut r, one.as_mut_ptr(), 1),
            tdr_error::TDR_ERR_BUFFER_TOO_SMALL
        );
        assert_eq!((r.path_len, one[0]), (n, 3));
        assert!(r.travel_time_s > 0.0);
        // No path wanted.
        assert_eq!(
            tdr_ask(c, &query(3, 296), &mut r, std::ptr::null_mut(), 0),
            tdr_error::TDR_OK
        );
        assert_eq!(
            tdr_ask(c, &query(3, 296), &mut r, std::ptr::null_mut(), 4),
            tdr_error::TDR_ERR_NULL
        );
        assert_eq!(
            tdr_ask(
                c,
                &query(3, 296),
                std::ptr::null_mut(),
                path.as_mut_ptr(),
                4
            ),
            tdr_error::TDR_ERR_NULL
        );
        assert_eq!(
            tdr_ask(c, std::ptr::null(), &mut r, path.as_mut_ptr(), 4),
            tdr_error::TDR_ERR_NULL
        );
        // Unknown nodes, the router's own answer.
        assert_eq!(
            tdr_ask(c, &query(3, 1_000_000), &mut r, path.as_mut_ptr(), 4),
            tdr_error::TDR_ERR_UNKNOWN_NODE
        );
        assert_eq!(
            tdr_ask(c, &query(u32::MAX, 3), &mut r, path.as_mut_ptr(), 4),
            tdr_error::TDR_ERR_UNKNOWN_NODE
        );
        // Departures: NaN refused here, far out of range by the router.
        let mut q = query(3, 296);
        q.depart_now = 0;
        q.depart_s = f64::NAN;
        assert_eq!(
            tdr_ask(c, &q, &mut r, path.as_mut_ptr(), 4),
            tdr_error::TDR_ERR_INVALID_ARGUMENT
        );
        assert!(detail().contains("depart_s"), "{}", detail());
        q.depart_s = 1e300;
        assert_eq!(
            tdr_ask(c, &q, &mut r, path.as_mut_ptr(), 4),
            tdr_error::TDR_ERR_BAD_REQUEST
        );
        q.depart_now = 1;
        q.mode = 7;
        assert_eq!(
            tdr_ask(c, &q, &mut r, path.as_mut_ptr(), 4),
            tdr_error::TDR_ERR_INVALID_ARGUMENT
        );
        // Cancel of a route never tracked.
        assert_eq!(tdr_cancel(c, 987_654), tdr_error::TDR_ERR_NOT_FOUND);
        // Another thread may not use this thread's client.
        let foreign = std::thread::spawn(move || {
            let mut r = tdr_route::default();
            tdr_ask(c, &query(3, 296), &mut r, std::ptr::null_mut(), 0)
        })
        .join()
        .unwrap();
        assert_eq!(foreign, tdr_error::TDR_ERR_WRONG_THREAD);

        // Steady state: after a warm-up, asking, tracking's updates, status and the snapshot
        // view allocate nothing on this thread.
        let mut reader: tdr_snapshot_reader = 0;
        assert_eq!(
            tdr_snapshot_reader_open(p.as_ptr(), c"city".as_ptr(), &mut reader),
            tdr_error::TDR_OK
        );
        let mut view = std::mem::MaybeUninit::<tdr_snapshot_view>::uninit();
        let mut st = tdr_router_status::default();
        let mut u = tdr_update::default();
        let mut tracked = tdr_route::default();
        assert_eq!(
            tdr_track(
                c,
                &query(0, 150),
                &mut tracked,
                path.as_mut_ptr(),
                path.len()
            ),
            tdr_error::TDR_OK
        );
        // Allocations per call kind: ask, status, update poll, snapshot acquire.
        let mut allocs = [0u64; 4];
        let mut round = |c: tdr_client, allocs: &mut [u64; 4]| {
            let mut counted = |i: usize, f: &mut dyn FnMut()| {
                let before = alloc_count::this_thread();
                f();
                allocs[i] += alloc_count::this_thread() - before;
            };
            counted(0, &mut || {
                let e = tdr_ask(c, &query(3, 296), &mut r, path.as_mut_ptr(), path.len());
                assert_eq!(e, tdr_error::TDR_OK);
            });
            counted(1, &mut || {
                assert_eq!(tdr_status(c, &mut st), tdr_error::TDR_OK)
            });
            counted(2, &mut || {
                let e = tdr_next_update(c, 0, &mut u, path.as_mut_ptr(), path.len());
                assert!(
                    e == tdr_error::TDR_OK || e == tdr_error::TDR_ERR_TIMEOUT,
                    "{e:?}"
                );
            });
            counted(3, &mut || {
                let e = tdr_snapshot_acquire(reader, 2000, view.as_mut_ptr());
                assert_eq!(e, tdr_error::TDR_OK);
            });
        };
        for _ in 0..20 {
            round(c, &mut [0; 4]);
        }
        for _ in 0..200 {
            round(c, &mut allocs);
        }
        // One per request: iceoryx2 0.10's fixed-size `Arc` for each loaned request (the
        // transport's cost, pinned by common/tests/ipc_alloc.rs); the C layer adds nothing, and
        // polling updates and the snapshot view allocate nothing at all.
        assert_eq!(
            allocs,
            [200, 200, 0, 0],
            "allocations in 200 steady-state rounds of ask, status, update poll, snapshot acquire"
        );
        let v = view.assume_init();
        assert_eq!(v.n_values, v.n_arcs as usize * v.n_slots as usize);
        assert!(st.has_snapshot == 1 && st.active_routes >= 1, "{st:?}");
        assert_eq!(tdr_cancel(c, tracked.route_id), tdr_error::TDR_OK);
        assert_eq!(tdr_snapshot_reader_close(reader), tdr_error::TDR_OK);

        // A closed client is a code, and so is a second close.
        assert_eq!(tdr_client_close(c), tdr_error::TDR_OK);
        assert_eq!(
            tdr_ask(c, &query(3, 296), &mut r, path.as_mut_ptr(), 4),
            tdr_error::TDR_ERR_BAD_HANDLE
        );
        assert_eq!(tdr_client_close(c), tdr_error::TDR_ERR_BAD_HANDLE);
        let mut fd = 0;
        assert_eq!(tdr_update_fd(c, &mut fd), tdr_error::TDR_ERR_BAD_HANDLE);

        // No router under a prefix: said within the timeout.
        let t = std::time::Instant::now();
        let mut none: tdr_client = 0;
        assert_eq!(
            tdr_client_open(
                c"tdroute-capi-nobody".as_ptr(),
                std::ptr::null(),
                300,
                &mut none
            ),
            tdr_error::TDR_ERR_NO_ROUTER
        );
        assert!(t.elapsed() < Duration::from_secs(5));
        assert!(detail().contains("tdroute-capi-nobody"), "{}", detail());
    }
    pipe.stop();
}
