//! `robe_kane --gravity paper|potential --cases FILE`: the derivatives `dy/dt` of Robe & Kane's
//! elastic satellite at the cases of FILE (the format of `robe-kane-vectors.json`), printed on
//! stdout as `{"cases": [{"name": …, "derivative": [18 numbers]}]}`.
//!
//! Run it as `cargo xtask report robe-kane --gravity paper --cases FILE`. Errors go to stderr,
//! with a nonzero exit status.

fn main() {
    match lagrange_reports::robe_kane::output::run(std::env::args().skip(1)) {
        Ok(json) => println!("{json}"),
        Err(error) => {
            // `--help` on stdout with success, a usage error as clap reports it.
            if let Some(usage) = error.downcast_ref::<clap::Error>() {
                usage.exit();
            }
            eprintln!("robe_kane: {error:#}");
            std::process::exit(1);
        }
    }
}
