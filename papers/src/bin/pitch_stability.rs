//! `pitch_stability --out DIR`: the (K, e) stability chart of a rigid satellite's pitch in an
//! elliptic orbit. Writes `pitch_stability.csv` (`K,e,max_multiplier,stable` on K = 0, 0.01, …,
//! 1 and e = 0, 0.01, …, 0.5) and the general study's chart (`stability.png`, `stability.svg`,
//! the bisected `boundary.csv`). Run it as `cargo xtask report pitch-stability --out DIR`.

use anyhow::Result;
use lagrange_reports::pitch_stability::{chart, csv};
use lagrange_study::write_file;

fn main() -> Result<()> {
    let out = lagrange_reports::out_directory_argument()?;
    let study = chart(1.0, 0.5, &out)?;
    write_file(&out.join("pitch_stability.csv"), csv(&study))?;
    let unstable =
        study.points.iter().filter(|point| point.outcome.as_ref().is_ok_and(|analysed| !analysed.stable)).count();
    println!(
        "{} points, {unstable} unstable; wrote pitch_stability.csv and the study's stability chart into {}",
        study.points.len(),
        out.display()
    );
    Ok(())
}
