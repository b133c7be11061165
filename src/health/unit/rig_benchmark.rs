//! The real-data benchmark on the Cranfield rig (docs/real-data.md): per load, a unit model
//! fitted to nine of the ten normal tests judges the held-out test and every faulty cycle of
//! that load, rotating over all ten; then the fault family is told from the features the unit
//! monitor computes, with the same test-wise cross-validation.

use crate::health::monitor::verdict::Reason;
use crate::health::traces::motion::Direction;
use crate::health::unit::cranfield::{Cycle, Family};
use crate::health::unit::fit::{MemTrace, fit};
use crate::health::unit::model::UnitModel;
use crate::health::unit::monitor::UnitMonitor;
use serde::Serialize;

/// Neighbours of the family classifier.
pub const K: usize = 5;
/// Features of a cycle: mean excess z and ripple (in the fit's residual rms) per direction.
pub const FEATURES: usize = 4;

/// How often one state's cycles were flagged.
#[derive(Debug, Clone, Serialize)]
pub struct StateResult {
    /// The rig's file for the state (`lackLubrication1`, ...).
    pub state: String,
    /// Its family.
    pub family: Family,
    /// Stage within the family.
    pub stage: u32,
    /// Load, kgf.
    pub load_kgf: f64,
    /// Cycles judged, counting each of the state's cycles once per fit (ten times).
    pub cycles: usize,
    /// The state's distinct cycles at this load.
    pub distinct_cycles: usize,
    /// Of the cycles judged, those not Healthy.
    pub flagged: usize,
    /// flagged / cycles.
    pub rate: f64,
}

/// How often held-out normal cycles were flagged.
#[derive(Debug, Clone, Serialize)]
pub struct NormalResult {
    /// Load, kgf.
    pub load_kgf: f64,
    /// Held-out normal cycles (each judged once, by the fit without its test).
    pub held_out_cycles: usize,
    /// Of those, not Healthy.
    pub flagged: usize,
    /// flagged / held_out_cycles.
    pub rate: f64,
}

/// The fits' quality at one load, over the ten rotations.
#[derive(Debug, Clone, Serialize)]
pub struct FitQuality {
    /// Load, kgf.
    pub load_kgf: f64,
    /// Mean R^2 extending and retracting.
    pub r2: [f64; 2],
    /// Mean residual rms, A.
    pub rms_a: [f64; 2],
    /// Mean spread of a motion's mean residual, A.
    pub spread_a: [f64; 2],
}

/// The whole benchmark.
#[derive(Debug, Clone, Serialize)]
pub struct Benchmark {
    /// Faulty states, per load.
    pub states: Vec<StateResult>,
    /// Held-out normal cycles, per load.
    pub normal: Vec<NormalResult>,
    /// The fits.
    pub fits: Vec<FitQuality>,
    /// Share of cycles (all loads) whose family the classifier named right.
    pub diagnosis_accuracy: f64,
    /// Mean of the four families' recalls.
    pub diagnosis_balanced_accuracy: f64,
    /// Accuracy per load, kgf.
    pub diagnosis_by_load: Vec<(f64, f64)>,
    /// Counts: row the true family, column the named one, in [`Family::ALL`] order.
    pub diagnosis_confusion: [[usize; 4]; 4],
}

/// What judging one cycle gave.
struct Judged {
    flagged: bool,
    features: [f64; FEATURES],
}

fn judge(model: &UnitModel, t: &MemTrace) -> Judged {
    let mut m = UnitMonitor::new(model.clone());
    for s in &t.samples {
        m.push(s);
    }
    m.finish(t.samples.last().map_or(0.0, |s| s.t_s));
    let healthy = m.verdict().is_some_and(|v| v.reason == Reason::UnitNominal);
    let mut features = [0.0; FEATURES];
    for d in Direction::ALL {
        let last = m.motions().iter().rev().find(|r| r.direction == d);
        let rms = model.direction(d).map_or(1.0, |x| x.rms_a.max(1e-9));
        if let Some(r) = last {
            features[d.index()] = r.z.unwrap_or(0.0).clamp(-100.0, 100.0);
            features[2 + d.index()] = r.ripple_a / rms;
        }
    }
    Judged { flagged: !healthy, features }
}

