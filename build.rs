//! The web page in `static/` is built into the binary (`src/web.rs`, rust-embed), and the compiler
//! tracks the files embedded, not the folder: this reruns the build when a file is added to it or
//! removed from it too.
fn main() {
    println!("cargo:rerun-if-changed=static");
}
