fn main() {
    let dir = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let out = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    let mut config = cbindgen::Config::from_file(format!("{dir}/cbindgen.toml"))
        .expect("cbindgen.toml is valid");
    // The library version macros from the crate's version (lib.rs's constants read
    // the same variables), so that they cannot drift from it.
    let v = |k: &str| std::env::var(format!("CARGO_PKG_VERSION_{k}")).expect("cargo sets it");
    config.after_includes = Some(format!(
        "\n/* Library version: the crate's ({}). */\n#define ISPH_VERSION_MAJOR {}\n\
         #define ISPH_VERSION_MINOR {}\n#define ISPH_VERSION_PATCH {}",
        std::env::var("CARGO_PKG_VERSION").expect("cargo sets it"),
        v("MAJOR"),
        v("MINOR"),
        v("PATCH")
    ));
    cbindgen::Builder::new()
        .with_crate(&dir)
        .with_config(config)
        .generate()
        .expect("cbindgen could not parse the crate")
        .write_to_file(format!("{out}/isph.h"));
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=cbindgen.toml");
}
