//! Scenario files (`scenarios/*.toml`): model parameters, speed profile, fault schedule and
//! output options, read with serde and validated against physical ranges. Files use rpm,
//! degrees and percent; everything past this module is SI.

pub mod error;
mod expect;
pub mod validate;

pub use validate::{ParamRange, param_ranges};

pub use error::ScenarioError;

use crate::analysis::expect::Expectation;
use crate::analysis::summary::Windows;
use crate::model::params::Params;
use crate::model::position::PositionLoop;
use crate::model::profile::{SpeedProfile, paper_cycle};
use crate::twin::TwinConfig;
use crate::twin::actions::{Action, FaultClass, TimedAction};
use crate::twin::faults::{Contact, Fault, FaultKind};
use crate::twin::sensors::SensorConfig;
use serde::Deserialize;
use std::path::{Path, PathBuf};

const RPM: f64 = std::f64::consts::PI / 30.0;

/// The built-in default scenario: the paper's 3000 rpm cycle on a healthy actuator.
pub const DEFAULT_SCENARIO_TOML: &str = include_str!("../../scenarios/paper_3000rpm.toml");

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
    expect: Vec<expect::ExpectFile>,
}

/// The `[profile]` table, by its `kind`. Each kind is its own struct, read from the table
/// without its `kind` key: serde's tagged enums buffer the table first and lose the field a type
/// error is in, which the struct keeps.
#[derive(Debug, Clone)]
enum ProfileFile {
    Trapezoid(TrapezoidFile),
    Points(PointsFile),
    Position(PositionFile),
    PositionSine(PositionSineFile),
}

/// The profile kinds, as a scenario names them.
const PROFILE_KINDS: [&str; 4] = ["trapezoid", "points", "position", "position_sine"];

impl ProfileFile {
    /// Reads `[profile]` from table `t`: (field path, message) on error.
    fn from_table(t: &toml::Table) -> Result<Self, FieldError> {
        let kinds = PROFILE_KINDS.map(|k| format!("`{k}`")).join(", ");
        let kind = match t.get("kind") {
            Some(toml::Value::String(k)) => k.as_str(),
            Some(_) => return Err(("profile.kind".into(), format!("expected a string, one of {kinds}"))),
            None => return Err(("profile".into(), format!("missing field `kind` (one of {kinds})"))),
        };
        let mut rest = t.clone();
        rest.remove("kind");
        let table_err = |e: toml::de::Error| {
            let msg = e.to_string();
            match msg.rsplit_once("\nin `") {
                Some((text, path)) => {
                    (format!("profile.{}", path.trim_end().trim_end_matches('`')), one_line(text))
                }
                None => {
                    // An unknown key is the offending field itself.
                    let text = one_line(&msg);
                    let unknown = text.strip_prefix("unknown field `").and_then(|r| r.split('`').next());
                    let field = unknown.map_or("profile".to_string(), |k| format!("profile.{k}"));
                    (field, text)
                }
            }
        };
        let v = toml::Value::Table(rest);
        match kind {
            "trapezoid" => v.try_into().map(Self::Trapezoid),
            "points" => v.try_into().map(Self::Points),
            "position" => v.try_into().map(Self::Position),
            "position_sine" => v.try_into().map(Self::PositionSine),
            other => {
                let shown = error::printable(other);
                return Err((
                    "profile.kind".into(),
                    format!("\"{shown}\" is not a profile kind: expected one of {kinds}"),
                ));
            }
        }
        .map_err(table_err)
    }
}

/// A trapezoidal speed cycle, as the paper's.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrapezoidFile {
    speed_rpm: f64,
    #[serde(default = "d_start")]
    start_s: f64,
    #[serde(default = "d_accel")]
    accel_rpm_per_s: f64,
    /// Default: one second before the end, as in the paper's cycle (19 s of 20 s).
    #[serde(default)]
    decel_start_s: Option<f64>,
    #[serde(default = "d_duration")]
    duration_s: f64,
}

/// A speed demand through [time s, speed rpm] points.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct PointsFile {
    /// [time s, speed rpm] pairs.
    points: Vec<[f64; 2]>,
    /// Run the points this many times back to back (soaks, duty cycles).
    #[serde(default = "d_repeat")]
    repeat: u32,
}

