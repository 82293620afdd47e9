//! Fixed-width text tables for the human-readable reports: a title, column headers, rows of
//! cells already formatted as text, each column as wide as its widest entry.

use std::fmt;
use std::ops::Range;

/// Where a column's entries sit in its width: labels on the left, numbers on the right.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    /// Padded on the right.
    Left,
    /// Padded on the left, so that numbers with the same decimals line up.
    Right,
}

/// A fixed-width text table, built column by column and then row by row:
///
/// ```
/// use lagrange_study::TextTable;
///
/// let mut table = TextTable::new().title("Modes").indent(2).left("mode").right("ω, rad/s");
/// table.row(["pitch", "1.5"]);
/// table.row(["roll", "12.25"]);
/// assert_eq!(
///     table.to_string(),
///     "Modes\n  mode   ω, rad/s\n  pitch       1.5\n  roll      12.25\n"
/// );
/// ```
///
/// Each column is as wide as its widest header or cell, counted in characters but for
/// combining marks (right for the Latin, Greek and mathematical symbols of the reports; there
/// are no double-width ones).
/// The table's text is its [`Display`](fmt::Display): the title, the group labels (when a group
/// has one), the headers and the rows, one line each. Columns are separated by
/// [`gap`](Self::gap) spaces, or by ` │ ` between
/// [groups](Self::group). Every line ends in `\n` and has no trailing spaces; the title is not
/// indented.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TextTable {
    title: Option<String>,
    indent: usize,
    gap: usize,
    columns: Vec<(String, Align)>,
    /// Labels over runs of consecutive columns, with the number of columns each spans.
    groups: Vec<(String, usize)>,
    /// The rows; `None` is a blank line.
    rows: Vec<Option<Vec<String>>>,
}

impl Default for TextTable {
    fn default() -> Self {
        Self::new()
    }
}

/// The rule between two groups of columns.
const GROUP_RULE: &str = " │ ";

impl TextTable {
    /// An empty table: no title, no indent, columns two spaces apart.
    pub fn new() -> Self {
        Self { title: None, indent: 0, gap: 2, columns: Vec::new(), groups: Vec::new(), rows: Vec::new() }
    }

    /// The line printed above the table.
    #[must_use]
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// The spaces before every line but the title's.
    #[must_use]
    pub fn indent(mut self, spaces: usize) -> Self {
        self.indent = spaces;
        self
    }

    /// The spaces between two columns of one group.
    #[must_use]
    pub fn gap(mut self, spaces: usize) -> Self {
        self.gap = spaces;
        self
    }

    /// A column with this header and alignment, after the others.
    #[must_use]
    pub fn column(mut self, header: impl Into<String>, align: Align) -> Self {
        self.columns.push((header.into(), align));
        self
    }

    /// A left-aligned column (for labels).
    #[must_use]
    pub fn left(self, header: impl Into<String>) -> Self {
        self.column(header, Align::Left)
    }

    /// A right-aligned column (for numbers).
    #[must_use]
    pub fn right(self, header: impl Into<String>) -> Self {
        self.column(header, Align::Right)
    }

    /// Groups the next `span` columns (after those of the groups before) under `label`, printed
    /// on a line above the headers; groups are separated by a vertical rule. Columns after the
    /// last group form one more, unlabelled group.
    #[must_use]
    pub fn group(mut self, label: impl Into<String>, span: usize) -> Self {
        self.groups.push((label.into(), span));
        self
    }

    /// Appends a row. Missing cells at its end are empty.
    ///
    /// # Panics
    ///
    /// When the row has more cells than the table has columns.
    pub fn row<Cell: Into<String>>(&mut self, cells: impl IntoIterator<Item = Cell>) {
        let cells: Vec<String> = cells.into_iter().map(Into::into).collect();
        assert!(
            cells.len() <= self.columns.len(),
            "a row of {} cells in a table of {} columns",
            cells.len(),
            self.columns.len()
        );
        self.rows.push(Some(cells));
    }

    /// Appends a blank line (between blocks of rows).
    pub fn blank(&mut self) {
        self.rows.push(None);
    }

