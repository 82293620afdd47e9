//! `etkin --conventions consistent|paper --out DIR`: the pitch-plane report of Etkin's
//! articulated gravity-oriented satellite.
//!
//! Prints the coefficients and a Table I-like table of the modes (period, damping ratio and
//! orbits to half amplitude of each mode family) over the paper's grid of b/a and r, the
//! resonances of the response to orbit ellipticity, and the numbers behind the statements of
//! the paper's text; writes `etkin_modes.csv`, `etkin.json` and four SVG plots (the analogues of
//! Figs. 3.2–3.5) into DIR. Run it as `cargo xtask report etkin --conventions consistent --out DIR`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use lagrange_reports::etkin::output::{files, report_json, text_report, Report};
use lagrange_reports::etkin::{
    anchors, find_resonances, modes_csv, plot_damping, plot_response, run_damping_sweeps, run_response_sweep,
    run_table, table_i, Convention, ModePlot, ResponsePlot, Satellite,
};
use lagrange_reports::numerics::analysis;
use lagrange_study::write_file;

/// The model the report runs on: the code `cargo xtask generate` derived from the energies of
/// `EtkinSatellite` in `models/src/etkin.rs`. (`lagrange_reports::etkin::Reference`, the
/// reference document's equations by hand, is the oracle its tests compare with.)
type Model = Satellite;

const SOURCE: &str = "generated: lagrange_models::EtkinSatellite (cargo xtask generate)";

/// The command line.
#[derive(clap::Parser)]
#[command(name = "etkin", about = "The pitch-plane report of Etkin's articulated satellite")]
struct Arguments {
    /// The numbers computed: the consistent model's, or the paper's conventions (§10).
    #[arg(long, value_enum, default_value = "consistent")]
    conventions: Convention,
    /// The directory the report's files are written into (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

fn main() -> Result<()> {
    let Arguments { conventions: convention, out } = clap::Parser::parse();
    lagrange_study::create_directory(&out)?;

    let progress = lagrange_study::points_progress("etkin");
    let table = run_table::<Model>(convention, &progress).context("Table I grid")?;
    let sweeps = run_damping_sweeps::<Model>(convention, &progress).context("damping sweeps")?;
    let response = run_response_sweep::<Model>(convention, &progress).context("response sweep")?;
    progress.finish_and_clear();
    let resonances = find_resonances::<Model>(convention, &response).context("resonances")?;
    let anchors = anchors::<Model>(convention).context("anchors")?;

    let model = table_i(1.0, 0.0);
    let report = Report {
        source: SOURCE,
        convention,
        coefficients: analysis(&model).coefficients,
        characteristic_polynomial: analysis(&model).characteristic_polynomial,
        table: &table,
        sweeps: &sweeps,
        response: &response,
        resonances: &resonances,
        anchors: &anchors,
    };
    print!("{}", text_report(&report));

    let json = report_json(&report).context("serialising the report")?;
    write_file(&out.join(files::JSON), json + "\n")?;
    write_file(&out.join(files::MODES_CSV), modes_csv(&table))?;
    for (quantity, name) in
        [(ModePlot::OrbitsToHalf, files::HALF_AMPLITUDE_PLOT), (ModePlot::Period, files::PERIOD_PLOT)]
    {
        let path = out.join(name);
        plot_damping(&sweeps, quantity, convention, &path)
            .with_context(|| format!("cannot plot `{}`", path.display()))?;
    }
    for (amplitude, name) in [(ResponsePlot::Theta, files::THETA_PLOT), (ResponsePlot::Alpha, files::ALPHA_PLOT)] {
        let path = out.join(name);
        plot_response(&response, &resonances, amplitude, convention, &path)
            .with_context(|| format!("cannot plot `{}`", path.display()))?;
    }
    println!(
        "\nwrote {}, {}, {}, {}, {} and {} in {}",
        files::MODES_CSV,
        files::JSON,
        files::HALF_AMPLITUDE_PLOT,
        files::PERIOD_PLOT,
        files::THETA_PLOT,
        files::ALPHA_PLOT,
        out.display()
    );
    Ok(())
}