/// Position control: [time s, nut position mm] pairs, followed by the position loop. The loop's
/// three settings repeat in `PositionSineFile`: serde cannot `flatten` a shared struct under
/// `deny_unknown_fields`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct PositionFile {
    points: Vec<[f64; 2]>,
    #[serde(default = "d_repeat")]
    repeat: u32,
    /// Position-loop bandwidth, rad/s.
    #[serde(default = "d_position_bandwidth")]
    bandwidth_rad_s: f64,
    /// Speed limit of the position loop, rpm.
    #[serde(default = "d_position_max_speed")]
    max_speed_rpm: f64,
    /// Acceleration limit of the position loop, rpm/s.
    #[serde(default = "d_position_accel")]
    max_accel_rpm_per_s: f64,
}

/// Position control on a sine: offset +- amplitude (mm) at frequency_hz, for `cycles` periods
/// from start_s, held at the offset before and after.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct PositionSineFile {
    offset_mm: f64,
    amplitude_mm: f64,
    frequency_hz: f64,
    cycles: f64,
    #[serde(default = "d_start")]
    start_s: f64,
    #[serde(default = "d_start")]
    hold_s: f64,
    #[serde(default = "d_position_bandwidth")]
    bandwidth_rad_s: f64,
    #[serde(default = "d_position_max_speed")]
    max_speed_rpm: f64,
    #[serde(default = "d_position_accel")]
    max_accel_rpm_per_s: f64,
}

fn d_position_bandwidth() -> f64 {
    20.0
}
fn d_position_max_speed() -> f64 {
    3000.0
}
fn d_position_accel() -> f64 {
    15_000.0
}

fn d_start() -> f64 {
    paper_cycle::START_S
}
fn d_accel() -> f64 {
    paper_cycle::ACCEL_RPM_PER_S
}
fn d_repeat() -> u32 {
    1
}
fn d_duration() -> f64 {
    paper_cycle::DURATION_S
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
struct WindowsFile {
    start_s: [f64; 2],
    steady_s: [f64; 2],
}

#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct NoiseFile {
    #[serde(default)]
    current_a: f64,
    #[serde(default)]
    speed_rpm: f64,
}

/// `[sensors]`: a measurement model ("ideal", the default, or "realistic": [`SensorConfig`])
/// and overrides of its parts.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorsFile {
    model: Option<String>,
    current_noise_a: Option<f64>,
    current_bits: Option<f64>,
    current_range_a: Option<f64>,
    resolver_bits: Option<f64>,
    speed_window: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum ActionName {
    ContactAngle,
    EfficiencyDrop,
    Jam,
    Gust,
    AxialForce,
    Stribeck,
    Coulomb,
    Seizure,
    Clear,
    ClearAll,
}

/// A timed operator action: the dashboard's keys, scripted. Its fault values repeat
/// [`FaultFile`]'s because serde cannot `flatten` a shared struct under `deny_unknown_fields`;
/// [`build_action`] hands them to [`build_fault`] so that both are checked in one place.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ActionFile {
    #[serde(alias = "at")]
    at_s: f64,
    action: ActionName,
    #[serde(default)]
    ramp_s: f64,
    #[serde(default)]
    duration_s: Option<f64>,
    #[serde(default)]
    contact: Option<ContactName>,
    #[serde(default)]
    shift_deg: Option<f64>,
    #[serde(default)]
    drop_pct: Option<f64>,
    #[serde(default)]
    severity: Option<f64>,
    #[serde(default)]
    factor: Option<f64>,
    #[serde(default)]
    force_n: Option<f64>,
    /// For `clear`: which family.
    #[serde(default)]
    fault: Option<FaultName>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum FaultName {
    ContactAngle,
    EfficiencyDrop,
    Jam,
    Gust,
    AxialForce,
    Stribeck,
    Coulomb,
    Seizure,
}

