//! Work split across machines: `--shard I/N` (or a Slurm job array's task) takes the `I`-th of
//! `N` contiguous blocks of a study's points or an ensemble's runs and writes its tables as
//! Parquet parts, `NAME.part-000I-of-000N.parquet`; [`merge`] joins each table's parts, in
//! order, into `NAME.csv` and `NAME.parquet`, the files one unsharded run writes.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

use crate::columnar::{read_table, write_table, Table};

/// One shard of `count`: `index` in `1..=count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, from 1.
    pub index: usize,
    /// How many shards.
    pub count: usize,
}

impl Shard {
    /// `I/N` with `1 ≤ I ≤ N`.
    ///
    /// # Errors
    ///
    /// Text of another form.
    pub fn parse(text: &str) -> Result<Shard> {
        let parsed = text.split_once('/').and_then(|(index, count)| {
            Some((index.trim().parse::<usize>().ok()?, count.trim().parse::<usize>().ok()?))
        });
        match parsed {
            Some((index, count)) if index >= 1 && index <= count => Ok(Shard { index, count }),
            _ => bail!("`--shard {text}` is not I/N with 1 ≤ I ≤ N (the second of four shards is `--shard 2/4`)"),
        }
    }

    /// The shard `--shard` gives, or else a Slurm job array's (`SLURM_ARRAY_TASK_ID` counted
    /// from `SLURM_ARRAY_TASK_MIN`, of `SLURM_ARRAY_TASK_COUNT`), or none.
    ///
    /// # Errors
    ///
    /// A malformed `--shard`, or Slurm variables that are not numbers or name no task of the
    /// array.
    pub fn from_arguments(text: Option<&str>) -> Result<Option<Shard>> {
        if let Some(text) = text {
            return Shard::parse(text).map(Some);
        }
        let variable = |name: &str| -> Result<Option<usize>> {
            match std::env::var(name) {
                Ok(value) => {
                    value.trim().parse().map(Some).with_context(|| format!("`{name}={value}` is not a whole number"))
                }
                Err(_) => Ok(None),
            }
        };
        let Some(count) = variable("SLURM_ARRAY_TASK_COUNT")? else {
            return Ok(None);
        };
        let id = variable("SLURM_ARRAY_TASK_ID")?
            .context("`SLURM_ARRAY_TASK_COUNT` is set without `SLURM_ARRAY_TASK_ID`")?;
        let first = variable("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let index = id.checked_sub(first).map(|offset| offset + 1);
        match index {
            Some(index) if count >= 1 && index <= count => Ok(Some(Shard { index, count })),
            _ => bail!(
                "the Slurm array task {id} (from {first}, {count} tasks) is not one of the array's; use `--shard I/N`"
            ),
        }
    }

    /// The items of `0..total` this shard takes: the `index`-th of `count` contiguous blocks,
    /// as even as they can be.
    pub fn range(&self, total: usize) -> std::ops::Range<usize> {
        let start = total * (self.index - 1) / self.count;
        let end = total * self.index / self.count;
        start..end
    }

    /// The file name of table `name`'s part from this shard.
    pub fn part_name(&self, name: &str) -> String {
        format!("{name}.part-{:04}-of-{:04}.parquet", self.index, self.count)
    }
}

/// `(table name, index, count)` of a part's file name.
fn part_of(file: &str) -> Option<(String, usize, usize)> {
    let stem = file.strip_suffix(".parquet")?;
    let (name, part) = stem.rsplit_once(".part-")?;
    let (index, count) = part.split_once("-of-")?;
    Some((name.to_owned(), index.parse().ok()?, count.parse().ok()?))
}

/// Joins every table's parts in `directory` into `NAME.csv` and `NAME.parquet` there, and
/// returns the files written.
///
/// # Errors
///
/// No parts, a missing or doubled part, parts of one table with different columns or counts,
/// and failures to read or write.
pub fn merge(directory: &Path) -> Result<Vec<PathBuf>> {
    let mut tables: std::collections::BTreeMap<String, Vec<(usize, usize, PathBuf)>> = Default::default();
    let entries = std::fs::read_dir(directory).with_context(|| format!("cannot read {}", directory.display()))?;
    for entry in entries {
        let path = entry?.path();
        let Some((name, index, count)) = path.file_name().and_then(|file| part_of(&file.to_string_lossy())) else {
            continue;
        };
        tables.entry(name).or_default().push((index, count, path));
    }
    if tables.is_empty() {
        bail!("{} holds no parts (`NAME.part-I-of-N.parquet`) to merge", directory.display())
    }
    let mut written = Vec::new();
    for (name, mut parts) in tables {
        parts.sort();
        let count = parts[0].1;
        let indices: Vec<usize> = parts.iter().map(|(index, _, _)| *index).collect();
        if parts.iter().any(|(_, other, _)| *other != count) || indices != (1..=count).collect::<Vec<_>>() {
            let have: Vec<String> = parts.iter().map(|(index, count, _)| format!("{index}/{count}")).collect();
            bail!(
                "`{name}` in {} has the parts {} of {count}: every shard's part is needed",
                directory.display(),
                have.join(", ")
            )
        }
        let mut merged = Table::default();
        let mut metadata = Vec::new();
        for (index, _, path) in &parts {
            let (table, part_metadata) = read_table(path)?;
            if *index == 1 {
                merged.columns = table.columns;
                metadata = part_metadata.into_iter().filter(|(key, _)| key != "lagrange.shard").collect();
            } else if table.columns != merged.columns {
                bail!("{} has other columns than part 1 of `{name}`", path.display())
            }
            merged.rows.extend(table.rows);
        }
        let csv = directory.join(format!("{name}.csv"));
        crate::write_file(&csv, merged.to_csv())?;
        let parquet = directory.join(format!("{name}.parquet"));
        write_table(&parquet, &merged, &metadata)?;
        written.extend([csv, parquet]);
    }
    Ok(written)
}

/// Writes `csv` (a table's CSV text) as this shard's Parquet part of table `name` in
/// `directory`, with `metadata` and the shard's, and returns the part's file name.
///
/// # Errors
///
/// CSV that does not parse, and failures to write.
pub fn write_part(
    directory: &Path,
    shard: Shard,
    name: &str,
    csv: &str,
    metadata: &[(String, String)],
) -> Result<String> {
    let table = Table::from_csv(csv)?;
    let mut metadata = metadata.to_vec();
    metadata.push(("lagrange.shard".to_owned(), format!("{}/{}", shard.index, shard.count)));
    let file = shard.part_name(name);
    write_table(&directory.join(&file), &table, &metadata)?;
    Ok(file)
}
