//! The committed C header is what cbindgen makes of the library now (`WLV_BLESS=1` rewrites it).

#![allow(clippy::unwrap_used, clippy::expect_used)]

#[test]
fn header_is_current() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let config = cbindgen::Config::from_file(format!("{dir}/cbindgen.toml")).unwrap();
    let mut fresh = Vec::new();
    cbindgen::Builder::new()
        .with_src(format!("{dir}/src/lib.rs"))
        .with_config(config)
        .generate()
        .expect("cbindgen")
        .write(&mut fresh);
    let path = format!("{dir}/include/wlv_ctrl.h");
    if std::env::var_os("WLV_BLESS").is_some() {
        std::fs::write(&path, &fresh).unwrap();
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == fresh,
        "{path} is not what cbindgen generates from src/lib.rs: regenerate it with \
         `WLV_BLESS=1 cargo test -p wlv-ctrl-ffi --test header` and commit it"
    );
}
