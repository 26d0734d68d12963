//! The rpath to the MuJoCo library cinder was built against (set only with its `mujoco`
//! feature), so that the binaries run without LD_LIBRARY_PATH.
fn main() {
    if let Ok(dir) = std::env::var("DEP_CINDER_MUJOCO_LIB_DIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
    }
}
