//! Tables as Parquet, for pandas, Polars and DuckDB: every CSV table a study or simulation
//! writes is also written as `NAME.parquet`, its columns typed from the CSV's text (a column of
//! numbers and empty cells is a nullable `DOUBLE`, any other a nullable UTF-8 string), with
//! the model, its fingerprint and the command line in the file's key-value metadata. Numbers
//! are the CSV's exactly: the CSV prints each `f64` as the shortest text that reads back to it.
//!
//! Without the crate's `parquet` feature, [`write_table`] writes nothing.

use std::path::Path;

use anyhow::{Context, Result};

/// A table's cell.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    /// A number.
    Number(f64),
    /// Text.
    Text(String),
    /// An empty cell.
    Missing,
}

impl Cell {
    /// The cell as the CSV writes it: a number as the shortest text that reads back to it.
    pub fn to_csv(&self) -> String {
        match self {
            Cell::Number(value) => value.to_string(),
            Cell::Text(text) => text_field(text),
            Cell::Missing => String::new(),
        }
    }
}

/// Text as a CSV field: quoted (quotes doubled) where it holds a comma, quote or line break.
fn text_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_owned()
    }
}

/// A table: its column names and rows.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// The column names.
    pub columns: Vec<String>,
    /// The rows, one cell per column.
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    /// The table of a CSV text (its first line the header).
    ///
    /// # Errors
    ///
    /// CSV that does not parse, or a row of another width than the header.
    pub fn from_csv(text: &str) -> Result<Table> {
        let mut reader = csv::ReaderBuilder::new().has_headers(true).from_reader(text.as_bytes());
        let columns: Vec<String> = reader.headers()?.iter().map(str::to_owned).collect();
        let mut raw: Vec<Vec<String>> = Vec::new();
        for record in reader.records() {
            raw.push(record?.iter().map(str::to_owned).collect());
        }
        // A column is numeric when every cell is a number or empty; text columns keep their text.
        let numeric: Vec<bool> = (0..columns.len())
            .map(|index| {
                raw.iter().all(|row| row.get(index).is_some_and(|cell| cell.is_empty() || cell.parse::<f64>().is_ok()))
            })
            .collect();
        let rows = raw
            .into_iter()
            .map(|row| {
                row.into_iter()
                    .zip(&numeric)
                    .map(|(cell, &numeric)| match (cell.as_str(), numeric) {
                        ("", _) => Cell::Missing,
                        (text, true) => text.parse().map_or(Cell::Missing, Cell::Number),
                        (_, false) => Cell::Text(cell),
                    })
                    .collect()
            })
            .collect();
        Ok(Table { columns, rows })
    }

    /// The table as CSV text, as the study writes it (header, then one line per row).
    pub fn to_csv(&self) -> String {
        let mut out = self.columns.iter().map(|column| text_field(column)).collect::<Vec<_>>().join(",");
        out.push('\n');
        for row in &self.rows {
            out.push_str(&row.iter().map(Cell::to_csv).collect::<Vec<_>>().join(","));
            out.push('\n');
        }
        out
    }

    /// Whether column `index` holds numbers only (and empty cells).
    fn numeric(&self, index: usize) -> bool {
        self.rows.iter().all(|row| matches!(row.get(index), Some(Cell::Number(_) | Cell::Missing) | None))
    }
}

/// The key-value metadata every table carries: the model, its fingerprint (the model text's
/// hash, as in the generated file) and the command line that wrote it.
pub fn metadata(model: &str, fingerprint: &str) -> Vec<(String, String)> {
    let command_line = std::env::var("LAGRANGE_COMMAND_LINE")
        .unwrap_or_else(|_| std::env::args().map(|argument| shell_word(&argument)).collect::<Vec<_>>().join(" "));
    vec![
        ("lagrange.model".to_owned(), model.to_owned()),
        ("lagrange.fingerprint".to_owned(), fingerprint.to_owned()),
        ("lagrange.command_line".to_owned(), command_line),
        ("lagrange.version".to_owned(), env!("CARGO_PKG_VERSION").to_owned()),
    ]
}

/// An argument as a POSIX shell word (quoted where it must be).
pub fn shell_word(argument: &str) -> String {
    if !argument.is_empty() && argument.chars().all(|c| c.is_ascii_alphanumeric() || "-_=.,/:+@%".contains(c)) {
        argument.to_owned()
    } else {
        format!("'{}'", argument.replace('\'', r"'\''"))
    }
}

/// Writes `table` to `path` as Parquet with `metadata`; nothing without the `parquet` feature.
///
/// # Errors
///
/// Failures to write.
pub fn write_table(path: &Path, table: &Table, metadata: &[(String, String)]) -> Result<()> {
    #[cfg(feature = "parquet")]
    {
        parquet_file::write(path, table, metadata).with_context(|| format!("cannot write `{}`", path.display()))
    }
    #[cfg(not(feature = "parquet"))]
    {
        let _ = (path, table, metadata);
        Ok(())
    }
}

