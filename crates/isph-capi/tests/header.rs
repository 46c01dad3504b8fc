//! The committed header equals the one cbindgen generates from the sources now.
//! Regenerate with `ISPH_UPDATE_HEADER=1 cargo test -p isph-capi --test header`.

use std::path::Path;

#[test]
fn committed_header_is_current() {
    let fresh = std::fs::read_to_string(Path::new(env!("OUT_DIR")).join("isph.h"))
        .expect("build.rs writes OUT_DIR/isph.h");
    let committed_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../include/isph.h");
    if std::env::var_os("ISPH_UPDATE_HEADER").is_some() {
        std::fs::write(&committed_path, &fresh).expect("write include/isph.h");
    }
    let committed = std::fs::read_to_string(&committed_path).unwrap_or_default();
    assert!(
        committed == fresh,
        "include/isph.h is stale: regenerate it with \
         `ISPH_UPDATE_HEADER=1 cargo test -p isph-capi --test header` and commit it"
    );
}
