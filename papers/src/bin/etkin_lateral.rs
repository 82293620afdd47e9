//! `etkin_lateral --out DIR`: the roll–yaw modes of Etkin's articulated satellite in three
//! dimensions, at r = 0.4 over b/a = 1, 1.5, …, 10. Writes `etkin_lateral.csv`
//! (`b_over_a,mode,frequency,damping_ratio`, frequency in units of the orbit rate) and a plot.
//! Run it as `cargo xtask report etkin-lateral --out DIR`.

use anyhow::Result;
use lagrange_reports::etkin_lateral::{csv, plot, sweep};
use lagrange_study::{write_file, TextTable};

fn main() -> Result<()> {
    let out = lagrange_reports::out_directory_argument()?;
    let ratios: Vec<f64> = (2..=20).map(|k| k as f64 / 2.0).collect();
    let rows = sweep(&ratios, 0.4)?;
    let path = out.join("etkin_lateral.csv");
    write_file(&path, csv(&rows))?;
    plot(&rows, &out)?;
    let mut table = TextTable::new().right("b/a").right("mode").right("ω/n").right("ζ");
    for row in rows.iter().filter(|row| row.b_over_a == 5.0 || row.b_over_a == 1.0 || row.b_over_a == 10.0) {
        table.row([
            format!("{:.1}", row.b_over_a),
            row.mode.to_string(),
            format!("{:.9}", row.frequency),
            format!("{:.3e}", row.damping_ratio),
        ]);
    }
    print!("{table}");
    println!("wrote {}", path.display());
    Ok(())
}
