//! A dataset split over machines: shard K of M holds a contiguous range of the N-run design's
//! rows, exactly as the single-machine file holds them, and a manifest that says which design,
//! which rows and which build, with a hash of the rows. Merging checks that the manifests agree
//! and cover every row once.

use super::design::{Design, Measurement, Speeds};
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// Shard `index` (0-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, 0 to `count - 1` (as `SLURM_ARRAY_TASK_ID` with `--array=0-(M-1)` and
    /// Kubernetes' `JOB_COMPLETION_INDEX` count).
    pub index: usize,
    /// How many shards.
    pub count: usize,
}

impl Shard {
    /// The whole design as one shard.
    pub const WHOLE: Self = Self { index: 0, count: 1 };

    /// Parses `K/M`, 0 <= K < M ([`Shard::check`] then checks M against the design's runs).
    pub fn parse(text: &str) -> Result<Self, String> {
        let (k, m) = text
            .split_once('/')
            .ok_or_else(|| format!("`{text}` is not K/M (e.g. 0/4: the first of four)"))?;
        let num = |s: &str, what: &str| {
            s.trim().parse::<usize>().map_err(|_| format!("`{text}`: the {what} `{s}` is not a whole number"))
        };
        let (index, count) = (num(k, "shard index")?, num(m, "shard count")?);
        if count == 0 {
            return Err(format!("`{text}`: the shard count must be at least 1"));
        }
        if index >= count {
            return Err(format!(
                "`{text}`: the shard index is 0 to {} for {count} shards (0-based)",
                count - 1
            ));
        }
        Ok(Self { index, count })
    }

    /// Checks that `runs` rows can be split into this many shards.
    pub fn check(self, runs: usize) -> Result<(), String> {
        if self.count > runs {
            return Err(format!("{} shards of {runs} runs: at most one shard per run", self.count));
        }
        Ok(())
    }

    /// The run indices of this shard of `runs` rows: contiguous, sizes differing by at most one.
    pub fn rows(self, runs: usize) -> Range<usize> {
        let at = |k: usize| (k as u128 * runs as u128 / self.count as u128) as usize;
        at(self.index)..at(self.index + 1)
    }
}

/// The manifest's format name, and its version.
pub const MANIFEST_FORMAT: &str = "ema-twin dataset shard";
/// Version of the manifest's layout.
pub const MANIFEST_VERSION: u32 = 1;

/// A dataset's design as a manifest states it (rpm, percent and names at the edge).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignRecord {
    /// Runs in the whole design.
    pub runs: usize,
    /// Seed of the condition draws.
    pub seed: u64,
    /// `paper` or `envelope`.
    pub speeds: String,
    /// `realistic` or `ideal`.
    pub measurement: String,
    /// Unit spread, +- percent of nominal.
    pub unit_spread_pct: f64,
}

impl From<&Design> for DesignRecord {
    fn from(d: &Design) -> Self {
        Self {
            runs: d.runs,
            seed: d.seed,
            speeds: match d.speeds {
                Speeds::Paper => "paper",
                Speeds::Envelope => "envelope",
            }
            .into(),
            measurement: match d.measurement {
                Measurement::Realistic => "realistic",
                Measurement::Ideal => "ideal",
            }
            .into(),
            unit_spread_pct: crate::units::fraction_to_pct(d.unit_spread),
        }
    }
}

/// What a shard's manifest says: the design, the rows, the build and a hash of the rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`MANIFEST_FORMAT`].
    pub format: String,
    /// [`MANIFEST_VERSION`].
    pub version: u32,
    /// The program that wrote it (`ema-twin VERSION`): other builds may give other numbers.
    pub build: String,
    /// The whole design.
    pub design: DesignRecord,
    /// Which shard, 0-based.
    pub shard_index: usize,
    /// Of how many.
    pub shard_count: usize,
    /// First run index held.
    pub first_run: usize,
    /// One past the last run index held.
    pub end_run: usize,
    /// SHA-256 of the rows as written (every byte after the header line), lower-case hex.
    pub rows_sha256: String,
}

/// This build's name in manifests.
pub fn build_name() -> String {
    format!("ema-twin {}", env!("CARGO_PKG_VERSION"))
}

impl Manifest {
    /// The manifest of `shard` of `design`, whose rows hash to `rows_sha256`.
    pub fn new(design: &Design, shard: Shard, rows_sha256: String) -> Self {
        let rows = shard.rows(design.runs);
        Self {
            format: MANIFEST_FORMAT.into(),
            version: MANIFEST_VERSION,
            build: build_name(),
            design: design.into(),
            shard_index: shard.index,
            shard_count: shard.count,
            first_run: rows.start,
            end_run: rows.end,
            rows_sha256,
        }
    }

