//! What the drive measures: phase currents (with optional seeded Gaussian noise) turned into dq
//! currents by the Park transform, and shaft speed.

use crate::model::park::{park, phase_currents};
use nalgebra::{Vector2, Vector3};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// Sensor noise levels (standard deviations); zero switches a channel's noise off.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoiseConfig {
    /// Phase-current noise, A rms.
    pub current_a: f64,
    /// Speed noise, rad/s rms.
    pub speed_rad_s: f64,
}

/// A measurement of one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Measured dq currents (Park transform of the measured phase currents), A.
    pub i_dq: Vector2<f64>,
    /// Measured mechanical speed, rad/s.
    pub speed_rad_s: f64,
}

/// The drive's sensors, with their own seeded random stream.
#[derive(Debug, Clone)]
pub struct Sensors {
    noise: NoiseConfig,
    rng: ChaCha8Rng,
}

impl Sensors {
    /// Sensors with `noise`, seeded with `seed` (same seed, same noise, on every platform).
    pub fn new(noise: NoiseConfig, seed: u64) -> Self {
        Self { noise, rng: ChaCha8Rng::seed_from_u64(seed) }
    }

    fn gauss(&mut self, sigma: f64) -> f64 {
        let z: f64 = StandardNormal.sample(&mut self.rng);
        sigma * z
    }

    /// Measures true dq currents `i_dq` (A) at electrical angle `theta_e` (rad) and speed
    /// `speed` (rad/s).
    #[inline]
    pub fn measure(&mut self, i_dq: &Vector2<f64>, theta_e: f64, speed: f64) -> Measurement {
        // Without noise abc -> dq is the identity, so the transforms are skipped in the hot loop.
        let mut dq = *i_dq;
        if self.noise.current_a > 0.0 {
            let s = self.noise.current_a;
            let i_abc =
                phase_currents(i_dq, theta_e) + Vector3::new(self.gauss(s), self.gauss(s), self.gauss(s));
            let m = park(&i_abc, theta_e);
            dq = Vector2::new(m.x, m.y);
        }
        let speed_rad_s =
            if self.noise.speed_rad_s > 0.0 { speed + self.gauss(self.noise.speed_rad_s) } else { speed };
        Measurement { i_dq: dq, speed_rad_s }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noiseless_is_exact_and_noise_is_seeded() {
        let i = Vector2::new(0.5, 8.0);
        let m = Sensors::new(NoiseConfig::default(), 1).measure(&i, 0.3, 10.0);
        assert_eq!(m.i_dq, i);
        assert_eq!(m.speed_rad_s, 10.0);
        let noise = NoiseConfig { current_a: 0.1, speed_rad_s: 0.5 };
        let run = |seed| {
            let mut s = Sensors::new(noise, seed);
            (0..2000).map(|k| s.measure(&i, f64::from(k) * 0.01, 10.0)).collect::<Vec<_>>()
        };
        let (a, b, c) = (run(7), run(7), run(8));
        assert_eq!(a, b);
        assert_ne!(a, c);
        // The phase noise reaches dq with variance 2/3 of sigma^2 per axis (amplitude-invariant).
        let var = a.iter().map(|m| (m.i_dq.y - 8.0).powi(2)).sum::<f64>() / a.len() as f64;
        assert!((var.sqrt() - 0.1 * (2.0f64 / 3.0).sqrt()).abs() < 0.01, "{}", var.sqrt());
    }
}
