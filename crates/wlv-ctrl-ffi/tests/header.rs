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

/// The header compiles as C on its own, with every warning an error (a define that names a
/// Rust constant instead of a number, a type used before it is declared). Needs a C compiler
/// (`cc`), as the Rust toolchain on Linux does to link.
#[test]
fn header_compiles_as_c() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let out = tempfile::tempdir().unwrap();
    let src = out.path().join("use.c");
    std::fs::write(
        &src,
        "#include \"wlv_ctrl.h\"\n\
         int main(void) {\n\
             static WlvRobot robot;\n\
             static WlvRobotInput input;\n\
             WlvRobotOutput output;\n\
             WlvCourse course;\n\
             return wlv_course_default(&course) + wlv_robot_step(&robot, &input, &output)\n\
                 + (int)sizeof(float[WLV_MAX_WAYPOINTS]) + WLV_TRACE_HEADER_BYTES;\n\
         }\n",
    )
    .unwrap();
    let o = std::process::Command::new("cc")
        .args([
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-fsyntax-only",
            "-I",
        ])
        .arg(format!("{dir}/include"))
        .arg(&src)
        .output()
        .expect("a C compiler (cc)");
    assert!(
        o.status.success(),
        "the header does not compile as C:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
