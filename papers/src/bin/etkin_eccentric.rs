//! `etkin_eccentric --out DIR`: Etkin's articulated satellite (b/a = 5, r = 0.4, consistent
//! conventions) in Kepler orbits of eccentricity e = 0, 0.01, …, 0.30. Writes
//! `etkin_eccentric.csv` (`e,max_multiplier,theta_amplitude`) and plots. Run it as
//! `cargo xtask report etkin-eccentric --out DIR`.

use anyhow::Result;
use lagrange_reports::etkin_eccentric::{csv, plot, sweep};
use lagrange_study::{write_file, TextTable};

fn main() -> Result<()> {
    let out = lagrange_reports::out_directory_argument()?;
    let eccentricities: Vec<f64> = (0..=30).map(|k| k as f64 / 100.0).collect();
    let points = sweep(5.0, 0.4, &eccentricities)?;
    let path = out.join("etkin_eccentric.csv");
    write_file(&path, csv(&points))?;
    plot(&points, &out)?;
    let mut table = TextTable::new().right("e").right("max multiplier").right("|θ| amplitude (rad)").right("|θ|/e");
    for point in &points {
        let ratio = if point.e > 0.0 { format!("{:.4}", point.theta_amplitude / point.e) } else { "–".into() };
        table.row([
            format!("{:.2}", point.e),
            format!("{:.9}", point.max_multiplier),
            format!("{:.6}", point.theta_amplitude),
            ratio,
        ]);
    }
    print!("{table}");
    println!("wrote {}", path.display());
    Ok(())
}
