//! include/vrvo.h is cbindgen's output for src/ with cbindgen.toml: regenerated here and compared
//! with the committed file (`VRVO_BLESS=1` writes it instead).

use std::path::Path;

#[test]
fn the_committed_header_is_cbindgens_output() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let bindings = cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen parses src/");
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let generated = String::from_utf8(generated).expect("UTF-8");
    let path = dir.join("include/vrvo.h");
    if std::env::var_os("VRVO_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write include/vrvo.h");
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/vrvo.h differs from cbindgen's output for src/: run \
         `VRVO_BLESS=1 cargo test -p vrvo-c --test header` and commit it"
    );
}
