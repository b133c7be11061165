//! `ema-twin dataset merge`: dataset shards checked against their manifests and joined into
//! the whole dataset, the same bytes as the file one machine writes, with its own manifest.

use super::exit::CmdResult;
use super::table_files::{Format, after_header, manifest_path, write_rows};
use crate::atomic::OutputSet;
use crate::health::classify::dataset::{MANIFEST_FORMAT, MANIFEST_VERSION, Manifest, coverage};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// Largest manifest read, bytes: one is under 1 kB.
const MAX_MANIFEST_BYTES: u64 = 64 * 1024;

/// The manifest beside the shard `part`, checked on its own.
fn read_manifest(part: &Path) -> Result<Manifest, String> {
    let path = manifest_path(part);
    let shown = path.display();
    let mut text = String::new();
    super::input::open_regular(&path, "a shard manifest")
        .map_err(|e| format!("{e} (every part needs the manifest `dataset --shard` writes beside it)"))?
        .take(MAX_MANIFEST_BYTES)
        .read_to_string(&mut text)
        .map_err(|e| format!("cannot read {shown}: {e}"))?;
    let m: Manifest =
        serde_json::from_str(&text).map_err(|e| format!("{shown}: not a shard manifest: {e}"))?;
    m.check().map_err(|e| format!("{shown}: {e}"))?;
    Ok(m)
}

/// A part's header and rows in their CSV form: a CSV's own bytes, a Parquet's rows written as
/// CSV (what its manifest hashes).
fn part_rows(part: &Path) -> Result<(Vec<u8>, Vec<u8>), String> {
    let shown = part.display();
    let mut bytes = Vec::new();
    super::input::open_regular(part, "a dataset shard")?
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read {shown}: {e}"))?;
    if !bytes.starts_with(b"PAR1") {
        let rows = after_header(&bytes).to_vec();
        bytes.truncate(bytes.len() - rows.len());
        return Ok((bytes, rows));
    }
    let rows = super::table_files::read_rows(part)?;
    let mut text = Vec::new();
    crate::health::classify::dataset::write_csv(&rows, &mut text).map_err(|e| e.to_string())?;
    let rows = after_header(&text).to_vec();
    text.truncate(text.len() - rows.len());
    Ok((text, rows))
}

/// `ema-twin dataset merge PARTS... --out FILE`.
pub fn cmd_merge(parts: &[PathBuf], out: &Path) -> CmdResult {
    let out_manifest = manifest_path(out);
    let inputs: Vec<&Path> = parts.iter().map(PathBuf::as_path).collect();
    crate::atomic::check_outputs(&inputs, &[("--out", out), ("the manifest", &out_manifest)])?;
    let manifests = parts.iter().map(|p| read_manifest(p)).collect::<Result<Vec<_>, _>>()?;
    let (first, first_part) = (&manifests[0], parts[0].display());
    for (p, m) in parts.iter().zip(&manifests).skip(1) {
        if m.design != first.design {
            return Err(format!(
                "{} is a shard of another design than {first_part}: {:?} against {:?}",
                p.display(),
                m.design,
                first.design
            )
            .into());
        }
        if m.build != first.build {
            return Err(format!(
                "{} was written by {} and {first_part} by {}: builds may differ in their numbers, so \
                 regenerate the shards with one",
                p.display(),
                m.build,
                first.build
            )
            .into());
        }
    }
    let runs = first.design.runs;
    let ranges: Vec<_> = parts
        .iter()
        .zip(&manifests)
        .map(|(p, m)| (p.display().to_string(), m.first_run..m.end_run))
        .collect();
    let order = coverage(runs, &ranges)
        .map_err(|e| format!("the parts do not cover the design's {runs} runs exactly once: {e}"))?;

    let mut header: Option<Vec<u8>> = None;
    let mut all_rows = Vec::new();
    for &i in &order {
        let (part, m) = (&parts[i], &manifests[i]);
        let fail = |why: String| format!("{}: {why}", part.display());
        let (head, rows) = part_rows(part)?;
        if crate::health::classify::dataset::sha256_hex(&rows) != m.rows_sha256 {
            return Err(fail(
                "its rows do not match the SHA-256 in its manifest (changed or cut since it was written)"
                    .into(),
            )
            .into());
        }
        let lines = rows.iter().filter(|&&b| b == b'\n').count();
        if lines != m.end_run - m.first_run {
            return Err(
                fail(format!("{lines} rows where its manifest says {}", m.end_run - m.first_run)).into()
            );
        }
        match &header {
            None => header = Some(head),
            Some(h) if *h != head => {
                return Err(fail("its header differs from the other parts'".into()).into());
            }
            Some(_) => {}
        }
        all_rows.extend_from_slice(&rows);
    }
    let mut text = header.unwrap_or_default();
    text.extend_from_slice(&all_rows);
    let mut set = OutputSet::default();
    match Format::of_output(out) {
        Format::Csv => set.write(out, |f| f.write_all(&text))?,
        format => {
            let rows = crate::health::classify::dataset::read_csv(text.as_slice())?;
            set.write(out, |f| write_rows(&rows, format, &first.design, 0..runs, f))?;
        }
    }
    let merged = Manifest {
        format: MANIFEST_FORMAT.into(),
        version: MANIFEST_VERSION,
        // The rows are the shards' own, from their build.
        build: first.build.clone(),
        design: first.design.clone(),
        shard_index: 0,
        shard_count: 1,
        first_run: 0,
        end_run: runs,
        rows_sha256: crate::health::classify::dataset::sha256_hex(&all_rows),
    };
    set.write(&out_manifest, |f| {
        writeln!(f, "{}", serde_json::to_string_pretty(&merged).map_err(std::io::Error::other)?)
    })?;
    set.commit()?;
    writeln!(
        super::out::stdout(),
        "merged {} parts: runs 0..{runs} of seed {}, {} -> {}",
        parts.len(),
        first.design.seed,
        merged.rows_sha256,
        out.display()
    )?;
    Ok(std::process::ExitCode::SUCCESS)
}
