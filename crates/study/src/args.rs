//! The study's command line: which model, which parameter values, which sweeps.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};

/// `cargo lagrange study MODEL …`: the modes of a generated model at one point or over a sweep
/// of one or two parameters, its root locus, its stability chart and its frequency response,
/// written as CSV, JSON and plots (PNG and SVG).
#[derive(Clone, Debug, PartialEq, clap::Args)]
pub struct StudyArgs {
    /// The model, by its declared name (`SimplePendulum`).
    pub model: String,
    /// A parameter value, `NAME=VALUE` (repeatable; `--set m=1,l=2` sets several).
    #[arg(long = "set", value_name = "NAME=VALUE", value_delimiter = ',')]
    pub set: Vec<String>,
    /// A JSON file of parameter values, `{"m": 1.0, "l": 2.0}`, read before `--set`.
    #[arg(long, value_name = "FILE")]
    pub parameters: Option<PathBuf>,
    /// A swept parameter, `NAME=FROM:TO:COUNT` with COUNT values, evenly spaced (`:log` appended:
    /// geometrically). Once for a sweep, twice for a two-parameter stability chart (the first is
    /// the chart's horizontal axis).
    #[arg(long = "vary", value_name = "NAME=FROM:TO:COUNT[:log]")]
    pub vary: Vec<String>,
    /// Angular frequencies of the frequency response, `FROM:TO:COUNT` (geometric spacing), in
    /// radians per unit time; by default a decade either side of the modes' frequencies.
    #[arg(long, value_name = "FROM:TO:COUNT")]
    pub frequencies: Option<String>,
    /// Analyse only the `I`-th of `N` blocks of the points, `I/N`, writing its tables as
    /// Parquet parts that `cargo lagrange merge` joins; by default a Slurm job array's task
    /// (`SLURM_ARRAY_TASK_ID` of `SLURM_ARRAY_TASK_COUNT`) when run in one.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// The directory the results are written to (created if missing).
    #[arg(long, default_value = "study")]
    pub out: PathBuf,
}

impl StudyArgs {
    /// The command line these arguments are parsed from, after the subcommand (for a process
    /// that parses them again, such as the study's runner).
    pub fn to_arguments(&self) -> Vec<std::ffi::OsString> {
        let mut out: Vec<std::ffi::OsString> = vec![self.model.clone().into()];
        // `--flag=value` in one argument, so that a value starting with `-` stays a value.
        let mut pair = |flag: &str, value: std::ffi::OsString| {
            let mut argument = std::ffi::OsString::from(format!("{flag}="));
            argument.push(value);
            out.push(argument);
        };
        for assignment in &self.set {
            pair("--set", assignment.into());
        }
        if let Some(path) = &self.parameters {
            pair("--parameters", path.into());
        }
        for sweep in &self.vary {
            pair("--vary", sweep.into());
        }
        if let Some(frequencies) = &self.frequencies {
            pair("--frequencies", frequencies.into());
        }
        if let Some(shard) = &self.shard {
            pair("--shard", shard.into());
        }
        pair("--out", self.out.clone().into());
        out
    }
}

/// A swept parameter and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    /// The parameter's name.
    pub name: String,
    /// Its values, in order.
    pub values: Vec<f64>,
}

