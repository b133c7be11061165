//! The `[sensors]` and `[noise]` tables: how the drive measures, a preset and its overrides.

use super::error::{FieldError, clip};
use super::validate;
use crate::twin::sensors::{MAX_SPEED_WINDOW, SensorConfig};
use crate::units::rpm_to_rad_s;
use serde::Deserialize;

#[derive(Debug, Clone, Copy, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct NoiseFile {
    #[serde(default)]
    pub(super) current_a: f64,
    #[serde(default)]
    pub(super) speed_rpm: f64,
}

/// `[sensors]`: a measurement model ("ideal", the default, or "realistic": [`SensorConfig`])
/// and overrides of its parts.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SensorsFile {
    model: Option<String>,
    current_noise_a: Option<f64>,
    current_bits: Option<f64>,
    current_range_a: Option<f64>,
    resolver_bits: Option<f64>,
    speed_window: Option<f64>,
}

/// The measurement of `[sensors]` (a model and overrides) and `[noise]` (extra noise) for a
/// control period `ts` (s).
pub(super) fn build_sensors(f: &SensorsFile, noise: &NoiseFile, ts: f64) -> Result<SensorConfig, FieldError> {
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
    c.speed_noise_rad_s += rpm_to_rad_s(noise.speed_rpm);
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
        let max = f64::from(MAX_SPEED_WINDOW);
        validate::integer("sensors.speed_window", w, 1.0, max, "control periods")?;
        c.speed_window = w as u32;
    }
    Ok(c)
}
