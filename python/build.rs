//! Build script: embeds rpaths to the native libraries (see scripts/build_rpath.rs), first
//! `$ORIGIN/../mujoco`: installed, the extension loads libmujoco from the `mujoco` wheel it depends
//! on (site-packages/mujoco beside site-packages/hrigym), so it needs nothing from the checkout.
include!("../scripts/build_rpath.rs");

fn main() {
    println!("cargo::rustc-link-arg=-Wl,-rpath,$ORIGIN/../mujoco");
    emit_rpaths(false);
}
