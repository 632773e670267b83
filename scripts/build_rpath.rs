// Shared by the crates' build scripts (`include!`d): embeds an rpath to libmujoco and libtorch in every
// binary, test and example of the including crate, so none of them needs LD_LIBRARY_PATH.
// The folders come from `.cargo/config.toml` ([env]), which scripts/setup.sh fills.

/// Emits `-Wl,-rpath,DIR` for each native library folder that is configured.
fn emit_rpaths(torch: bool) {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    println!("cargo::rerun-if-env-changed=LIBTORCH");
    if let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
    }
    if torch && let Ok(dir) = std::env::var("LIBTORCH") {
        println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}/lib");
    }
}
