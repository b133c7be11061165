//! Scenario files (`scenarios/*.toml`): model parameters, a speed or position profile, a
//! fault schedule, scripted operator actions, expectations and output options, read with serde
//! and validated against physical ranges. Files use rpm, degrees and percent; everything past
//! this module is SI.

pub mod checker;
pub mod error;
mod expect_tables;
pub mod expectation;
mod faults;
mod profile;
mod sensors;
pub mod validate;

pub use error::ScenarioError;
pub use profile::MAX_PROFILE_POINTS;
pub use validate::{ParamRange, param_ranges};

use error::one_line;
use expectation::Expectation;
use faults::{ActionFile, FaultFile, build_action, build_fault};

use sensors::{NoiseFile, SensorsFile, build_sensors};

use crate::model::params::Params;
use crate::model::profile::Windows;
use crate::twin::TwinConfig;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The built-in default scenario: the paper's 3000 rpm cycle on a healthy actuator.
pub const DEFAULT_SCENARIO_TOML: &str = include_str!("../../scenarios/paper_3000rpm.toml");
/// Largest scenario file read, bytes.
pub const MAX_SCENARIO_BYTES: u64 = 16 << 20;

/// A scenario file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: Option<String>,
    #[serde(default)]
    seed: u64,
    #[serde(default)]
    params: toml::Table,
    profile: toml::Table,
    #[serde(default)]
    windows: Option<WindowsFile>,
    #[serde(default)]
    noise: NoiseFile,
    #[serde(default)]
    sensors: SensorsFile,
    #[serde(default)]
    faults: Vec<FaultFile>,
    #[serde(default)]
    actions: Vec<ActionFile>,
    #[serde(default)]
    output: OutputOptions,
    #[serde(default)]
    expect: Vec<expect_tables::ExpectFile>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct WindowsFile {
    start_s: [f64; 2],
    steady_s: [f64; 2],
}

/// The most control periods between two CSV or recorded rows (a row every 100 s at 10 kHz):
/// beyond it a trace would hold next to nothing.
pub const MAX_EVERY: u64 = 1_000_000;

/// Output options of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputOptions {
    /// CSV decimation: one row every this many control periods.
    #[serde(default = "d_every")]
    pub csv_every: u64,
    /// Allow a run of more than [`MAX_STEPS`] integration steps (hours of wall time).
    #[serde(default)]
    pub long_run: bool,
}

/// Integration steps (run length x sample rate x substeps) a scenario may ask for without
/// `[output] long_run = true`: about two hours at the twin's 12 million steps a second.
pub const MAX_STEPS: f64 = 1e11;

fn d_every() -> u64 {
    10
}

impl Default for OutputOptions {
    fn default() -> Self {
        Self { csv_every: d_every(), long_run: false }
    }
}

/// A validated scenario, ready to run.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Where it came from.
    pub file: PathBuf,
    /// Name (the file stem unless given).
    pub name: String,
    /// Free text.
    pub description: String,
    /// The twin's configuration.
    pub config: TwinConfig,
    /// How long to run, s.
    pub duration_s: f64,
    /// Feature windows.
    pub windows: Windows,
    /// Output options.
    pub output: OutputOptions,
    /// What must happen in the run (`ema-twin check`).
    pub expectations: Vec<Expectation>,
}

