//! Finds liblightgraph and generates the raw bindings from its header with bindgen (libclang
//! from Debian's libclang-dev), so they can never drift from the C API.
//!
//! Where the library comes from, in order:
//!  - `LIGHTGRAPH_DIR`: an install prefix holding `include/lightgraph.h` and `lib/liblightgraph.so`;
//!  - pkg-config (`lightgraph.pc`, e.g. through `PKG_CONFIG_PATH`);
//!  - with the `bundled` feature (default): built from the source tree this crate sits in, through
//!    CMake (the Debian packages of scripts/install-deps.sh), and installed into `OUT_DIR`.
//!    `LIGHTGRAPH_BUNDLED=1` skips the first two. `cargo test` and `cargo run` find the bundled
//!    library by themselves (cargo puts `OUT_DIR` on the loader path); a binary run otherwise
//!    needs the directory exported as `DEP_LIGHTGRAPH_LIBDIR` on its run path or loader path.
use std::env;
use std::path::{Path, PathBuf};

/// A library found or built: where its header is, and the directory it is linked from.
struct Library {
    include_dirs: Vec<PathBuf>,
    lib_dir: Option<PathBuf>,
}

fn main() {
    for var in ["LIGHTGRAPH_DIR", "LIGHTGRAPH_BUNDLED", "PKG_CONFIG_PATH"] {
        println!("cargo:rerun-if-env-changed={var}");
    }
    let forced_bundle = env::var("LIGHTGRAPH_BUNDLED").map(|v| v == "1").unwrap_or(false);
    let library = if forced_bundle {
        bundled()
    } else if let Ok(prefix) = env::var("LIGHTGRAPH_DIR") {
        installed(PathBuf::from(prefix))
    } else {
        match pkg_config::Config::new().atleast_version("0.1").probe("lightgraph") {
            Ok(found) => Library { include_dirs: found.include_paths, lib_dir: found.link_paths.first().cloned() },
            Err(error) => {
                if cfg!(feature = "bundled") {
                    println!("cargo:warning=no installed liblightgraph ({error}); building it from the tree");
                    bundled()
                } else {
                    panic!(
                        "liblightgraph not found: set LIGHTGRAPH_DIR to its install prefix, make \
                         `pkg-config lightgraph` find it (PKG_CONFIG_PATH), or enable the `bundled` \
                         feature: {error}"
                    )
                }
            }
        }
    };
    if let Some(dir) = &library.lib_dir {
        println!("cargo:libdir={}", dir.display());
    }
    generate_bindings(&library.include_dirs);
}

fn installed(prefix: PathBuf) -> Library {
    let mut lib_dir = None;
    for lib in ["lib", "lib64"] {
        let dir = prefix.join(lib);
        if dir.is_dir() {
            println!("cargo:rustc-link-search=native={}", dir.display());
            lib_dir.get_or_insert(dir);
        }
    }
    println!("cargo:rustc-link-lib=dylib=lightgraph");
    Library { include_dirs: vec![prefix.join("include")], lib_dir }
}

#[cfg(feature = "bundled")]
fn bundled() -> Library {
    let manifest = PathBuf::from(env::var("CARGO_MANIFEST_DIR").unwrap());
    let tree = manifest.join("../../..");
    if !tree.join("CMakeLists.txt").is_file() || !tree.join("include/lightgraph.h").is_file() {
        panic!(
            "the `bundled` feature builds liblightgraph from the source tree around this crate, \
             and {} is not one: set LIGHTGRAPH_DIR or PKG_CONFIG_PATH to an installed library",
            tree.display()
        );
    }
    for part in ["CMakeLists.txt", "cmake", "include", "lib"] {
        println!("cargo:rerun-if-changed={}", tree.join(part).display());
    }
    // Release whatever cargo's profile: a debug build of the OpenVDB core renders many times slower.
    let prefix = cmake::Config::new(&tree)
        .profile("Release")
        .generator("Ninja")
        .define("LG_BUILD_TESTS", "OFF")
        .define("LG_BUILD_TOOLS", "OFF")
        .define("CMAKE_INSTALL_LIBDIR", "lib")
        .build();
    installed(prefix)
}

#[cfg(not(feature = "bundled"))]
fn bundled() -> Library {
    panic!("LIGHTGRAPH_BUNDLED=1 needs the `bundled` feature of lightgraph-sys")
}

fn generate_bindings(include_dirs: &[PathBuf]) {
    let header = include_dirs
        .iter()
        .map(|dir| dir.join("lightgraph.h"))
        .find(|path| path.is_file())
        .unwrap_or_else(|| panic!("lightgraph.h not found in {include_dirs:?}"));
    println!("cargo:rerun-if-changed={}", header.display());
    println!("cargo:include={}", header.parent().map(Path::display).unwrap());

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
