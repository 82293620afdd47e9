//! `etkin_eccentric --out DIR`: Etkin's articulated satellite (b/a = 5, r = 0.4, consistent
//! conventions) in Kepler orbits of eccentricity e = 0, 0.01, …, 0.30. Writes
//! `etkin_eccentric.csv` (`e,max_multiplier,theta_amplitude`) and plots. Run it as
//! `cargo xtask report etkin-eccentric --out DIR`.

use anyhow::Result;
use lagrange_reports::etkin_eccentric::{csv, plot, sweep};
use lagrange_study::write_file;

fn main() -> Result<()> {
    let out = lagrange_reports::out_directory_argument()?;
    let eccentricities: Vec<f64> = (0..=30).map(|k| k as f64 / 100.0).collect();
    let points = sweep(5.0, 0.4, &eccentricities)?;
    let path = out.join("etkin_eccentric.csv");
    write_file(&path, csv(&points))?;
    plot(&points, &out)?;
    println!("   e   max multiplier   |θ| amplitude (rad)   |θ|/e");
    for point in &points {
        let ratio = if point.e > 0.0 {
            format!("{:.4}", point.theta_amplitude / point.e)
        } else {
            "–".into()
        };
        println!(
            "{:5.2}   {:.9}      {:.6}             {ratio}",
            point.e, point.max_multiplier, point.theta_amplitude
        );
    }
    println!("wrote {}", path.display());
    Ok(())
}
