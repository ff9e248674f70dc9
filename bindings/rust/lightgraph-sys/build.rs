//! Finds liblightgraph and generates the raw bindings from its installed header with bindgen
//! (libclang from Debian's libclang-dev), so they can never drift from the C API.
//!
//! Where the library is found, in order:
//!  - `LIGHTGRAPH_DIR`: an install prefix holding `include/lightgraph.h` and `lib/liblightgraph.so`;
//!  - pkg-config (`lightgraph.pc`, e.g. through `PKG_CONFIG_PATH`).
use std::env;
use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-env-changed=LIGHTGRAPH_DIR");
    println!("cargo:rerun-if-env-changed=PKG_CONFIG_PATH");

    let include_dirs: Vec<PathBuf> = if let Ok(prefix) = env::var("LIGHTGRAPH_DIR") {
        let prefix = PathBuf::from(prefix);
        for lib in ["lib", "lib64"] {
            let dir = prefix.join(lib);
            if dir.is_dir() {
                println!("cargo:rustc-link-search=native={}", dir.display());
            }
        }
        println!("cargo:rustc-link-lib=dylib=lightgraph");
        vec![prefix.join("include")]
    } else {
        match pkg_config::Config::new().atleast_version("0.1").probe("lightgraph") {
            Ok(library) => library.include_paths,
            Err(error) => panic!(
                "liblightgraph not found: set LIGHTGRAPH_DIR to its install prefix or make \
                 `pkg-config lightgraph` find it (PKG_CONFIG_PATH): {error}"
            ),
        }
    };

    let header = include_dirs
        .iter()
        .map(|dir| dir.join("lightgraph.h"))
        .find(|path| path.is_file())
        .unwrap_or_else(|| panic!("lightgraph.h not found in {include_dirs:?}"));
    println!("cargo:rerun-if-changed={}", header.display());
    println!("cargo:include={}", header.parent().unwrap().display());

    let bindings = bindgen::Builder::default()
        .header(header.to_string_lossy())
        .allowlist_function("lg_.*")
        .allowlist_type("lg_.*")
        .allowlist_var("LG_.*")
        .default_macro_constant_type(bindgen::MacroTypeVariation::Signed)
        .derive_default(true)
        .layout_tests(true)
        .generate()
        .expect("bindgen could not parse lightgraph.h");
    let out = PathBuf::from(env::var("OUT_DIR").unwrap()).join("bindings.rs");
    bindings.write_to_file(&out).expect("cannot write the generated bindings");
}
