//! Tables as the commands read and write them (datasets, batch results): CSV, or Parquet (by
//! the `.parquet` extension when written, by the file's magic number when read) with a dataset's
//! design in its metadata.

use crate::health::classify::dataset::{self, DesignRecord, Row};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Where the manifest of the dataset file `data` is: beside it, `data` + `.manifest.json`.
pub(super) fn manifest_path(data: &Path) -> PathBuf {
    let mut name = data.as_os_str().to_os_string();
    name.push(".manifest.json");
    PathBuf::from(name)
}

/// The bytes after a CSV's header line.
pub(super) fn after_header(csv: &[u8]) -> &[u8] {
    csv.iter().position(|&b| b == b'\n').map_or(&[], |i| &csv[i + 1..])
}

/// A dataset file's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Format {
    /// Comma-separated values with a header.
    Csv,
    /// Apache Parquet.
    Parquet,
}

impl Format {
    /// The format of an output at `path`: Parquet for a `.parquet` name, CSV otherwise.
    pub(super) fn of_output(path: &Path) -> Self {
        if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("parquet")) {
            Self::Parquet
        } else {
            Self::Csv
        }
    }
}

/// The rows of `rows` in their CSV form: the bytes after the header (what a shard's manifest
/// hashes, whatever the file's format).
pub(super) fn csv_rows(rows: &[Row]) -> Result<Vec<u8>, String> {
    let mut text = Vec::new();
    dataset::write_csv(rows, &mut text).map_err(|e| e.to_string())?;
    Ok(after_header(&text).to_vec())
}

/// Writes `rows` to `out` in `format`; a Parquet file carries the design and the rows'
/// range (`first..end` of the design's runs) in its metadata.
pub(super) fn write_rows(
    rows: &[Row],
    format: Format,
    design: &DesignRecord,
    range: std::ops::Range<usize>,
    out: &mut impl Write,
) -> std::io::Result<()> {
    match format {
        Format::Csv => dataset::write_csv(rows, out).map_err(std::io::Error::other),
        #[cfg(feature = "parquet")]
        Format::Parquet => {
            let meta = vec![
                ("ema-twin.build".to_string(), dataset::build_name()),
                (
                    "ema-twin.design".to_string(),
                    serde_json::to_string(design).map_err(std::io::Error::other)?,
                ),
                ("ema-twin.runs".to_string(), format!("{}..{}", range.start, range.end)),
            ];
            let mut buf = Vec::new();
            dataset::write_parquet(rows, &meta, &mut buf).map_err(std::io::Error::other)?;
            out.write_all(&buf)
        }
        #[cfg(not(feature = "parquet"))]
        Format::Parquet => {
            let _ = (design, range);
            Err(std::io::Error::other(NO_PARQUET))
        }
    }
}

/// Why a build without Parquet cannot write or read it.
#[cfg(not(feature = "parquet"))]
const NO_PARQUET: &str = "this ema-twin was built without Parquet (feature `parquet`); write a .csv instead";

/// The rows of the dataset file `path` (CSV or Parquet), or why not, naming the file.
pub(super) fn read_rows(path: &Path) -> Result<Vec<Row>, String> {
    let shown = path.display();
    let mut f = super::input::open_regular(path, "a dataset CSV or Parquet")?;
    let mut head = [0u8; 4];
    let n = f.read(&mut head).map_err(|e| format!("cannot read {shown}: {e}"))?;
    let parquet = n == 4 && &head == b"PAR1";
    let rows = if parquet {
        read_parquet_rows(path)?
    } else {
        let f = super::input::open_regular(path, "a dataset CSV or Parquet")?;
        dataset::read_csv(f).map_err(|e| format!("{shown}: {e}"))?
    };
    Ok(rows)
}

#[cfg(feature = "parquet")]
fn read_parquet_rows(path: &Path) -> Result<Vec<Row>, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    dataset::read_parquet(file).map(|(rows, _)| rows).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(not(feature = "parquet"))]
fn read_parquet_rows(path: &Path) -> Result<Vec<Row>, String> {
    Err(format!("{}: {NO_PARQUET}", path.display()))
}