/// The table and metadata of a Parquet file [`write_table`] wrote.
///
/// # Errors
///
/// A file that cannot be read or is not such a table; without the `parquet` feature, always.
pub fn read_table(path: &Path) -> Result<(Table, Vec<(String, String)>)> {
    #[cfg(feature = "parquet")]
    {
        parquet_file::read(path).with_context(|| format!("cannot read `{}`", path.display()))
    }
    #[cfg(not(feature = "parquet"))]
    {
        anyhow::bail!("cannot read `{}`: built without the `parquet` feature", path.display())
    }
}

/// Writes `csv` (a table's CSV text) to `path` as CSV, and beside it as Parquet (`.parquet`
/// for `.csv`) with `metadata`.
///
/// # Errors
///
/// CSV that does not parse, and failures to write.
pub fn write_csv_and_parquet(path: &Path, csv: &str, metadata: &[(String, String)]) -> Result<()> {
    crate::write_file(path, csv)?;
    if cfg!(feature = "parquet") {
        let table = Table::from_csv(csv).with_context(|| format!("reading back `{}`", path.display()))?;
        write_table(&path.with_extension("parquet"), &table, metadata)?;
    }
    Ok(())
}

#[cfg(feature = "parquet")]
mod parquet_file {
    use std::path::Path;
    use std::sync::Arc;

    use anyhow::{bail, Result};
    use parquet::basic::{Compression, LogicalType, Repetition, Type as PhysicalType};
    use parquet::data_type::{ByteArray, ByteArrayType, DoubleType};
    use parquet::file::metadata::KeyValue;
    use parquet::file::properties::WriterProperties;
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::file::writer::SerializedFileWriter;
    use parquet::record::Field;
    use parquet::schema::types::Type;

    use super::{Cell, Table};

    /// The most rows one row group holds.
    const ROW_GROUP: usize = 65_536;

    pub(super) fn write(path: &Path, table: &Table, metadata: &[(String, String)]) -> Result<()> {
        let numeric: Vec<bool> = (0..table.columns.len()).map(|index| table.numeric(index)).collect();
        let fields = table
            .columns
            .iter()
            .zip(&numeric)
            .map(|(name, &numeric)| {
                let field = if numeric {
                    Type::primitive_type_builder(name, PhysicalType::DOUBLE)
                } else {
                    Type::primitive_type_builder(name, PhysicalType::BYTE_ARRAY)
                        .with_logical_type(Some(LogicalType::String))
                };
                field.with_repetition(Repetition::OPTIONAL).build().map(Arc::new)
            })
            .collect::<Result<Vec<_>, _>>()?;
        let schema = Arc::new(Type::group_type_builder("table").with_fields(fields).build()?);
        let properties = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_created_by(format!("lagrange {}", env!("CARGO_PKG_VERSION")))
            .set_key_value_metadata(Some(
                metadata.iter().map(|(key, value)| KeyValue::new(key.clone(), value.clone())).collect(),
            ))
            .build();
        let file = std::fs::File::create(path)?;
        let mut writer = SerializedFileWriter::new(file, schema, Arc::new(properties))?;
        for rows in table.rows.chunks(ROW_GROUP) {
            let mut group = writer.next_row_group()?;
            let mut index = 0;
            while let Some(mut column) = group.next_column()? {
                let cells = rows.iter().map(|row| row.get(index).unwrap_or(&Cell::Missing));
                let levels: Vec<i16> = cells.clone().map(|cell| i16::from(*cell != Cell::Missing)).collect();
                if numeric[index] {
                    let values: Vec<f64> = cells
                        .filter_map(|cell| match cell {
                            Cell::Number(value) => Some(*value),
                            _ => None,
                        })
                        .collect();
                    column.typed::<DoubleType>().write_batch(&values, Some(&levels), None)?;
                } else {
                    let values: Vec<ByteArray> = cells
                        .filter_map(|cell| match cell {
                            Cell::Text(text) => Some(ByteArray::from(text.as_str())),
                            Cell::Number(value) => Some(ByteArray::from(value.to_string().as_str())),
                            Cell::Missing => None,
                        })
                        .collect();
                    column.typed::<ByteArrayType>().write_batch(&values, Some(&levels), None)?;
                }
                column.close()?;
                index += 1;
            }
            group.close()?;
        }
        writer.close()?;
        Ok(())
    }

    pub(super) fn read(path: &Path) -> Result<(Table, Vec<(String, String)>)> {
        let reader = SerializedFileReader::new(std::fs::File::open(path)?)?;
        let file_metadata = reader.metadata().file_metadata();
        let metadata = file_metadata
            .key_value_metadata()
            .map(|pairs| pairs.iter().map(|pair| (pair.key.clone(), pair.value.clone().unwrap_or_default())).collect())
            .unwrap_or_default();
        let columns: Vec<String> =
            file_metadata.schema_descr().columns().iter().map(|column| column.name().to_owned()).collect();
        let mut rows = Vec::new();
        for row in reader.get_row_iter(None)? {
            let row = row?;
            let mut cells = Vec::with_capacity(columns.len());
            for (_, field) in row.get_column_iter() {
                cells.push(match field {
                    Field::Null => Cell::Missing,
                    Field::Double(value) => Cell::Number(*value),
                    Field::Str(text) => Cell::Text(text.clone()),
                    other => bail!("a cell {other} that no table of lagrange's holds"),
                });
            }
            rows.push(cells);
        }
        Ok((Table { columns, rows }, metadata))
    }
}
