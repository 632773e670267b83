//! Build script: embeds rpaths to the native libraries (see scripts/build_rpath.rs).
include!("../scripts/build_rpath.rs");

fn main() {
    emit_rpaths(false);
}
