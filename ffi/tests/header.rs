//! The committed header must be exactly what cbindgen generates from the crate now.

use std::path::Path;

#[test]
fn header_is_up_to_date() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config =
        cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen could not generate the header")
        .write(&mut generated);
    let path = crate_dir.join("../include/mgp.h");
    if std::env::var_os("MGP_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write include/mgp.h");
        return;
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/mgp.h differs from what cbindgen generates; run `MGP_BLESS=1 cargo test -p mgp-ffi --test header` and commit it"
    );
}