    /// The groups as ranges of column indices, covering every column.
    fn group_ranges(&self) -> Vec<(&str, Range<usize>)> {
        let mut ranges = Vec::new();
        let mut start = 0;
        for (label, span) in &self.groups {
            let end = (start + span).min(self.columns.len());
            ranges.push((label.as_str(), start..end));
            start = end;
        }
        if start < self.columns.len() || ranges.is_empty() {
            ranges.push(("", start..self.columns.len()));
        }
        ranges
    }

    /// Each column's width: its widest entry, widened where a group's label is wider than the
    /// group's columns.
    fn widths(&self, groups: &[(&str, Range<usize>)]) -> Vec<usize> {
        let mut widths: Vec<usize> = self.columns.iter().map(|(header, _)| width(header)).collect();
        for cells in self.rows.iter().flatten() {
            for (column, cell) in cells.iter().enumerate() {
                widths[column] = widths[column].max(width(cell));
            }
        }
        for (label, range) in groups {
            let inner = self.span_width(&widths, range.clone());
            if let Some(last) = range.clone().last() {
                widths[last] += width(label).saturating_sub(inner);
            }
        }
        widths
    }

    /// The width of a run of columns of one group, with the gaps between them.
    fn span_width(&self, widths: &[usize], range: Range<usize>) -> usize {
        let columns = range.len();
        widths[range].iter().sum::<usize>() + self.gap * columns.saturating_sub(1)
    }

    /// One line of the table: `cell(column)` for each column, padded to the column's width on
    /// the side of its alignment.
    fn line<'a>(
        &self,
        out: &mut fmt::Formatter<'_>,
        groups: &[(&str, Range<usize>)],
        widths: &[usize],
        cell: impl Fn(usize) -> &'a str,
    ) -> fmt::Result {
        let mut text = " ".repeat(self.indent);
        for (index, (_, range)) in groups.iter().enumerate() {
            if index > 0 {
                text.push_str(GROUP_RULE);
            }
            for column in range.clone() {
                if column > range.start {
                    text.push_str(&" ".repeat(self.gap));
                }
                pad(&mut text, cell(column), widths[column], self.columns[column].1);
            }
        }
        writeln!(out, "{}", text.trim_end())
    }
}

/// The width of `text` in characters, not counting combining marks, which sit on the character
/// before them (the bar of `ρ̄1`, the arrow of a vector).
fn width(text: &str) -> usize {
    let combining = |c: &char| matches!(c, '\u{0300}'..='\u{036F}' | '\u{20D0}'..='\u{20FF}');
    text.chars().filter(|c| !combining(c)).count()
}

/// Appends `text` to `line`, padded to `width` on the side `align` says.
fn pad(line: &mut String, text: &str, width: usize, align: Align) {
    let padding = " ".repeat(width.saturating_sub(self::width(text)));
    match align {
        Align::Left => {
            line.push_str(text);
            line.push_str(&padding);
        }
        Align::Right => {
            line.push_str(&padding);
            line.push_str(text);
        }
    }
}

impl fmt::Display for TextTable {
    fn fmt(&self, out: &mut fmt::Formatter<'_>) -> fmt::Result {
        let groups = self.group_ranges();
        let widths = self.widths(&groups);
        if let Some(title) = &self.title {
            writeln!(out, "{title}")?;
        }
        if groups.iter().any(|(label, _)| !label.is_empty()) {
            // Each label starts its group, as wide as the group's columns.
            let mut text = " ".repeat(self.indent);
            for (index, (label, range)) in groups.iter().enumerate() {
                if index > 0 {
                    text.push_str(GROUP_RULE);
                }
                pad(&mut text, label, self.span_width(&widths, range.clone()), Align::Left);
            }
            writeln!(out, "{}", text.trim_end())?;
        }
        self.line(out, &groups, &widths, |column| &self.columns[column].0)?;
        for row in &self.rows {
            match row {
                Some(cells) => {
                    self.line(out, &groups, &widths, |column| cells.get(column).map_or("", String::as_str))?
                }
                None => writeln!(out)?,
            }
        }
        Ok(())
    }
}
