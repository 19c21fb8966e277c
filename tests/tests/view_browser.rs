//! The view's page in a real browser: Debian's headless `chromium` driven through
//! `chromedriver` (W3C WebDriver) against a live predictor + router + view on `builtin`. The
//! page loads, the canvas is drawn (pixels read back from it), at least two snapshots are
//! drawn (the page's counter), two clicks on the map draw a route whose arrival equals the
//! offline router's (`route --snapshot`) on the snapshot it was answered on, tracking it puts
//! it in the tracked list, the horizon slider redraws another slot, and a screenshot is saved
//! to target/view-browser.png.
//!
//! Without chromium and chromedriver it skips with a message, unless TDROUTE_REQUIRE_BROWSER=1
//! (set by .ci/run, which installs both with launch_scripts/install_browser.sh): then it fails.

mod view_support;

use std::path::PathBuf;
use std::time::Duration;

use serde_json::json;
use tdroute_tests::offline_route;
use tdroute_tests::Scratch;
use view_support::webdriver::{find_browser, Browser};
use view_support::{close, save_snapshot, Pipeline};

fn browser_or_skip() -> Option<(PathBuf, PathBuf)> {
    let found = find_browser();
    if found.is_none() {
        let need = std::env::var("TDROUTE_REQUIRE_BROWSER").is_ok_and(|v| v == "1");
        assert!(
            !need,
            "TDROUTE_REQUIRE_BROWSER=1 but chromium/chromedriver are not on PATH \
             (launch_scripts/install_browser.sh installs them)"
        );
        eprintln!(
            "SKIPPED: chromium and chromedriver not found (run launch_scripts/install_browser.sh)"
        );
    }
    found
}

#[test]
fn the_page_draws_the_network_follows_snapshots_and_routes_on_click() {
    let Some((chromium, driver)) = browser_or_skip() else {
        return;
    };
    let pipe = Pipeline::start("view-browser", "1");
    let b = Browser::start(&chromium, &driver, 1200, 800);
    b.goto(&format!("http://{}/", pipe.addr));
    b.wait_js(
        "return document.body.dataset.ready === '1' || document.body.dataset.error || null;",
        Duration::from_secs(30),
    )
    .expect("the page loaded the geometry");
    assert_eq!(
        b.js("return document.body.dataset.error || null;", json!([])),
        serde_json::Value::Null
    );

    // At least two snapshots drawn (the page's own counter).
    b.wait_js(
        "return Number(document.getElementById('snapshot-count').textContent) >= 2 || null;",
        Duration::from_secs(60),
    )
    .expect("two snapshots drawn");

    // The canvas holds the network: many pixels differ from the background, in several
    // colours (roads coloured by delay factor).
    let px = b.js(
        "const c = document.getElementById('map'); const x = c.getContext('2d');
         const d = x.getImageData(0, 0, c.width, c.height).data; let n = 0; const cols = new Set();
         for (let i = 0; i < d.length; i += 4) {
           if (d[i] !== 0x14 || d[i+1] !== 0x16 || d[i+2] !== 0x1a) { n++; cols.add((d[i] << 16) | (d[i+1] << 8) | d[i+2]); }
         }
         return [n, cols.size, c.width * c.height];",
        json!([]),
    );
    let (drawn, colours, total) = (
        px[0].as_u64().unwrap(),
        px[1].as_u64().unwrap(),
        px[2].as_u64().unwrap(),
    );
    assert!(
        drawn > total / 50,
        "canvas nearly blank: {drawn} of {total} pixels drawn"
    );
    assert!(colours >= 3, "only {colours} colours drawn");

    // Two clicks: origin top left, destination bottom right of the map.
    let canvas = b.element("#map");
    b.click_at(&canvas, -300, -250);
    b.click_at(&canvas, 300, 250);
    let r = b
        .wait_js(
            "const e = document.getElementById('route-result');
             return e.dataset.status === 'pending' || e.dataset.status === 'none' ? null : Object.assign({}, e.dataset);",
            Duration::from_secs(20),
        )
        .expect("a route answer in the page");
    assert_eq!(r["status"], "ok", "{r}");
    let num = |k: &str| {
        r[k].as_str()
            .and_then(|s| s.parse::<f64>().ok())
            .unwrap_or_else(|| panic!("{k} in {r}"))
    };
    let (from, to, seq) = (num("from") as u64, num("to") as u64, num("seq") as u64);
    assert_ne!(from, to, "two different nodes picked: {r}");
    let scratch = Scratch::new("view-browser");
    let file = scratch.path("answered.tdsnap");
    save_snapshot(&pipe, seq, &file);
    let off = offline_route(&file, from, to, num("depart"));
    let (x, y) = (off["arrival"].as_f64().unwrap(), num("arrival"));
    assert!(
        close(x, y),
        "{from} -> {to} on snapshot {seq}: offline {x}, page {y}"
    );

    // Track it: the page lists it as the view's own route.
    b.js(
        "document.getElementById('track').click(); return null;",
        json!([]),
    );
    b.wait_js(
        "return document.querySelectorAll('#routes li.own').length >= 1 || null;",
        Duration::from_secs(20),
    )
    .expect("the tracked route listed");

    // The horizon slider: the map shows slot 5 of the newest snapshot (fetched after the
    // move, whatever fetch was under way).
    b.js(
        "const e = document.getElementById('slot'); e.value = 5; e.dispatchEvent(new Event('input')); return null;",
        json!([]),
    );
    b.wait_js("return S.drawnSlot === 5 || null;", Duration::from_secs(20))
        .expect("slot 5 drawn after the slider moved");

    let png = b.screenshot();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let out = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/view-browser.png");
    std::fs::write(&out, &png).unwrap();
    eprintln!("screenshot: {}", out.display());
    drop(b);
    pipe.stop();
}