/// Runs the benchmark over `cycles` (all of the rig's files); `progress` hears of each load.
pub fn run(cycles: &[Cycle], mut progress: impl FnMut(&str)) -> Result<Benchmark, String> {
    let traces: Vec<MemTrace> = cycles.iter().map(Cycle::trace).collect::<Result<_, _>>()?;
    let mut loads: Vec<f64> = cycles.iter().map(|c| c.load_kgf).collect();
    loads.sort_by(|a, b| b.partial_cmp(a).unwrap_or(std::cmp::Ordering::Equal));
    loads.dedup();
    let mut states = Vec::new();
    let mut normal = Vec::new();
    let mut fits = Vec::new();
    // Per cycle: the features from the fit that held its test out.
    let mut features: Vec<Option<[f64; FEATURES]>> = vec![None; cycles.len()];
    for &load in &loads {
        progress(&format!("load {load} kgf"));
        let at: Vec<usize> = (0..cycles.len()).filter(|&i| cycles[i].load_kgf == load).collect();
        let mut tests: Vec<u32> =
            at.iter().filter(|&&i| cycles[i].family == Family::Normal).map(|&i| cycles[i].test).collect();
        tests.sort_unstable();
        tests.dedup();
        if tests.len() < 2 {
            return Err(format!(
                "load {load} kgf: normal cycles of {} test(s); the rotation needs two or more",
                tests.len()
            ));
        }
        let mut flagged = std::collections::BTreeMap::<String, (usize, usize)>::new();
        let (mut normal_n, mut normal_flagged) = (0, 0);
        let mut quality = ([0.0; 2], [0.0; 2], [0.0; 2]);
        for &held in &tests {
            let train: Vec<MemTrace> = at
                .iter()
                .filter(|&&i| cycles[i].family == Family::Normal && cycles[i].test != held)
                .map(|&i| traces[i].clone())
                .collect();
            let model = fit(&train).map_err(|e| format!("load {load} kgf without test {held}: {e}"))?;
            for d in Direction::ALL {
                if let Some(x) = model.direction(d) {
                    quality.0[d.index()] += x.r2 / tests.len() as f64;
                    quality.1[d.index()] += x.rms_a / tests.len() as f64;
                    quality.2[d.index()] += x.spread_a / tests.len() as f64;
                }
            }
            for &i in &at {
                let c = &cycles[i];
                if c.family == Family::Normal && c.test != held {
                    continue;
                }
                let j = judge(&model, &traces[i]);
                if c.test == held {
                    features[i] = Some(j.features);
                }
                if c.family == Family::Normal {
                    normal_n += 1;
                    normal_flagged += usize::from(j.flagged);
                } else {
                    let e = flagged.entry(c.file.clone()).or_default();
                    e.0 += 1;
                    e.1 += usize::from(j.flagged);
                }
            }
            // A faulty state's cycles of a test no normal test shares are still judged, by
            // every fit, above; their features come from the first fit.
            for &i in &at {
                if features[i].is_none() && !tests.contains(&cycles[i].test) {
                    features[i] = Some(judge(&model, &traces[i]).features);
                }
            }
        }
        normal.push(NormalResult {
            load_kgf: load,
            held_out_cycles: normal_n,
            flagged: normal_flagged,
            rate: normal_flagged as f64 / normal_n.max(1) as f64,
        });
        fits.push(FitQuality { load_kgf: load, r2: quality.0, rms_a: quality.1, spread_a: quality.2 });
        for f in crate::health::unit::cranfield::FILES {
            let Some(&(judged, n_flagged)) = flagged.get(f) else { continue };
            let c = cycles.iter().find(|c| c.file == f).expect("the state has cycles");
            let distinct = at.iter().filter(|&&i| cycles[i].file == f).count();
            states.push(StateResult {
                state: f.to_string(),
                family: c.family,
                stage: c.stage,
                load_kgf: load,
                cycles: judged,
                distinct_cycles: distinct,
                flagged: n_flagged,
                rate: n_flagged as f64 / judged.max(1) as f64,
            });
        }
    }
    let (confusion, by_load) = diagnose(cycles, &features, &loads);
    let total: usize = confusion.iter().flatten().sum();
    let right: usize = (0..4).map(|k| confusion[k][k]).sum();
    let recalls: Vec<f64> = (0..4)
        .filter(|&k| confusion[k].iter().sum::<usize>() > 0)
        .map(|k| confusion[k][k] as f64 / confusion[k].iter().sum::<usize>() as f64)
        .collect();
    Ok(Benchmark {
        states,
        normal,
        fits,
        diagnosis_accuracy: right as f64 / total.max(1) as f64,
        diagnosis_balanced_accuracy: recalls.iter().sum::<f64>() / recalls.len().max(1) as f64,
        diagnosis_by_load: by_load,
        diagnosis_confusion: confusion,
    })
}

/// The family k-NN, cross-validated test-wise within each load: a cycle is named by the
/// cycles of the other nine tests of its load (features standardised on those).
fn diagnose(
    cycles: &[Cycle],
    features: &[Option<[f64; FEATURES]>],
    loads: &[f64],
) -> ([[usize; 4]; 4], Vec<(f64, f64)>) {
    let mut confusion = [[0usize; 4]; 4];
    let mut by_load = Vec::new();
    for &load in loads {
        let at: Vec<usize> =
            (0..cycles.len()).filter(|&i| cycles[i].load_kgf == load && features[i].is_some()).collect();
        let (mut right, mut n) = (0, 0);
        for &i in &at {
            let train: Vec<usize> =
                at.iter().copied().filter(|&j| cycles[j].test != cycles[i].test).collect();
            if train.len() < K {
                continue;
            }
            let x = |j: usize| features[j].expect("filtered on features");
            let mut mean = [0.0; FEATURES];
            let mut sd = [0.0; FEATURES];
            for &j in &train {
                for (m, v) in mean.iter_mut().zip(x(j)) {
                    *m += v / train.len() as f64;
                }
            }
            for &j in &train {
                for (k, v) in x(j).iter().enumerate() {
                    sd[k] += (v - mean[k]).powi(2) / train.len() as f64;
                }
            }
            let sd = sd.map(|v| v.sqrt().max(1e-12));
            let q = x(i);
            let mut d: Vec<(f64, usize)> = train
                .iter()
                .map(|&j| {
                    let dist: f64 = (0..FEATURES).map(|k| ((x(j)[k] - q[k]) / sd[k]).powi(2)).sum();
                    (dist, cycles[j].family.index())
                })
                .collect();
            d.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut votes = [0usize; 4];
            for &(_, f) in &d[..K] {
                votes[f] += 1;
            }
            let top = *votes.iter().max().expect("four families");
            // Ties go to the nearest neighbour among the tied families.
            let named = d[..K].iter().find(|&&(_, f)| votes[f] == top).expect("a tied family").1;
            let truth = cycles[i].family.index();
            confusion[truth][named] += 1;
            right += usize::from(named == truth);
            n += 1;
        }
        by_load.push((load, right as f64 / n.max(1) as f64));
    }
    (confusion, by_load)
}
