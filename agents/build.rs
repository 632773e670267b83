//! Build script: embeds rpaths to the native libraries (see scripts/build_rpath.rs).
include!("../scripts/build_rpath.rs");

fn main() {
    // libtorch only with the `torch` feature (the Python extension builds without it).
    emit_rpaths(std::env::var_os("CARGO_FEATURE_TORCH").is_some());
}