/// `FROM:TO:COUNT[:log|:lin]` as values; `geometric` is the spacing without a suffix.
pub fn parse_range(text: &str, geometric: bool) -> Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(':').collect();
    let geometric = match parts.get(3).copied() {
        None => geometric,
        Some("log") => true,
        Some("lin") => false,
        Some(other) => bail!("`{text}`: the spacing `{other}` is neither `lin` nor `log`"),
    };
    let (Some(from), Some(to), Some(count), true) = (parts.first(), parts.get(1), parts.get(2), parts.len() <= 4)
    else {
        bail!("`{text}` is not FROM:TO:COUNT")
    };
    let number = |part: &str, what: &str| -> Result<f64> {
        let value: f64 = part.trim().parse().with_context(|| format!("`{text}`: {what} `{part}` is not a number"))?;
        if !value.is_finite() {
            bail!("`{text}`: {what} `{part}` is not finite")
        }
        Ok(value)
    };
    let (from, to) = (number(from, "FROM")?, number(to, "TO")?);
    let count: usize =
        count.trim().parse().with_context(|| format!("`{text}`: COUNT `{count}` is not a whole number"))?;
    if count == 0 {
        bail!("`{text}`: COUNT must be at least 1")
    }
    if count > 1_000_000 {
        bail!("`{text}`: COUNT {count} is more than a million points")
    }
    if geometric && (from <= 0.0 || to <= 0.0) {
        bail!("`{text}`: a geometric range needs positive ends")
    }
    Ok((0..count)
        .map(|index| {
            let fraction = if count == 1 { 0.0 } else { index as f64 / (count - 1) as f64 };
            // Where `to / from` or `to − from` overflows (ends near the limits of `f64`), the
            // logarithms or the ends are weighted instead.
            let (ratio, width) = (to / from, to - from);
            if index == 0 {
                from
            } else if index + 1 == count {
                to
            } else if geometric && ratio.is_finite() {
                from * ratio.powf(fraction)
            } else if geometric {
                (from.ln() * (1.0 - fraction) + to.ln() * fraction).exp()
            } else if width.is_finite() {
                from + width * fraction
            } else {
                from * (1.0 - fraction) + to * fraction
            }
        })
        .collect())
}

/// `NAME=FROM:TO:COUNT[:log]` as a sweep.
pub fn parse_sweep(text: &str) -> Result<Sweep> {
    let Some((name, range)) = text.split_once('=') else { bail!("`--vary {text}` is not NAME=FROM:TO:COUNT") };
    Ok(Sweep {
        name: name.trim().to_string(),
        values: parse_range(range, false).with_context(|| format!("`--vary {text}`"))?,
    })
}

/// `NAME=VALUE` as a pair.
pub fn parse_assignment(text: &str) -> Result<(String, f64)> {
    parse_flag_assignment("--set", text)
}

/// `NAME=VALUE` given to the option `flag` (which the errors name) as the name and a finite
/// number.
///
/// # Errors
///
/// When there is no `=`, or the value is not a finite number.
pub fn parse_flag_assignment(flag: &str, text: &str) -> Result<(String, f64)> {
    let Some((name, value)) = text.split_once('=') else { bail!("`{flag} {text}` is not NAME=VALUE") };
    let number: f64 = value.trim().parse().with_context(|| format!("`{flag} {text}`: `{value}` is not a number"))?;
    if !number.is_finite() {
        bail!("`{flag} {text}`: `{value}` is not finite")
    }
    Ok((name.trim().to_string(), number))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ends near the limits of `f64` give finite values in order, linear or geometric.
    #[test]
    fn ranges_between_extreme_ends_are_finite() {
        assert_eq!(parse_range("-1e308:1e308:3", false).unwrap(), [-1e308, 0.0, 1e308]);
        let decades = parse_range("1e-300:1e300:3", true).unwrap();
        assert_eq!(decades[0], 1e-300);
        assert!((decades[1] - 1.0).abs() < 1e-12, "{decades:?}");
        assert_eq!(decades[2], 1e300);
    }

    #[test]
    fn ranges_include_both_ends() {
        assert_eq!(parse_range("0:1:5", false).unwrap(), [0.0, 0.25, 0.5, 0.75, 1.0]);
        let decades = parse_range("0.1:10:3", true).unwrap();
        assert!((decades[1] - 1.0).abs() < 1e-15 && decades[2] == 10.0, "{decades:?}");
        assert_eq!(parse_range("2:3:1", false).unwrap(), [2.0]);
        assert_eq!(parse_range("1:100:3:log", false).unwrap()[2], 100.0);
    }

    #[test]
    fn malformed_ranges_and_assignments_are_errors() {
        for bad in ["0:1", "0:1:0", "a:1:2", "0:inf:3", "0:1:3:cubic", "0:1:2:log:x"] {
            assert!(parse_range(bad, false).is_err(), "{bad}");
        }
        assert!(parse_range("0:1:3", true).is_err(), "geometric from zero");
        assert!(parse_sweep("r").is_err());
        assert!(parse_assignment("k=forty").is_err());
        assert_eq!(parse_assignment(" k = 40 ").unwrap(), ("k".to_string(), 40.0));
    }
}
