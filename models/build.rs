//! Rebuilds this crate whenever generated code changes, including when a file that was
//! missing appears (the `model!` macro can only track files that exist).

fn main() {
    println!("cargo:rerun-if-changed=../generated");
}
