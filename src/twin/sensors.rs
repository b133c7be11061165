//! What the drive measures: two phase currents (noise, a finite-resolution ADC, a finite
//! range; the third phase is minus their sum) turned into dq currents by the Park transform at the *measured* rotor angle, and the shaft
//! angle from a finite-resolution resolver, whose change over a short window is the measured
//! speed. Ideal sensors (every field zero) measure exactly and cost nothing in the loop.
//!
//! The realistic preset ([`SensorConfig::realistic`]) is typical of an aerospace servo drive
//! (docs/dataset.md, "Measurement"): phase currents digitised with 14 bits over +-100 A
//! (12.2 mA per count) with 0.1 A rms of sensor noise; a resolver read by a tracking
//! resolver-to-digital converter at 16 bits per revolution (the resolution and tracking rate of
//! converters such as Analog Devices' AD2S1210, which reaches 125 rev/s, 7500 rpm, at 16 bits);
//! speed as the angle change over 1 ms.

use crate::model::elementary::{floor, round_nearest};
#[cfg(test)]
use crate::model::park::phase_currents_sc;
use crate::model::park::{park_ab_sc, phases_ab_sc};
use nalgebra::Vector2;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use std::f64::consts::TAU;

/// Longest speed window the drive keeps, control periods.
pub const MAX_SPEED_WINDOW: u32 = 64;

/// How the drive measures; zero in a field makes that part exact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorConfig {
    /// Phase-current noise, A rms per phase.
    pub current_noise_a: f64,
    /// Phase-current ADC step, A per count (0: continuous).
    pub current_lsb_a: f64,
    /// Phase-current sensor range, +- A: readings clip there (0: unlimited).
    pub current_range_a: f64,
    /// Resolver counts per mechanical revolution (0: the exact angle and speed).
    pub position_counts: u32,
    /// Speed is the measured angle's change over this many control periods (1 to
    /// [`MAX_SPEED_WINDOW`]; used when the angle is quantised).
    pub speed_window: u32,
    /// Extra white noise on the measured speed, rad/s rms.
    pub speed_noise_rad_s: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self::IDEAL
    }
}

impl SensorConfig {
    /// Exact measurement: what the paper's simulation saw.
    pub const IDEAL: Self = Self {
        current_noise_a: 0.0,
        current_lsb_a: 0.0,
        current_range_a: 0.0,
        position_counts: 0,
        speed_window: 1,
        speed_noise_rad_s: 0.0,
    };

    /// Current range of the realistic preset, +- A.
    pub const REALISTIC_CURRENT_RANGE_A: f64 = 100.0;
    /// ADC bits of the realistic preset.
    pub const REALISTIC_CURRENT_BITS: u32 = 14;
    /// Resolver bits of the realistic preset.
    pub const REALISTIC_RESOLVER_BITS: u32 = 16;

    /// A servo drive's measurement (module docs): 14-bit currents over +-100 A with 0.1 A rms
    /// noise, a 16-bit resolver, speed over 1 ms at a control period of `ts` (s).
    pub fn realistic(ts: f64) -> Self {
        Self {
            current_noise_a: 0.1,
            current_lsb_a: Self::lsb(Self::REALISTIC_CURRENT_RANGE_A, Self::REALISTIC_CURRENT_BITS),
            current_range_a: Self::REALISTIC_CURRENT_RANGE_A,
            position_counts: 1 << Self::REALISTIC_RESOLVER_BITS,
            speed_window: ((1e-3 / ts).round() as u32).clamp(1, MAX_SPEED_WINDOW),
            speed_noise_rad_s: 0.0,
        }
    }

    /// ADC step of `bits` over +- `range_a`, A.
    pub fn lsb(range_a: f64, bits: u32) -> f64 {
        2.0 * range_a / f64::from(1u32 << bits.min(31))
    }

    /// True if nothing is measured with an error.
    pub fn is_ideal(&self) -> bool {
        self.current_noise_a == 0.0
            && self.current_lsb_a == 0.0
            && self.current_range_a == 0.0
            && self.position_counts == 0
            && self.speed_noise_rad_s == 0.0
    }

    /// Whether measuring needs the rotor's electrical angle (currents read with errors, or the
    /// angle itself quantised).
    pub fn needs_angle(&self) -> bool {
        !self.currents_exact() || self.position_counts > 0
    }

    fn currents_exact(&self) -> bool {
        self.current_noise_a == 0.0 && self.current_lsb_a == 0.0 && self.current_range_a == 0.0
    }
}

/// A measurement of one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Measured dq currents (Park transform of the measured phase currents at the measured
    /// angle), A.
    pub i_dq: Vector2<f64>,
    /// Measured mechanical speed, rad/s.
    pub speed_rad_s: f64,
}