impl Scenario {
    /// Reads and validates the scenario at `path`.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let fail =
            |message: String| ScenarioError { file: path.to_path_buf(), field: None, line: None, message };
        // Checked before opening: a FIFO would block the read, a device never end it.
        let meta = std::fs::metadata(path).map_err(|e| fail(format!("cannot read the file: {e}")))?;
        if !meta.is_file() {
            return Err(fail(
                "not a regular file (a folder, device or FIFO); scenario files are TOML text files".into(),
            ));
        }
        if meta.len() > MAX_SCENARIO_BYTES {
            return Err(fail(format!(
                "{} bytes is larger than a scenario file may be ({} MiB)",
                meta.len(),
                MAX_SCENARIO_BYTES >> 20
            )));
        }
        let mut src = String::new();
        let read = std::fs::File::open(path).and_then(|f| {
            std::io::Read::read_to_string(&mut std::io::Read::take(f, MAX_SCENARIO_BYTES + 1), &mut src)
        });
        read.map_err(|e| {
            fail(match e.kind() {
                std::io::ErrorKind::InvalidData => {
                    "cannot read the file: it is not UTF-8 text (scenario files are UTF-8 TOML)".to_string()
                }
                _ => format!("cannot read the file: {e}"),
            })
        })?;
        if src.len() as u64 > MAX_SCENARIO_BYTES {
            return Err(fail(format!(
                "larger than a scenario file may be ({} MiB)",
                MAX_SCENARIO_BYTES >> 20
            )));
        }
        Self::parse(&src, path)
    }

    /// The scenario at `path`, or the built-in default without one.
    pub fn load_or_builtin(path: Option<&Path>) -> Result<Self, ScenarioError> {
        path.map_or_else(|| Ok(Self::builtin_default()), Self::load)
    }

    /// The built-in default scenario.
    pub fn builtin_default() -> Self {
        Self::parse(DEFAULT_SCENARIO_TOML, Path::new("<built-in>/paper_3000rpm.toml"))
            .expect("the built-in scenario is valid")
    }

    /// Parses and validates scenario text `src`; `file` names it in errors.
    pub fn parse(src: &str, file: &Path) -> Result<Self, ScenarioError> {
        let err = |field: Option<String>, message: String| {
            // A missing field has no line: point at the nearest enclosing table that has one.
            let line = field.as_deref().and_then(|f| {
                let mut path = f;
                loop {
                    if let Some(l) = error::line_of(src, path) {
                        return Some(l);
                    }
                    path = &path[..path.rfind(['.', '['])?];
                }
            });
            ScenarioError { file: file.to_path_buf(), field, line, message }
        };
        let raw: File = toml::from_str(src).map_err(|e| {
            let mut at = e.span().map(|s| s.start.min(src.len()));
            // Inside a tagged table the parser points at the table; find the unknown key in it.
            let unknown = e.message().strip_prefix("unknown field `").and_then(|r| r.split('`').next());
            if let (Some(span), Some(key)) = (e.span(), unknown) {
                let from = span.start.min(src.len());
                let key_line = src[from..]
                    .match_indices(&format!("\n{key}"))
                    .map(|(i, _)| from + i + 1)
                    .find(|&i| src[i + key.len()..].trim_start_matches([' ', '\t']).starts_with('='));
                at = key_line.or(at);
            }
            let line = at.map(|a| src[..a].matches('\n').count() + 1);
            let mut message = one_line(e.message());
            // The parser says only "duplicate key": name it, from the text it points at.
            if message == "duplicate key"
                && let Some(span) = e.span()
            {
                let text = src.get(span.start.min(src.len())..span.end.min(src.len())).unwrap_or("");
                let key = text.split('=').next().unwrap_or("").trim().trim_matches(['"', '\'', '[', ']']);
                if !key.is_empty() {
                    message = format!("duplicate key `{key}`: each key once per table");
                }
            }
            // A value of the wrong type, or a table missing a field, is pointed at but not
            // named: name it from its line.
            let named =
                ["invalid", "missing field", "unknown variant"].iter().any(|p| message.starts_with(p));
            let field = if named { at.and_then(|a| error::field_at(src, a)) } else { None };
            ScenarioError { file: file.to_path_buf(), field, line, message }
        })?;
        let params = Params::with_overrides(&raw.params).map_err(|e| {
            let msg = e.to_string();
            // The toml crate ends value errors with "in `a.b`"; lift that into the field.
            let (text, path) = match msg.rsplit_once("\nin `") {
                Some((t, p)) => {
                    (t.to_string(), Some(format!("params.{}", p.trim_end().trim_end_matches('`'))))
                }
                None => (msg.to_string(), Some("params".to_string())),
            };
            // An unknown key is the offending field itself, one level below the table.
            let unknown = text.strip_prefix("unknown field `").and_then(|r| r.split('`').next());
            let path = match (path, unknown) {
                (Some(p), Some(k)) => Some(format!("{p}.{k}")),
                (p, _) => p,
            };
            err(path, one_line(&text))
        })?;
        validate::params(&params).map_err(|(f, m)| err(Some(f), m))?;

        let (profile, duration_s, default_windows, position) =
            profile::build(&raw.profile, &params).map_err(|(f, m)| err(Some(f), m))?;
        let steps = duration_s * params.drive.sample_rate_hz * f64::from(params.drive.substeps);
        if steps > MAX_STEPS && !raw.output.long_run {
            return Err(err(
                Some("profile".into()),
                format!(
                    "the run asks for {steps:.2e} integration steps (duration x sample_rate_hz x substeps), over the {MAX_STEPS:.0e} (about two hours of wall time) a scenario may run without `[output] long_run = true`"
                ),
            ));
        }
        // A position loop may ask for its speed limit whatever the demand's own speed.
        let top = match &position {
            Some(l) => l.max_speed_rad_s,
            None => profile.points().iter().map(|p| p.1.abs()).fold(0.0, f64::max),
        };
        validate::sampling_fits_the_speed(&params, top).map_err(|(f, m)| err(Some(f), m))?;
        let windows = match raw.windows {
            Some(w) => {
                Windows { start_s: (w.start_s[0], w.start_s[1]), steady_s: (w.steady_s[0], w.steady_s[1]) }
            }
            None => default_windows,
        };
        validate::windows(&windows, duration_s).map_err(|(f, m)| err(Some(f), m))?;
        validate::noise(&raw.noise.current_a, &raw.noise.speed_rpm).map_err(|(f, m)| err(Some(f), m))?;
        let sensors = build_sensors(&raw.sensors, &raw.noise, params.drive.sample_time_s())
            .map_err(|(f, m)| err(Some(f), m))?;
        let faults = raw
            .faults
            .iter()
            .enumerate()
            .map(|(i, f)| {
                build_fault(f, duration_s).map_err(|(field, m)| err(Some(format!("faults[{i}].{field}")), m))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let actions = raw
            .actions
            .iter()
            .enumerate()
            .map(|(i, a)| {
                build_action(a, duration_s)
                    .map_err(|(field, m)| err(Some(format!("actions[{i}].{field}")), m))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let expectations = raw
            .expect
            .iter()
            .enumerate()
            .map(|(i, e)| {
                expect_tables::build(e, duration_s, &windows)
                    .map_err(|(field, m)| err(Some(format!("expect[{i}].{field}")), m))
            })
            .collect::<Result<Vec<_>, _>>()?;
        if !(1..=MAX_EVERY).contains(&raw.output.csv_every) {
            return Err(err(
                Some("output.csv_every".into()),
                format!(
                    "{} is outside the allowed range 1 to {MAX_EVERY} control periods",
                    raw.output.csv_every
                ),
            ));
        }
        let name = raw.name.unwrap_or_else(|| {
            file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
        });
        Ok(Self {
            file: file.to_path_buf(),
            name,
            description: raw.description.unwrap_or_default(),
            config: TwinConfig { params, profile, position, faults, sensors, seed: raw.seed, actions },
            duration_s,
            windows,
            output: raw.output,
            expectations,
        })
    }
}
