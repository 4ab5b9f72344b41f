//! Compiles `cpp/fcl_shim.cpp` against the system FCL (Debian's libfcl-dev), found with pkg-config.
//!
//! Compiles `cpp/ompl_shim.cpp` against the system OMPL (Debian's libompl-dev, pkg-config `ompl`),
//! the peer planner of `ptp-bench`.
//!
//! Without FCL or OMPL the build fails with the command that installs them: the cross-validation
//! and the peer benchmark must never pass by skipping.
//!
//! Compiles `cpp/coal_shim.cpp` against Coal 3 (the FCL successor; `pip install coal` ships its
//! headers and libraries under `site-packages/cmeel.prefix`) **only when Coal is found**, links it
//! into the `distance-bench` binary alone and sets `cfg(mgp_coal)`: Coal is an optional peer of
//! `distance-bench`, not a reference of any test.
//! The prefix comes from `MGP_COAL_PREFIX` (a directory with `include/coal/distance.h` and
//! `lib/libcoal.so`), else from `python3`'s site-packages (`cmeel.prefix`); `MGP_COAL_PREFIX=none`
//! turns the peer off.

use std::path::{Path, PathBuf};
use std::process::{Command, exit};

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

    build_ompl_shim(&fcl.include_paths);
    build_coal_shim(&fcl.include_paths);
}

/// The Coal prefix: `MGP_COAL_PREFIX`, or `cmeel.prefix` in python3's site-packages.
fn coal_prefix() -> Option<PathBuf> {
    println!("cargo:rerun-if-env-changed=MGP_COAL_PREFIX");
    let ok = |p: &Path| p.join("include/coal/distance.h").is_file() && p.join("lib").is_dir();
    if let Ok(p) = std::env::var("MGP_COAL_PREFIX") {
        let p = PathBuf::from(p);
        return ok(&p).then_some(p);
    }
    let out = Command::new("python3")
        .args([
            "-c",
            "import sysconfig; print(sysconfig.get_paths()['purelib'])",
        ])
        .output()
        .ok()?;
    let site = String::from_utf8(out.stdout).ok()?;
    let p = Path::new(site.trim()).join("cmeel.prefix");
    ok(&p).then_some(p)
}

/// The optional Coal peer (see the crate docs); Eigen comes from FCL's include paths.
fn build_coal_shim(fcl_include: &[PathBuf]) {
    println!("cargo:rerun-if-changed=cpp/coal_shim.cpp");
    println!("cargo:rustc-check-cfg=cfg(mgp_coal)");
    let Some(prefix) = coal_prefix() else {
        println!("cargo:warning=Coal not found: distance-bench runs without its Coal columns");
        return;
    };
    let lib = prefix.join("lib");
    let mut build = cc::Build::new();
    build
        .cpp(true)
        .file("cpp/coal_shim.cpp")
        .flag_if_supported("-std=c++17")
        .flag_if_supported("-Wno-deprecated-declarations")
        .flag_if_supported("-Wno-ignored-attributes")
        .include(prefix.join("include"));
    for inc in fcl_include {
        build.include(inc);
    }
    // Linked into distance-bench only (the archive by path, then Coal, with its run path): a
    // crate linking mgp-tests (the ffi tests do) must not need libcoal.so at run time.
    build.cargo_metadata(false);
    build.compile("mgp_coal_shim");
    let out = std::env::var("OUT_DIR").expect("OUT_DIR");
    for arg in [
        format!("{out}/libmgp_coal_shim.a"),
        format!("-L{}", lib.display()),
        "-lcoal".to_string(),
        "-lstdc++".to_string(),
        format!("-Wl,-rpath,{}", lib.display()),
    ] {
        println!("cargo:rustc-link-arg-bin=distance-bench={arg}");
    }
    println!("cargo:rustc-cfg=mgp_coal");
}

/// OMPL's pkg-config file names the Boost libraries by path, so their -dev packages must be
/// installed with it.
fn build_ompl_shim(fcl_include: &[std::path::PathBuf]) {
    println!("cargo:rerun-if-changed=cpp/ompl_shim.cpp");
    let ompl = match pkg_config::Config::new()
        .atleast_version("1.4")
        .probe("ompl")
    {
        Ok(lib) => lib,
        Err(e) => {
            eprintln!(
                "\nerror: mgp-tests needs OMPL (the Open Motion Planning Library) for the peer \
                 planner of ptp-bench, and pkg-config could not find it:\n  {e}\n\n\
                 Install it with:\n\n    sudo apt-get install libompl-dev \
                 libboost-serialization-dev libboost-filesystem-dev libboost-system-dev\n\n\
                 (Debian/Ubuntu; OMPL's pkg-config file names these Boost libraries by path.)\n"
            );
            exit(1);
        }
    };
    let mut build = cc::Build::new();
    build
        .cpp(true)
        .file("cpp/ompl_shim.cpp")
        .flag_if_supported("-std=c++17");
    build.flag_if_supported("-Wno-deprecated-declarations");
    build.flag_if_supported("-Wno-ignored-attributes");
    for inc in ompl.include_paths.iter().chain(fcl_include) {
        build.include(inc);
    }
    build.compile("mgp_ompl_shim");
}
