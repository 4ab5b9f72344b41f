//! Compiles `cpp/fcl_shim.cpp` against the system FCL (Debian's libfcl-dev), found with pkg-config.
//!
//! Without FCL the build fails with the command that installs it: the cross-validation must never
//! pass by skipping.

use std::process::exit;

fn main() {
    println!("cargo:rerun-if-changed=cpp/fcl_shim.cpp");
    println!("cargo:rerun-if-changed=build.rs");

    let fcl = match pkg_config::Config::new()
        .atleast_version("0.6")
        .probe("fcl")
    {
        Ok(lib) => lib,
        Err(e) => {
            eprintln!(
                "\nerror: mgp-tests needs FCL (the Flexible Collision Library) and libccd to \
                 cross-validate mgp's distances, and pkg-config could not find them:\n  {e}\n\n\
                 Install them with:\n\n    sudo apt-get install libfcl-dev pkg-config\n\n\
                 (Debian/Ubuntu; libfcl-dev brings libccd-dev, libeigen3-dev and liboctomap-dev.)\n"
            );
            exit(1);
        }
    };
    // libccd is FCL's GJK backend; its symbols are referenced from FCL's headers.
    if pkg_config::probe_library("ccd").is_err() {
        println!("cargo:rustc-link-lib=ccd");
    }

    let mut build = cc::Build::new();
    build
        .cpp(true)
        .file("cpp/fcl_shim.cpp")
        .flag_if_supported("-std=c++14");
    build.flag_if_supported("-Wno-deprecated-declarations");
    build.flag_if_supported("-Wno-ignored-attributes");
    for inc in &fcl.include_paths {
        build.include(inc);
    }
    build.compile("mgp_fcl_shim");
}
