//! With the `mujoco` feature: embeds the MuJoCo library folder (`MUJOCO_DYNAMIC_LINK_DIR`, the
//! variable mujoco-rs links from) as an rpath, so that `cargo run`, `cargo test` and the built
//! binaries find `libmujoco.so.3.17.0` without LD_LIBRARY_PATH, and passes the folder on to
//! dependents as `DEP_CINDER_MUJOCO_LIB_DIR` (Cargo's `links` metadata), whose own build scripts
//! can embed the same rpath: an rpath set here reaches only this package's binaries.
//!
//! Without the feature nothing is linked and no variable is read.
fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_none() {
        return;
    }
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
        println!("cargo::metadata=lib_dir={dir}");
    }
}
