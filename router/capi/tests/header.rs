//! The checked-in C header is the one cbindgen generates from the code: a function or struct
//! changed without regenerating the header fails here. To regenerate after a change:
//! `TDROUTE_WRITE_HEADER=1 cargo test -p tdroute-capi --test header`.

use std::path::PathBuf;

#[test]
fn checked_in_header_equals_the_generated_one() {
    let crate_dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).unwrap();
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(&crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen parses the crate")
        .write(&mut generated);
    let path = crate_dir.join("include/tdroute.h");
    if std::env::var_os("TDROUTE_WRITE_HEADER").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let checked_in = std::fs::read(&path).unwrap_or_default();
    let generated = String::from_utf8(generated).unwrap();
    assert!(
        checked_in == generated.as_bytes(),
        "{} differs from what cbindgen generates; regenerate it with \
         TDROUTE_WRITE_HEADER=1 cargo test -p tdroute-capi --test header\n--- generated:\n{generated}",
        path.display()
    );
    // Every function of the ABI is in it.
    for f in [
        "tdr_client_open",
        "tdr_client_close",
        "tdr_ask",
        "tdr_track",
        "tdr_cancel",
        "tdr_next_update",
        "tdr_update_fd",
        "tdr_status",
        "tdr_snapshot_acquire",
        "tdr_snapshot_release",
        "tdr_network_arc",
        "tdr_error_message",
    ] {
        assert!(
            generated.contains(&format!("{f}(")),
            "{f} missing from the header"
        );
    }
}