/// The drive's sensors, with their own seeded random stream.
#[derive(Debug, Clone)]
pub struct Sensors {
    cfg: SensorConfig,
    rng: ChaCha8Rng,
    /// Angle per resolver count, rad.
    count_rad: f64,
    /// Resolver counts per radian and ADC counts per ampere (0 when exact): multiplications
    /// where the loop would divide.
    per_rad: f64,
    per_a: f64,
    /// Quantised angles of the last `speed_window` periods, rad (a ring).
    angles: [f64; MAX_SPEED_WINDOW as usize],
    /// Next slot of `angles`.
    head: usize,
    /// Periods seen, up to the window.
    filled: u32,
    window: u32,
    ts: f64,
    /// 1 / (window x ts), 1/s: the speed over a full window.
    inv_window_s: f64,
    /// Nothing is measured with an error: the measurement is the truth.
    ideal: bool,
    /// Whether the phase currents are read with noise, clipped, quantised, and whether that
    /// or the resolver makes the dq reading depend on the rotor angle: the configuration's
    /// tests, taken once.
    noisy: bool,
    clipped: bool,
    quantised: bool,
    needs_angle: bool,
}

impl Sensors {
    /// Sensors configured by `cfg` for a control period `ts` (s), seeded with `seed` (same
    /// seed, same noise, on every platform).
    pub fn new(cfg: SensorConfig, seed: u64, ts: f64) -> Self {
        let window = cfg.speed_window.clamp(1, MAX_SPEED_WINDOW);
        Self {
            cfg,
            rng: ChaCha8Rng::seed_from_u64(seed),
            count_rad: if cfg.position_counts > 0 { TAU / f64::from(cfg.position_counts) } else { 0.0 },
            per_rad: if cfg.position_counts > 0 { f64::from(cfg.position_counts) / TAU } else { 0.0 },
            per_a: if cfg.current_lsb_a > 0.0 { 1.0 / cfg.current_lsb_a } else { 0.0 },
            angles: [0.0; MAX_SPEED_WINDOW as usize],
            head: 0,
            filled: 0,
            window,
            ts,
            inv_window_s: 1.0 / (f64::from(window) * ts),
            ideal: cfg.is_ideal(),
            noisy: cfg.current_noise_a > 0.0,
            clipped: cfg.current_range_a > 0.0,
            quantised: cfg.current_lsb_a > 0.0,
            needs_angle: cfg.needs_angle(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &SensorConfig {
        &self.cfg
    }

    #[inline(always)]
    fn gauss(&mut self, sigma: f64) -> f64 {
        let z: f64 = StandardNormal.sample(&mut self.rng);
        sigma * z
    }

    /// One phase current as the ADC reads it, A.
    #[inline(always)]
    fn read_current(&mut self, i: f64) -> f64 {
        let mut x = i;
        if self.noisy {
            x += self.gauss(self.cfg.current_noise_a);
        }
        if self.clipped {
            x = x.clamp(-self.cfg.current_range_a, self.cfg.current_range_a);
        }
        if self.quantised {
            x = round_nearest(x * self.per_a) * self.cfg.current_lsb_a;
        }
        x
    }

    /// Measures true dq currents `i_dq` (A) of a motor with `pole_pairs` at mechanical angle
    /// `theta_m` (rad), whose electrical angle has sine and cosine `rotor`, turning at
    /// `speed` (rad/s).
    #[inline(always)]
    pub fn measure(
        &mut self,
        i_dq: &Vector2<f64>,
        theta_m: f64,
        rotor: (f64, f64),
        speed: f64,
        pole_pairs: f64,
    ) -> Measurement {
        if self.ideal {
            return Measurement { i_dq: *i_dq, speed_rad_s: speed };
        }
        // The resolver's angle, and from it the speed over the window.
        let (theta_meas, mut speed_meas) = if self.count_rad > 0.0 {
            let q = floor(theta_m * self.per_rad) * self.count_rad;
            let n = self.angles.len();
            let w = self.filled.min(self.window) as usize;
            let speed = if w == 0 {
                0.0
            } else {
                let old = self.angles[(self.head + n - w) % n];
                let per_s =
                    if w == self.window as usize { self.inv_window_s } else { 1.0 / (w as f64 * self.ts) };
                (q - old) * per_s
            };
            self.angles[self.head] = q;
            self.head = (self.head + 1) % n;
            self.filled = (self.filled + 1).min(self.window);
            // Mid-count: the quantiser's error is then symmetric.
            (q + 0.5 * self.count_rad, speed)
        } else {
            (theta_m, speed)
        };
        if self.cfg.speed_noise_rad_s > 0.0 {
            speed_meas += self.gauss(self.cfg.speed_noise_rad_s);
        }
        // Without current errors and with the exact angle, abc -> dq is the identity: skipped.
        let mut dq = *i_dq;
        if self.needs_angle {
            let (s, c) = rotor;
            let (a, b) = phases_ab_sc(i_dq, s, c);
            // Two phases are measured, as in most drives; the third follows from the first two
            // (a star point carries no current).
            let (a, b) = (self.read_current(a), self.read_current(b));
            // The measured angle is within a count of the true one (d <= 1.5e-4 rad at 16 bits
            // and 3 pole pairs): rotate (s, c) by the difference, to second order in d.
            let (sm, cm) = if self.count_rad > 0.0 {
                let d = pole_pairs * (theta_meas - theta_m);
                let cd = 1.0 - 0.5 * d * d;
                (s * cd + c * d, c * cd - s * d)
            } else {
                (s, c)
            };
            dq = park_ab_sc(a, b, sm, cm);
        }
        Measurement { i_dq: dq, speed_rad_s: speed_meas }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TS: f64 = 1e-4;

    #[test]
    fn ideal_is_exact_and_noise_is_seeded() {
        let i = Vector2::new(0.5, 8.0);
        let m = Sensors::new(SensorConfig::IDEAL, 1, TS).measure(&i, 0.1, (0.3f64).sin_cos(), 10.0, 3.0);
        assert_eq!(m.i_dq, i);
        assert_eq!(m.speed_rad_s, 10.0);
        let noise = SensorConfig { current_noise_a: 0.1, speed_noise_rad_s: 0.5, ..SensorConfig::IDEAL };
        let run = |seed| {
            let mut s = Sensors::new(noise, seed, TS);
            (0..2000)
                .map(|k| s.measure(&i, f64::from(k) * 0.01, (0.03 * f64::from(k)).sin_cos(), 10.0, 3.0))
                .collect::<Vec<_>>()
        };
        let (a, b, c) = (run(7), run(7), run(8));
        assert_eq!(a, b);
        assert_ne!(a, c);
        // Two measured phases (the third minus their sum): q = -(2/3)((sa - sc) a + (sb - sc) b),
        // whose squared weights average 4/3 over the angle, so the q noise is sigma sqrt(4/3).
        let var = a.iter().map(|m| (m.i_dq.y - 8.0).powi(2)).sum::<f64>() / a.len() as f64;
        assert!((var.sqrt() - 0.1 * (4.0f64 / 3.0).sqrt()).abs() < 0.01, "{}", var.sqrt());
    }

    #[test]
    fn resolver_speed_is_the_angle_change_over_the_window() {
        let cfg = SensorConfig::realistic(TS);
        assert_eq!((cfg.position_counts, cfg.speed_window), (65536, 10));
        assert!((cfg.current_lsb_a - 200.0 / 16384.0).abs() < 1e-15);
        let mut s = Sensors::new(SensorConfig { current_noise_a: 0.0, ..cfg }, 1, TS);
        let w = 100.0; // rad/s
        let count = TAU / 65536.0;
        let mut last = 0.0;
        for k in 0..200 {
            let t = f64::from(k) * TS;
            last = s.measure(&Vector2::zeros(), w * t, (3.0 * w * t).sin_cos(), w, 3.0).speed_rad_s;
        }
        // Within one count over the 1 ms window: 0.096 rad/s, by hand.
        let resolution = count / (10.0 * TS);
        assert!((resolution - 0.09587).abs() < 1e-4);
        assert!((last - w).abs() <= resolution, "{last}");
        // At standstill the speed reads exactly zero.
        let mut s = Sensors::new(cfg, 1, TS);
        for _ in 0..50 {
            assert_eq!(
                s.measure(&Vector2::new(0.0, 1.0), 0.3, (0.9f64).sin_cos(), 0.0, 3.0).speed_rad_s,
                0.0
            );
        }
    }

    #[test]
    fn currents_are_quantised_and_clipped() {
        let cfg = SensorConfig { current_lsb_a: 0.5, current_range_a: 20.0, ..SensorConfig::IDEAL };
        let mut s = Sensors::new(cfg, 1, TS);
        // At theta_e = 0 phase a carries -iq sin 0 + id cos 0 = id: 3.3 A reads 3.5 A.
        let m = s.measure(&Vector2::new(3.3, 0.0), 0.0, (0.0, 1.0), 0.0, 3.0);
        let abc = phase_currents_sc(&m.i_dq, 0.0, 1.0);
        assert!((abc.x - 3.5).abs() < 1e-12, "{abc:?}");
        // 50 A on the q axis clips every phase at 20 A: the dq reading cannot exceed the range.
        let m = s.measure(&Vector2::new(0.0, 50.0), 0.4, (1.2f64).sin_cos(), 0.0, 3.0);
        // |dq| <= (2/3) sqrt(3/2) |abc| <= (2/3) sqrt(3/2) 20 sqrt(3) = 20 sqrt(2).
        assert!(m.i_dq.norm() <= 20.0 * 2f64.sqrt() + 1e-9, "{m:?}");
    }

    #[test]
    fn realistic_current_reading_is_unbiased() {
        // Noise larger than one count dithers the quantiser: the mean of many readings is the
        // true current to well within one count.
        let mut s = Sensors::new(SensorConfig::realistic(TS), 3, TS);
        let n = 20_000;
        let mut sum = 0.0;
        for k in 0..n {
            let theta = f64::from(k) * 1e-3;
            sum += s.measure(&Vector2::new(0.0, 1.6), theta, (3.0 * theta).sin_cos(), 10.0, 3.0).i_dq.y;
        }
        let mean = sum / f64::from(n);
        assert!((mean - 1.6).abs() < 0.003, "{mean}");
    }
}
