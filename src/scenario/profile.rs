//! The `[profile]` table: a speed demand (the paper's trapezoid, or points) or a position demand
//! for the nut under position control (points, or a sine), and the run it makes.

use super::error::{FieldError, one_line, printable};
use super::validate;
use crate::control::position::{PositionDemand, PositionLoop, Sine};
use crate::model::params::Params;
use crate::model::profile::{SpeedProfile, Windows, paper_cycle};
use crate::units::{m_to_mm, mm_to_m, rpm_to_rad_s};
use serde::Deserialize;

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
                let shown = printable(other);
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

/// What a profile table builds: the speed demand, the run's length (s), the default feature
/// windows and, for a position profile, the position loop.
pub(super) type BuiltProfile = (SpeedProfile, f64, Windows, Option<PositionLoop>);

/// The profile of `[profile]` table `t` for a drive with parameters `params`.
pub(super) fn build(t: &toml::Table, params: &Params) -> Result<BuiltProfile, FieldError> {
    build_profile(&ProfileFile::from_table(t)?, params)
}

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
                rpm_to_rad_s(speed_rpm),
                start_s,
                rpm_to_rad_s(accel_rpm_per_s),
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
            let mut pts: Vec<(f64, f64)> = points.iter().map(|p| (p[0], rpm_to_rad_s(p[1]))).collect();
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
            let stroke_mm = m_to_mm(params.ballscrew.length_m);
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
            let mut pts: Vec<(f64, f64)> = points.iter().map(|p| (p[0], mm_to_m(p[1]))).collect();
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
            let stroke_mm = m_to_mm(params.ballscrew.length_m);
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
            // The loop follows the sine's formula; the speed profile (what the dashboard draws
            // and the checks read) samples its rate 64 times a period.
            let samples = (64.0 * cycles).ceil().max(1.0);
            range(
                "profile.cycles",
                samples + 3.0,
                0.0,
                MAX_PROFILE_POINTS as f64,
                "profile points in all (64 per period)",
            )?;
            let end = start_s + cycles / frequency_hz;
            let sine = Sine {
                offset_m: mm_to_m(offset_mm),
                amplitude_m: mm_to_m(amplitude_mm),
                angular_rad_s: std::f64::consts::TAU * frequency_hz,
                start_s,
                end_s: end,
            };
            let lead = params.ballscrew.lead_m / std::f64::consts::TAU;
            let limit = rpm_to_rad_s(max_speed_rpm);
            let mut demand = PositionDemand::Sine(sine);
            // Still until the start (where the demand's rate steps up), then its rate.
            let mut speed = if start_s > 0.0 { vec![(0.0, 0.0), (start_s, 0.0)] } else { vec![] };
            for k in usize::from(start_s > 0.0)..=samples as usize {
                let t = (start_s + k as f64 / (64.0 * frequency_hz)).min(end);
                let rate = if t < end { demand.at_with_rate(t).1 } else { 0.0 };
                speed.push((t, (rate / lead).clamp(-limit, limit)));
            }
            speed.push((end + hold_s, 0.0));
            speed.dedup_by(|b, a| a.0 == b.0);
            let profile = SpeedProfile::new(speed).map_err(|e| ("profile".to_string(), e.to_string()))?;
            let run_end = end + hold_s;
            position_loop(
                demand,
                profile,
                run_end,
                (bandwidth_rad_s, max_speed_rpm, max_accel_rpm_per_s),
                params,
            )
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
    let demand = SpeedProfile::new(pts).map_err(|e| ("profile.points".to_string(), e.to_string()))?;
    let end = demand.end_s();
    // The speed profile is the demand's own speed, for what reads one (the sampling check, the
    // dashboard's cycle); the loop adds its correction to it.
    let lead = params.ballscrew.lead_m / std::f64::consts::TAU;
    let limit = rpm_to_rad_s(limits.1);
    let p = demand.points();
    let mut speed: Vec<(f64, f64)> = Vec::with_capacity(p.len());
    for w in p.windows(2) {
        let v = ((w[1].1 - w[0].1) / (w[1].0 - w[0].0) / lead).clamp(-limit, limit);
        speed.push((w[0].0, v));
    }
    speed.push((end, 0.0));
    let profile = SpeedProfile::new(speed).map_err(|e| ("profile.points".to_string(), e.to_string()))?;
    position_loop(PositionDemand::Points(demand), profile, end, limits, params)
}

/// The position loop on `demand`, its own speed `profile` (rad/s) and the run's end (s), after
/// checking the loop's settings.
fn position_loop(
    demand: PositionDemand,
    profile: SpeedProfile,
    end: f64,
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
    let settle = paper_cycle::SETTLE_S.min(end);
    let w = Windows { start_s: (0.0, settle), steady_s: (settle, end) };
    let accel = rpm_to_rad_s(max_accel_rpm_per_s);
    let limit = rpm_to_rad_s(max_speed_rpm);
    Ok((profile, end, w, Some(PositionLoop::new(demand, bandwidth_rad_s, limit, accel))))
}

/// Most profile points a scenario may expand to (after `repeat`): 16 MB of profile.
pub const MAX_PROFILE_POINTS: usize = 1_000_000;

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
