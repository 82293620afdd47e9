//! Inputs over time: a table of input values at given times, held or interpolated between them
//! ([`InputTable`]), for a simulation's [`crate::integrate::SimulationRequest::input_table`] or
//! any right-hand side (`|t, x| system.rhs(t, x, &table.at(t))`).

use crate::Error;

/// How an [`InputTable`] gives the inputs between its times.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Interpolation {
    /// Linearly between the two neighbouring rows (continuous; its rate jumps at each row).
    #[default]
    Linear,
    /// The row at or before the time, held until the next (a step at each row, where the
    /// table's value is the new row's).
    Step,
}

impl Interpolation {
    /// The interpolation's name on a command line: `linear` or `step`.
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Linear => "linear",
            Interpolation::Step => "step",
        }
    }
}

impl std::str::FromStr for Interpolation {
    type Err = Error;

    /// An interpolation by [`Interpolation::name`].
    fn from_str(name: &str) -> Result<Interpolation, Error> {
        match name {
            "linear" => Ok(Interpolation::Linear),
            "step" => Ok(Interpolation::Step),
            _ => Err(Error::InvalidArgument(format!("no interpolation `{name}`: choose linear or step"))),
        }
    }
}

impl std::fmt::Display for Interpolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Input values at increasing times, each row one value per input; before the first time the
/// first row holds, after the last the last.
///
/// ```
/// use lagrange_runtime::inputs::{InputTable, Interpolation};
/// // A force that ramps from 0 to 2 over a second, then holds.
/// let ramp = InputTable::new(vec![0.0, 1.0], vec![vec![0.0], vec![2.0]], Interpolation::Linear)?;
/// assert_eq!(ramp.at(0.25), vec![0.5]);
/// assert_eq!(ramp.at(5.0), vec![2.0]);
/// // A step of 2 at t = 1.
/// let step = InputTable::new(vec![0.0, 1.0], vec![vec![0.0], vec![2.0]], Interpolation::Step)?;
/// assert_eq!((step.at(0.999), step.at(1.0)), (vec![0.0], vec![2.0]));
/// # Ok::<(), lagrange_runtime::Error>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct InputTable {
    times: Vec<f64>,
    rows: Vec<Vec<f64>>,
    interpolation: Interpolation,
}

impl InputTable {
    /// A table of `rows` (one value per input each) at `times`.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidArgument`] if there are no rows, the counts of times and rows differ,
    /// the rows differ in length, or the times do not increase strictly; [`Error::NonFinite`]
    /// for a time or value that is NaN or infinite.
    pub fn new(times: Vec<f64>, rows: Vec<Vec<f64>>, interpolation: Interpolation) -> Result<InputTable, Error> {
        if times.is_empty() {
            return Err(Error::InvalidArgument("an input table needs at least one row".to_owned()));
        }
        if times.len() != rows.len() {
            return Err(Error::InvalidArgument(format!(
                "an input table has {} times but {} rows",
                times.len(),
                rows.len()
            )));
        }
        let width = rows[0].len();
        if let Some(row) = rows.iter().position(|row| row.len() != width) {
            return Err(Error::InvalidArgument(format!(
                "row {} of the input table has {} values, the first has {width}",
                row + 1,
                rows[row].len()
            )));
        }
        crate::linear::check_finite(times.iter(), "a time of the input table")?;
        crate::linear::check_finite(rows.iter().flatten(), "a value of the input table")?;
        if let Some(pair) = times.windows(2).find(|pair| pair[1] <= pair[0]) {
            return Err(Error::InvalidArgument(format!(
                "the times of an input table must increase, but {} follows {}",
                pair[1], pair[0]
            )));
        }
        Ok(InputTable { times, rows, interpolation })
    }

    /// The number of inputs (the length of each row).
    pub fn width(&self) -> usize {
        self.rows[0].len()
    }

    /// The table with each input's column multiplied by its entry of `scales` (an ensemble's
    /// input scales); a missing entry leaves its column.
    pub fn scaled(&self, scales: &[f64]) -> InputTable {
        let rows = self
            .rows
            .iter()
            .map(|row| {
                row.iter().enumerate().map(|(index, value)| value * scales.get(index).copied().unwrap_or(1.0)).collect()
            })
            .collect();
        InputTable { times: self.times.clone(), rows, interpolation: self.interpolation }
    }

    /// The table's times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Its interpolation.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// The inputs at `t`.
    pub fn at(&self, t: f64) -> Vec<f64> {
        let mut values = vec![0.0; self.width()];
        self.fill(t, None, &mut values);
        values
    }

    /// The inputs at `t` into `values`, as on the interval that starts at `segment_start` when
    /// one is given: at the end of an interval of a step table, the interval's own row (its
    /// limit from the left) rather than the next one's.
    pub(crate) fn fill(&self, t: f64, segment_start: Option<f64>, values: &mut [f64]) {
        // The last row at or before `t` (or before `segment_start`, which decides the interval).
        let key = segment_start.unwrap_or(t);
        let row = self.times.partition_point(|&time| time <= key);
        if row == 0 {
            values.copy_from_slice(&self.rows[0]);
            return;
        }
        let row = row - 1;
        match self.interpolation {
            Interpolation::Step => values.copy_from_slice(&self.rows[row]),
            Interpolation::Linear if row + 1 == self.times.len() => values.copy_from_slice(&self.rows[row]),
            Interpolation::Linear => {
                let (t0, t1) = (self.times[row], self.times[row + 1]);
                let fraction = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
                for (value, (low, high)) in values.iter_mut().zip(self.rows[row].iter().zip(&self.rows[row + 1])) {
                    *value = low + fraction * (high - low);
                }
            }
        }
    }

    /// The table's times strictly inside `(start, end)`, where an integration stops and starts
    /// again (a step in the inputs, or in their rate).
    pub(crate) fn breakpoints(&self, start: f64, end: f64) -> impl Iterator<Item = f64> + '_ {
        self.times.iter().copied().filter(move |&time| start < time && time < end)
    }
}
