//! `bainum --out DIR [--points N]`: the linear stability and damping-design report of Bainum
//! et al.'s rotating station–cable–counterweight.
//!
//! Prints the equilibrium, the coefficients (derived against the paper's printed Appendix), the
//! roots and time constants of both nominal cases and their Routh–Hurwitz verdict, and writes
//! `bainum.json`, `damping_study.csv` and one SVG plot per case into DIR, and the equilibrium's
//! Figs. 2 and 3 (`fig2_*`, `fig3_*`). Run it as
//! `cargo xtask report bainum --out DIR`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use lagrange_reports::output::{files, report_json, text_report};
use lagrange_reports::{analyse, plot_studies, run_studies, studies_csv, Case, Station};
use lagrange_study::write_file;

/// The model the report runs on: the code `cargo xtask generate` derived from the energies of
/// `models/src/station.rs`. (`lagrange_reports::Reference`, the hand-written equations of the
/// reference document, is the independent oracle its tests compare with.)
const SOURCE: &str = "generated: lagrange_models::StationCableCounterweight (cargo xtask generate)";

/// The command line.
#[derive(clap::Parser)]
#[command(name = "bainum", about = "The Bainum station's stability and damping-design report")]
struct Arguments {
    /// The directory the report's files are written into (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Points per sweep.
    #[arg(long, default_value_t = 201, value_parser = clap::value_parser!(u64).range(2..))]
    points: u64,
}

fn main() -> Result<()> {
    let Arguments { out, points } = clap::Parser::parse();
    let points = points as usize;
    lagrange_study::create_directory(&out)?;

    let analyses = Case::ALL
        .iter()
        .map(|&case| Ok((case, analyse(&case.nominal()).with_context(|| format!("{} case", case.name()))?)))
        .collect::<Result<Vec<_>>>()?;

    let progress = lagrange_study::points_progress("damping study");
    let studies = run_studies::<Station>(points, &progress).context("damping study")?;

    print!("{}", text_report(SOURCE, &analyses, &studies));

    let json = report_json(SOURCE, &analyses, &studies).context("serialising the report")?;
    write_file(&out.join(files::JSON), json + "\n")?;
    write_file(&out.join(files::STUDY_CSV), studies_csv(&studies))?;
    let plots =
        [(Case::Symmetric, "Fig. 4", files::SYMMETRIC_PLOT), (Case::Nonsymmetric, "Fig. 5", files::NONSYMMETRIC_PLOT)];
    for (case, figure, name) in plots {
        let path = out.join(name);
        plot_studies(&studies, case, figure, &path).with_context(|| format!("cannot plot `{}`", path.display()))?;
    }
    let figures = lagrange_reports::equilibrium::figures(&out, points.min(101)).context("Figs. 2 and 3")?;
    println!(
        "\nFigs. 2 and 3: l_eq from {:.1} ft (k = 100 lb/ft) to {:.1} ft (k = 5000 lb/ft); the nominal {:.2} ft is held by k from {:.1} to {:.1} lb/ft over s = 0 … 64 deg/s",
        figures.length_against_stiffness[0].1,
        figures.length_against_stiffness[figures.length_against_stiffness.len() - 1].1,
        figures.nominal_length,
        figures.stiffness_against_spin[0].1,
        figures.stiffness_against_spin[figures.stiffness_against_spin.len() - 1].1
    );
    println!(
        "\nwrote {}, {}, {} and {}, and Figs. 2 and 3 (fig2_*, fig3_*: CSV, PNG, SVG, and each sweep's study), in {}",
        files::JSON,
        files::STUDY_CSV,
        files::SYMMETRIC_PLOT,
        files::NONSYMMETRIC_PLOT,
        out.display()
    );
    Ok(())
}