    /// Checks what a manifest alone can get wrong: its format and version, and a row range
    /// inside its design.
    pub fn check(&self) -> Result<(), String> {
        if self.format != MANIFEST_FORMAT {
            return Err(format!("format is `{}`, not `{MANIFEST_FORMAT}`", self.format));
        }
        if self.version != MANIFEST_VERSION {
            return Err(format!("version {} (this build reads version {MANIFEST_VERSION})", self.version));
        }
        if self.first_run >= self.end_run || self.end_run > self.design.runs {
            return Err(format!(
                "rows {}..{} are not a range within the design's {} runs",
                self.first_run, self.end_run, self.design.runs
            ));
        }
        if self.rows_sha256.len() != 64 || !self.rows_sha256.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err("rows_sha256 is not 64 hexadecimal digits".into());
        }
        Ok(())
    }
}

/// Lower-case hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect()
}

/// Checks that the row ranges `parts` (name, first, end) cover 0..`runs` exactly once; says
/// every missing and doubled range otherwise. Returns the parts' order by first row.
pub fn coverage(runs: usize, parts: &[(String, Range<usize>)]) -> Result<Vec<usize>, String> {
    let mut order: Vec<usize> = (0..parts.len()).collect();
    order.sort_by_key(|&i| (parts[i].1.start, parts[i].1.end));
    let mut problems = Vec::new();
    // The end of the rows covered so far, and which part reached it.
    let mut covered = 0;
    let mut last: Option<usize> = None;
    for &i in &order {
        let (name, r) = &parts[i];
        if r.start > covered {
            problems.push(format!("runs {}..{} are in no part", covered, r.start));
        } else if r.start < covered {
            let by = last.map_or(String::new(), |l| format!(" and {}", parts[l].0));
            problems.push(format!("runs {}..{} are in {name}{by}", r.start, covered.min(r.end)));
        }
        if r.end > covered {
            covered = r.end;
            last = Some(i);
        }
    }
    if covered < runs {
        problems.push(format!("runs {covered}..{runs} are in no part"));
    }
    if problems.is_empty() { Ok(order) } else { Err(problems.join("; ")) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_split_any_design_into_contiguous_ranges_that_cover_it_once() {
        for runs in [1, 2, 7, 40, 41, 667, 1_000_003] {
            for count in [1, 2, 3, 4, 7, 64] {
                let shards: Vec<Shard> = (0..count).map(|index| Shard { index, count }).collect();
                if count > runs {
                    assert!(shards[0].check(runs).is_err());
                    continue;
                }
                let mut next = 0;
                for s in shards {
                    let r = s.rows(runs);
                    assert_eq!(r.start, next);
                    // Sizes differ by at most one: floor or ceil of runs / count.
                    assert!(
                        r.len() == runs / count || r.len() == runs.div_ceil(count),
                        "{runs} {count} {r:?}"
                    );
                    next = r.end;
                }
                assert_eq!(next, runs);
            }
        }
    }

    #[test]
    fn shard_specs_are_zero_based_and_checked() {
        assert_eq!(Shard::parse("0/4"), Ok(Shard { index: 0, count: 4 }));
        assert_eq!(Shard::parse("3/4"), Ok(Shard { index: 3, count: 4 }));
        assert!(Shard::parse("4/4").unwrap_err().contains("0 to 3"));
        assert!(Shard::parse("1/0").unwrap_err().contains("at least 1"));
        assert!(Shard::parse("-1/4").is_err());
        assert!(Shard::parse("2").unwrap_err().contains("K/M"));
        assert!(Shard::parse("a/4").unwrap_err().contains("`a`"));
    }

    #[test]
    fn coverage_names_every_gap_and_overlap() {
        let p = |n: &str, r: Range<usize>| (n.to_string(), r);
        assert_eq!(coverage(10, &[p("b", 5..10), p("a", 0..5)]), Ok(vec![1, 0]));
        let e = coverage(10, &[p("a", 0..4), p("b", 5..10)]).unwrap_err();
        assert_eq!(e, "runs 4..5 are in no part");
        let e = coverage(10, &[p("a", 0..6), p("b", 5..10)]).unwrap_err();
        assert_eq!(e, "runs 5..6 are in b and a");
        let e = coverage(12, &[p("a", 0..6), p("a2", 0..6), p("c", 8..10)]).unwrap_err();
        assert_eq!(e, "runs 0..6 are in a2 and a; runs 6..8 are in no part; runs 10..12 are in no part");
    }

    #[test]
    fn a_manifest_round_trips_and_refuses_a_range_outside_its_design() {
        let d = Design { runs: 41, ..Design::SHIPPED };
        let m = Manifest::new(&d, Shard { index: 2, count: 3 }, sha256_hex(b""));
        assert_eq!((m.first_run, m.end_run), (27, 41));
        // The SHA-256 of nothing, as published.
        assert_eq!(m.rows_sha256, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
        let back: Manifest = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
        assert_eq!(back, m);
        assert_eq!(back.design.unit_spread_pct, 15.0);
        m.check().unwrap();
        assert!(Manifest { end_run: 42, ..m.clone() }.check().is_err());
        assert!(Manifest { version: 2, ..m.clone() }.check().unwrap_err().contains("version 2"));
    }
}
