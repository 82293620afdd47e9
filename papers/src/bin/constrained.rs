//! `constrained --out DIR`: the constrained systems' report. Writes `constrained.json` into
//! DIR and prints a summary. Run it as `cargo xtask report constrained --out DIR`.

use anyhow::Result;
use lagrange_study::{write_file, TextTable};

fn main() -> Result<()> {
    let out = lagrange_reports::out_directory_argument()?;
    let report = lagrange_reports::constrained::report()?;
    let path = out.join("constrained.json");
    write_file(&path, serde_json::to_string_pretty(&report)? + "\n")?;
    let disc = &report.rolling_disc;
    println!(
        "rolling disc (r = {} m, m = {} kg): upright rolling stable above {:.9} rad/s",
        disc.radius, disc.mass, disc.critical_spin_rate
    );
    let mut table = TextTable::new().indent(2).right("spin, rad/s").left("non-zero eigenvalues");
    for (spin, values) in &disc.eigenvalues {
        let shown: Vec<String> = values.iter().map(|[re, im]| format!("{re:.9} {im:+.9}i")).collect();
        table.row([spin.clone(), shown.join(", ")]);
    }
    print!("{table}");
    let bar = &report.four_bar;
    println!(
        "four-bar: equilibrium crank angle {:.9} rad, frequency {:.9} rad/s",
        bar.equilibrium_crank_angle, bar.frequency
    );
    println!("Cartesian pendulum: frequency {:.9} rad/s", report.cartesian_pendulum.frequency);
    println!("wrote {}", path.display());
    Ok(())
}
