//! The pitch stability chart of a rigid satellite in an elliptic orbit: the largest Floquet
//! multiplier of the pitch linearised about θ = 0 (the orbit's forcing left out) over the
//! inertia ratio K = (A − C)/B and the eccentricity e, from the generated
//! `EllipticPitchSatellite` through the general two-parameter study (`lagrange_study::run`,
//! a Floquet chart for a model with periodic coefficients, its boundary bisected).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;
use lagrange_models::EllipticPitchSatellite;
use lagrange_study::{run, Study, StudyArgs};

/// The chart over `K = 0 … k_last` and `e = 0 … e_last` in steps of 0.01, at the orbit rate
/// n = 1, written by the study into `out` (`stability.csv`, `boundary.csv`, `stability.png`,
/// `stability.svg` and the modes).
///
/// # Errors
///
/// As the study.
pub fn chart(k_last: f64, e_last: f64, out: &Path) -> Result<Study> {
    let steps = |last: f64| (last / 0.01).round() as usize + 1;
    run::<EllipticPitchSatellite>(&StudyArgs {
        model: "EllipticPitchSatellite".into(),
        set: vec!["n=1".into()],
        parameters: None,
        vary: vec![format!("k=0:{k_last}:{}", steps(k_last)), format!("e=0:{e_last}:{}", steps(e_last))],
        frequencies: None,
        shard: None,
        out: out.to_path_buf(),
    })
}

/// `K,e,max_multiplier,stable` rows of the chart's points.
pub fn csv(study: &Study) -> String {
    let mut out = String::from("K,e,max_multiplier,stable\n");
    for point in &study.points {
        if let Ok(analysed) = &point.outcome {
            let multiplier = analysed.largest_multiplier.unwrap_or(f64::NAN);
            // Writing to a String cannot fail.
            let _ = writeln!(out, "{},{},{multiplier:.12},{}", point.values[0], point.values[1], analysed.stable);
        }
    }
    out
}
