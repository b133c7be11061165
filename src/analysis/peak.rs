//! How the paper's peak-current features are taken from a sampled signal: the largest mean of
//! consecutive blocks lying inside a time window. On a measured current the raw maximum would
//! be the largest noise spike (+0.6 A at 1500 rpm with the realistic sensors); a 20 ms mean
//! removes it, and with ideal sensors agrees with the raw maximum to the steady-state ripple.

use crate::model::elementary::running_max;

/// Averaging block of the steady-state peak, s.
pub const STEADY_BLOCK_S: f64 = 0.02;
/// Averaging block of the start-up peak, s.
pub const START_BLOCK_S: f64 = 1e-3;

/// The largest mean of consecutive `len`-sample blocks lying inside a time window.
#[derive(Debug, Clone, Copy)]
pub struct BlockPeak {
    from_s: f64,
    to_s: f64,
    len: u32,
    count: u32,
    sum: f64,
    peak: f64,
}

impl BlockPeak {
    /// Blocks of `block_s` (s) of samples `ts` (s) apart inside [`from_s`, `to_s`).
    pub fn new(from_s: f64, to_s: f64, block_s: f64, ts: f64) -> Self {
        let len = ((block_s / ts).round() as u32).max(1);
        Self { from_s, to_s, len, count: 0, sum: 0.0, peak: f64::NEG_INFINITY }
    }

    /// Takes the sample `x` at time `t_s`.
    #[inline]
    pub fn push(&mut self, t_s: f64, x: f64) {
        if t_s < self.from_s || t_s >= self.to_s {
            // A block cut by the window's edge does not count.
            self.count = 0;
            self.sum = 0.0;
            return;
        }
        self.sum += x;
        self.count += 1;
        if self.count == self.len {
            self.peak = running_max(self.peak, self.sum / f64::from(self.len));
            self.count = 0;
            self.sum = 0.0;
        }
    }

    /// The largest block mean, if a whole block fell inside the window.
    pub fn peak(&self) -> Option<f64> {
        self.peak.is_finite().then_some(self.peak)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_peak_counts_whole_blocks_inside_the_window() {
        let ts = 1e-3;
        let mut p = BlockPeak::new(1.0, 2.0, 0.01, ts);
        for k in 0..3000 {
            let t = f64::from(k) / 1000.0;
            // A 5 ms spike at 1.5 s is halved by the 10 ms mean; a bigger one outside counts not.
            let x = if (1.5..1.505).contains(&t) {
                3.0
            } else if t > 2.2 {
                9.0
            } else {
                1.0
            };
            p.push(t, x);
        }
        assert!((p.peak().unwrap() - 2.0).abs() < 1e-9, "{:?}", p.peak());
        assert_eq!(BlockPeak::new(1.0, 1.005, 0.01, ts).peak(), None);
    }
}
