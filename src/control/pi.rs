//! The discrete PI controller of every loop of the cascade.

/// A discrete PI controller (forward-Euler integral), with reference weighting on its
/// proportional path: u = kp (b r - y) + ki ∫(r - y). b = 1 is the classic 1DOF PI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pi {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain, per second.
    pub ki: f64,
    /// Weight b of the reference in the proportional path (dimensionless, 0-1).
    pub b: f64,
    /// Integrator state, in the output's unit.
    pub integral: f64,
}

impl Pi {
    /// A 1DOF PI with gains `kp`, `ki` and an empty integrator.
    pub fn new(kp: f64, ki: f64) -> Self {
        Self { kp, ki, b: 1.0, integral: 0.0 }
    }

    /// The output for error `e` if the integrator advanced by one period `ts` (s), and that
    /// new integrator value; the caller commits it only when the output is not limited
    /// (anti-windup by conditional integration).
    #[inline]
    pub fn propose(&self, e: f64, ts: f64) -> (f64, f64) {
        let integral = self.integral + self.ki * ts * e;
        (self.kp * e + integral, integral)
    }

    /// [`Pi::propose`] for reference `r` and feedback `y`, with the reference weighted by `b`
    /// in the proportional path only, so the integral still removes every steady error.
    #[inline]
    pub fn propose_weighted(&self, r: f64, y: f64, ts: f64) -> (f64, f64) {
        let integral = self.integral + self.ki * ts * (r - y);
        (self.kp * (self.b * r - y) + integral, integral)
    }
}
