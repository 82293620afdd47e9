//! `pitch_stability --out DIR`: the (K, e) stability chart of a rigid satellite's pitch in an
//! elliptic orbit. Writes `pitch_stability.csv` (`K,e,max_multiplier,stable` on K = 0, 0.01, …,
//! 1 and e = 0, 0.01, …, 0.5) and the chart as PNG and SVG. Run it as
//! `cargo xtask report pitch-stability --out DIR`.

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use lagrange_reports::pitch_stability::{chart, csv, grid, plot};
use std::io::IsTerminal;

const USAGE: &str = "usage: pitch_stability --out DIR";

fn main() -> Result<()> {
    let out = lagrange_reports::out_directory_argument(USAGE)?;
    let progress = if std::io::stderr().is_terminal() {
        ProgressBar::new(0).with_style(
            ProgressStyle::with_template("pitch stability {bar:40} {pos}/{len} points")
                .context("progress bar template")?,
        )
    } else {
        ProgressBar::hidden()
    };
    let (k_step, e_step) = (0.01, 0.01);
    let points = chart(&grid(k_step, 1.0), &grid(e_step, 0.5), &progress)?;
    progress.finish_and_clear();
    let path = out.join("pitch_stability.csv");
    std::fs::write(&path, csv(&points))
        .with_context(|| format!("cannot write `{}`", path.display()))?;
    plot(&points, (k_step, e_step), &out)?;
    let unstable = points.iter().filter(|point| !point.stable).count();
    println!(
        "{} points, {unstable} unstable; wrote pitch_stability.csv, .svg and .png into {}",
        points.len(),
        out.display()
    );
    Ok(())
}