impl FaultName {
    /// Its name in files.
    fn file_name(self) -> &'static str {
        match self {
            FaultName::ContactAngle => "contact_angle",
            FaultName::EfficiencyDrop => "efficiency_drop",
            FaultName::Jam => "jam",
            FaultName::Gust => "gust",
            FaultName::AxialForce => "axial_force",
            FaultName::Stribeck => "stribeck",
            FaultName::Coulomb => "coulomb",
            FaultName::Seizure => "seizure",
        }
    }

    /// The value fields this kind takes.
    fn fields(self) -> &'static [&'static str] {
        match self {
            FaultName::ContactAngle => &["contact", "shift_deg"],
            FaultName::EfficiencyDrop => &["drop_pct"],
            FaultName::Jam => &["contact", "severity"],
            FaultName::Gust | FaultName::Stribeck | FaultName::Coulomb => &["factor"],
            FaultName::AxialForce => &["force_n"],
            FaultName::Seizure => &[],
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum ContactName {
    Nut,
    Screw,
    Both,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct FaultFile {
    kind: FaultName,
    at_s: f64,
    #[serde(default)]
    ramp_s: f64,
    #[serde(default)]
    until_s: Option<f64>,
    #[serde(default)]
    contact: Option<ContactName>,
    #[serde(default)]
    shift_deg: Option<f64>,
    #[serde(default)]
    drop_pct: Option<f64>,
    #[serde(default)]
    severity: Option<f64>,
    #[serde(default)]
    factor: Option<f64>,
    #[serde(default)]
    force_n: Option<f64>,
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
            let named = message.starts_with("invalid") || message.starts_with("missing field");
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

        let (profile, duration_s, default_windows, position) = ProfileFile::from_table(&raw.profile)
            .and_then(|p| build_profile(&p, &params))
            .map_err(|(f, m)| err(Some(f), m))?;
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
                expect::build(e, duration_s, &windows)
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

/// The measurement of `[sensors]` (a model and overrides) and `[noise]` (extra noise) for a
/// control period `ts` (s).
fn build_sensors(f: &SensorsFile, noise: &NoiseFile, ts: f64) -> Result<SensorConfig, FieldError> {
    let mut c = match f.model.as_deref() {
        None | Some("ideal") => SensorConfig::IDEAL,
        Some("realistic") => SensorConfig::realistic(ts),
        Some(other) => {
            return Err((
                "sensors.model".into(),
                format!("{:?} is not a sensor model; one of \"ideal\", \"realistic\"", clip(other)),
            ));
        }
    };
    if let Some(v) = f.current_noise_a {
        validate::range("sensors.current_noise_a", v, 0.0, 10.0, "A rms")?;
        if noise.current_a > 0.0 {
            return Err((
                "noise.current_a".into(),
                "the current noise is set twice; give it once, as sensors.current_noise_a".into(),
            ));
        }
        c.current_noise_a = v;
    }
    c.current_noise_a += noise.current_a;
    c.speed_noise_rad_s += noise.speed_rpm * RPM;
    if let Some(r) = f.current_range_a {
        validate::range("sensors.current_range_a", r, 1.0, 10_000.0, "A")?;
        // The range keeps the preset's resolution in bits.
        let bits =
            if c.current_lsb_a > 0.0 { (2.0 * c.current_range_a / c.current_lsb_a).log2() } else { 0.0 };
        c.current_range_a = r;
        if bits > 0.0 {
            c.current_lsb_a = 2.0 * r / bits.exp2();
        }
    }
    if let Some(b) = f.current_bits {
        validate::integer("sensors.current_bits", b, 8.0, 24.0, "bits")?;
        if c.current_range_a == 0.0 {
            return Err((
                "sensors.current_bits".into(),
                "an ADC resolution needs a range: set sensors.current_range_a (1 to 10000 A) as well".into(),
            ));
        }
        c.current_lsb_a = SensorConfig::lsb(c.current_range_a, b as u32);
    }
    if let Some(b) = f.resolver_bits {
        validate::integer("sensors.resolver_bits", b, 8.0, 24.0, "bits per revolution")?;
        c.position_counts = 1 << (b as u32);
    }
    if let Some(w) = f.speed_window {
        let max = f64::from(crate::twin::sensors::MAX_SPEED_WINDOW);
        validate::integer("sensors.speed_window", w, 1.0, max, "control periods")?;
        c.speed_window = w as u32;
    }
    Ok(c)
}

/// At most 40 characters of a value from a file, for an error message (control characters are
/// escaped by the `{:?}` it is printed with).
fn clip(s: &str) -> String {
    let mut out: String = s.chars().take(40).collect();
    if s.chars().count() > 40 {
        out.push_str("...");
    }
    out
}

fn one_line(s: &str) -> String {
    s.trim().replace('\n', "; ")
}

type FieldError = (String, String);

/// What a profile table builds: the speed demand, the run's length (s), the default feature
/// windows and, for a position profile, the position loop.
type BuiltProfile = (SpeedProfile, f64, Windows, Option<PositionLoop>);

fn build_profile(p: &ProfileFile, params: &Params) -> Result<BuiltProfile, FieldError> {
    use validate::range;
    match *p {
        ProfileFile::Trapezoid(TrapezoidFile {
            speed_rpm,
            start_s,
            accel_rpm_per_s,
            decel_start_s,
            duration_s,
        }) => {
            range("profile.duration_s", duration_s, 0.001, 86_400.0, "s")?;
            range("profile.speed_rpm", speed_rpm, -10_000.0, 10_000.0, "rpm")?;
            range("profile.start_s", start_s, 0.0, duration_s, "s (0 to the duration)")?;
            range("profile.accel_rpm_per_s", accel_rpm_per_s, 1.0, 1e6, "rpm/s")?;
            let ramp = speed_rpm.abs() / accel_rpm_per_s;
            let decel_start_s =
                decel_start_s.unwrap_or(duration_s - (paper_cycle::DURATION_S - paper_cycle::DECEL_START_S));
            range(
                "profile.decel_start_s",
                decel_start_s,
                start_s + ramp,
                duration_s,
                "s (end of the ramp up to the duration)",
            )?;
            let prof = SpeedProfile::trapezoid(
                speed_rpm * RPM,
                start_s,
                accel_rpm_per_s * RPM,
                decel_start_s,
                duration_s,
            )
            .map_err(|e| ("profile".to_string(), e.to_string()))?;
            let w = Windows::for_trapezoid(start_s, ramp, decel_start_s);
            Ok((prof, duration_s, w, None))
        }
        ProfileFile::Points(PointsFile { ref points, repeat }) => {
            for (i, pt) in points.iter().enumerate() {
                range(&format!("profile.points[{i}]"), pt[0], 0.0, 86_400.0, "s (time)")?;
                range(&format!("profile.points[{i}]"), pt[1], -10_000.0, 10_000.0, "rpm (speed)")?;
            }
            let mut pts: Vec<(f64, f64)> = points.iter().map(|p| (p[0], p[1] * RPM)).collect();
            if repeat != 1 {
                repeat_points(&mut pts, repeat)?;
            }
            let prof = SpeedProfile::new(pts).map_err(|e| ("profile.points".to_string(), e.to_string()))?;
            let end = prof.end_s();
            let start = points.iter().find(|p| p[1] != 0.0).map_or(0.0, |p| p[0]);
            let settle = (start + paper_cycle::SETTLE_S).min(end);
            let w = Windows { start_s: (0.0, settle), steady_s: (settle, end) };
            Ok((prof, end, w, None))
        }
        ProfileFile::Position(PositionFile {
            ref points,
            repeat,
            bandwidth_rad_s,
            max_speed_rpm,
            max_accel_rpm_per_s,
        }) => {
            let stroke_mm = params.ballscrew.length_m * 1e3;
            for (i, pt) in points.iter().enumerate() {
                range(&format!("profile.points[{i}]"), pt[0], 0.0, 86_400.0, "s (time)")?;
                range(
                    &format!("profile.points[{i}]"),
                    pt[1],
                    0.0,
                    stroke_mm,
                    "mm (position, inside the stroke 0 to ballscrew.length_m)",
                )?;
            }
            let mut pts: Vec<(f64, f64)> = points.iter().map(|p| (p[0], p[1] * 1e-3)).collect();
            if repeat != 1 {
                repeat_points(&mut pts, repeat)?;
            }
            position_profile(pts, (bandwidth_rad_s, max_speed_rpm, max_accel_rpm_per_s), params)
        }
        ProfileFile::PositionSine(PositionSineFile {
            offset_mm,
            amplitude_mm,
            frequency_hz,
            cycles,
            start_s,
            hold_s,
            bandwidth_rad_s,
            max_speed_rpm,
            max_accel_rpm_per_s,
        }) => {
            let stroke_mm = params.ballscrew.length_m * 1e3;
            range(
                "profile.offset_mm",
                offset_mm,
                0.0,
                stroke_mm,
                "mm (inside the stroke 0 to ballscrew.length_m)",
            )?;
            let room = offset_mm.min(stroke_mm - offset_mm);
            range(
                "profile.amplitude_mm",
                amplitude_mm,
                0.0,
                room,
                "mm (offset +- amplitude inside the stroke)",
            )?;
            range("profile.frequency_hz", frequency_hz, 1e-3, 100.0, "Hz")?;
            range("profile.cycles", cycles, 0.0, 1e5, "periods")?;
            range("profile.start_s", start_s, 0.0, 86_400.0, "s")?;
            range("profile.hold_s", hold_s, 0.0, 86_400.0, "s")?;
            range(
                "profile.cycles",
                start_s + cycles / frequency_hz + hold_s,
                0.0,
                86_400.0,
                "periods (the run, start_s + cycles / frequency_hz + hold_s, within a day)",
            )?;
            // 64 chords per period follow the sine to 0.12 % of its amplitude.
            let chords = (64.0 * cycles).ceil().max(1.0);
            range(
                "profile.cycles",
                chords + 3.0,
                0.0,
                MAX_PROFILE_POINTS as f64,
                "profile points in all (64 per period)",
            )?;
            let n = chords as usize;
            let (x0, a) = (offset_mm * 1e-3, amplitude_mm * 1e-3);
            let mut pts = vec![(0.0, x0)];
            if start_s > 0.0 {
                pts.push((start_s, x0));
            }
            let end = start_s + cycles / frequency_hz;
            for k in 1..=n {
                let t = (start_s + k as f64 / (64.0 * frequency_hz)).min(end);
                pts.push((t, x0 + a * (std::f64::consts::TAU * frequency_hz * (t - start_s)).sin()));
            }
            if hold_s > 0.0 {
                pts.push((end + hold_s, pts[pts.len() - 1].1));
            }
            pts.dedup_by(|b, a| a.0 == b.0);
            position_profile(pts, (bandwidth_rad_s, max_speed_rpm, max_accel_rpm_per_s), params)
        }
    }
}

/// The position loop through `pts` (time s, position m), and the run it makes.
/// `limits` are the loop's bandwidth (rad/s), speed limit (rpm) and acceleration limit (rpm/s).
fn position_profile(
    pts: Vec<(f64, f64)>,
    limits: (f64, f64, f64),
    params: &Params,
) -> Result<BuiltProfile, FieldError> {
    use validate::range;
    let (bandwidth_rad_s, max_speed_rpm, max_accel_rpm_per_s) = limits;
    let ws = params.drive.speed_bandwidth_rad_s;
    range(
        "profile.bandwidth_rad_s",
        bandwidth_rad_s,
        0.1,
        ws / 2.0,
        "rad/s (up to half the speed bandwidth)",
    )?;
    range("profile.max_speed_rpm", max_speed_rpm, 1.0, 10_000.0, "rpm")?;
    range("profile.max_accel_rpm_per_s", max_accel_rpm_per_s, 1.0, 1e6, "rpm/s")?;
    let demand = SpeedProfile::new(pts).map_err(|e| ("profile.points".to_string(), e.to_string()))?;
    let end = demand.end_s();
    // The speed profile is the demand's own speed, for what reads one (the sampling check, the
    // dashboard's cycle); the loop adds its correction to it.
    let lead = params.ballscrew.lead_m / std::f64::consts::TAU;
    let limit = max_speed_rpm * RPM;
    let p = demand.points();
    let mut speed: Vec<(f64, f64)> = Vec::with_capacity(p.len());
    for w in p.windows(2) {
        let v = ((w[1].1 - w[0].1) / (w[1].0 - w[0].0) / lead).clamp(-limit, limit);
        speed.push((w[0].0, v));
    }
    speed.push((end, 0.0));
    let profile = SpeedProfile::new(speed).map_err(|e| ("profile.points".to_string(), e.to_string()))?;
    let settle = paper_cycle::SETTLE_S.min(end);
    let w = Windows { start_s: (0.0, settle), steady_s: (settle, end) };
    let accel = max_accel_rpm_per_s * RPM;
    Ok((profile, end, w, Some(PositionLoop::new(demand, bandwidth_rad_s, limit, accel))))
}

/// Most profile points a scenario may expand to (after `repeat`): 16 MB of profile.
pub const MAX_PROFILE_POINTS: usize = 1_000_000;
/// Largest scenario file read, bytes.
pub const MAX_SCENARIO_BYTES: u64 = 16 << 20;

/// Appends `repeat - 1` copies of one cycle of `pts` (SI), each shifted by the cycle's length.
fn repeat_points(pts: &mut Vec<(f64, f64)>, repeat: u32) -> Result<(), FieldError> {
    let field = "profile.repeat";
    validate::range(field, f64::from(repeat), 1.0, 100_000.0, "cycles")?;
    let (Some(&(t0, w0)), Some(&(period, w_end))) = (pts.first(), pts.last()) else {
        return Err((field.into(), "needs at least two points".into()));
    };
    if t0 != 0.0 || w0 != w_end || period <= 0.0 {
        return Err((
            field.into(),
            "a repeated cycle must start at 0 s and end at its starting speed, after 0 s".into(),
        ));
    }
    validate::range(
        field,
        period * f64::from(repeat),
        0.0,
        86_400.0,
        "s of run in all (cycles x cycle length)",
    )?;
    let total = (pts.len() - 1) as f64 * f64::from(repeat) + 1.0;
    validate::range(field, total, 2.0, MAX_PROFILE_POINTS as f64, "profile points in all (points x repeat)")?;
    let cycle: Vec<(f64, f64)> = pts[1..].to_vec();
    for k in 1..repeat {
        let shift = period * f64::from(k);
        pts.extend(cycle.iter().map(|&(t, w)| (t + shift, w)));
    }
    Ok(())
}

fn build_fault(f: &FaultFile, duration_s: f64) -> Result<Fault, FieldError> {
    use validate::range;
    range("at_s", f.at_s, 0.0, duration_s, "s (within the run)")?;
    range("ramp_s", f.ramp_s, 0.0, duration_s, "s")?;
    if let Some(u) = f.until_s {
        range("until_s", u, f.at_s, duration_s, "s (after at_s, within the run)")?;
    }
    // A value the kind does not take is a mistake (a contact on an efficiency drop), not noise.
    let given = [
        ("contact", f.contact.is_some()),
        ("shift_deg", f.shift_deg.is_some()),
        ("drop_pct", f.drop_pct.is_some()),
        ("severity", f.severity.is_some()),
        ("factor", f.factor.is_some()),
        ("force_n", f.force_n.is_some()),
    ];
    let takes = f.kind.fields();
    if let Some((name, _)) = given.iter().find(|(n, set)| *set && !takes.contains(n)) {
        let what = if takes.is_empty() { "no value".to_string() } else { takes.join(", ") };
        return Err((
            name.to_string(),
            format!("does not apply to kind = \"{}\" (it takes {what})", f.kind.file_name()),
        ));
    }
    let need = |name: &str, v: Option<f64>| {
        v.ok_or_else(|| (name.to_string(), format!("missing; a {} fault needs it", f.kind.file_name())))
    };
    let contact = |default: Option<Contact>| match (f.contact, default) {
        (Some(ContactName::Nut), _) => Ok(Contact::Nut),
        (Some(ContactName::Screw), _) => Ok(Contact::Screw),
        (Some(ContactName::Both), _) => Ok(Contact::Both),
        (None, Some(c)) => Ok(c),
        (None, None) => {
            Err(("contact".to_string(), "missing; one of \"nut\", \"screw\", \"both\"".to_string()))
        }
    };
    let kind = match f.kind {
        FaultName::ContactAngle => {
            let shift = need("shift_deg", f.shift_deg)?;
            range("shift_deg", shift, -20.0, 20.0, "deg")?;
            FaultKind::ContactAngle { contact: contact(None)?, shift_rad: shift.to_radians() }
        }
        FaultName::EfficiencyDrop => {
            let d = need("drop_pct", f.drop_pct)?;
            range("drop_pct", d, 0.0, 99.0, "percentage points")?;
            FaultKind::EfficiencyDrop { drop: d / 100.0 }
        }
        FaultName::Jam => {
            let s = need("severity", f.severity)?;
            range("severity", s, 0.0, 1.0, "(0 onset, 1 full jam)")?;
            FaultKind::Jam { contact: contact(Some(Contact::Both))?, severity: s }
        }
        FaultName::Gust => {
            let k = f.factor.unwrap_or(1.2);
            range("factor", k, 0.0, 10.0, "(load factor)")?;
            FaultKind::LoadFactor { factor: k }
        }
        FaultName::AxialForce => {
            let n = need("force_n", f.force_n)?;
            range("force_n", n, -1e6, 1e6, "N")?;
            FaultKind::AxialForce { force_n: n }
        }
        FaultName::Stribeck => {
            let k = need("factor", f.factor)?;
            range("factor", k, 0.0, 100.0, "(multiplier on Fs)")?;
            FaultKind::Stribeck { factor: k }
        }
        FaultName::Coulomb => {
            let k = need("factor", f.factor)?;
            // A rise: below 1 the Coulomb level Fc - Fs of the calibration (0) would go negative.
            range("factor", k, 1.0, 100.0, "(multiplier on Fc, the friction at zero speed)")?;
            FaultKind::Coulomb { factor: k }
        }
        FaultName::Seizure => FaultKind::Seizure,
    };
    Ok(Fault { kind, at_s: f.at_s, ramp_s: f.ramp_s, until_s: f.until_s })
}

fn build_action(a: &ActionFile, duration_s: f64) -> Result<TimedAction, FieldError> {
    use validate::range;
    range("at_s", a.at_s, 0.0, duration_s, "s (within the run)")?;
    let kind = match a.action {
        ActionName::Clear => {
            let f = a
                .fault
                .ok_or_else(|| ("fault".to_string(), "missing; the fault family to clear".to_string()))?;
            let class = match f {
                FaultName::ContactAngle => FaultClass::ContactAngle,
                FaultName::EfficiencyDrop => FaultClass::EfficiencyDrop,
                FaultName::Jam | FaultName::Seizure => FaultClass::Jam,
                FaultName::Gust => FaultClass::LoadFactor,
                FaultName::AxialForce => FaultClass::AxialForce,
                FaultName::Stribeck => FaultClass::Stribeck,
                FaultName::Coulomb => FaultClass::Coulomb,
            };
            return Ok(TimedAction { at_s: a.at_s, action: Action::Clear(Some(class)) });
        }
        ActionName::ClearAll => return Ok(TimedAction { at_s: a.at_s, action: Action::Clear(None) }),
        ActionName::ContactAngle => FaultName::ContactAngle,
        ActionName::EfficiencyDrop => FaultName::EfficiencyDrop,
        ActionName::Jam => FaultName::Jam,
        ActionName::Gust => FaultName::Gust,
        ActionName::AxialForce => FaultName::AxialForce,
        ActionName::Stribeck => FaultName::Stribeck,
        ActionName::Coulomb => FaultName::Coulomb,
        ActionName::Seizure => FaultName::Seizure,
    };
    if let Some(d) = a.duration_s {
        range("duration_s", d, 0.0, duration_s, "s")?;
    }
    // The same checks as a scheduled fault's.
    let as_fault = FaultFile {
        kind,
        at_s: a.at_s,
        ramp_s: a.ramp_s,
        until_s: None,
        contact: a.contact,
        shift_deg: a.shift_deg,
        drop_pct: a.drop_pct,
        severity: a.severity,
        factor: a.factor,
        force_n: a.force_n,
    };
    let f = build_fault(&as_fault, duration_s)?;
    Ok(TimedAction {
        at_s: a.at_s,
        action: Action::Inject { kind: f.kind, ramp_s: f.ramp_s, duration_s: a.duration_s },
    })
}
