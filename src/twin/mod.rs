//! The twin: the plant (motor and ballscrew, [`crate::model::plant`]) and the drive
//! ([`crate::control::drive`]) composed through the sensors and stepped in fixed time steps,
//! with faults applied to the screw's condition as the run goes.

pub mod actions;
pub mod alarm_hold;
pub mod alarms;
pub mod fault_states;
pub mod faults;
pub mod paper;
pub mod run;
pub mod sample;
pub mod sensors;
pub mod signals;

pub use sample::Sample;

use crate::control::drive::Drive;
use crate::control::position::PositionLoop;
use crate::model::ballscrew::Condition;
use crate::model::mechanics::total_inertia_kg_m2;
use crate::model::params::Params;
use crate::model::plant::Plant;
use crate::model::profile::SpeedProfile;
use actions::{Action, FaultFamily, TimedAction};
use faults::{Contact, Fault, FaultKind, FaultSchedule};
use sensors::{SensorConfig, Sensors};

/// Everything a run needs, in SI units.
#[derive(Debug, Clone)]
pub struct TwinConfig {
    /// Model parameters.
    pub params: Params,
    /// Speed demand (ignored while `position` is set).
    pub profile: SpeedProfile,
    /// Position control of the nut: when set, its loop gives the speed demand.
    pub position: Option<PositionLoop>,
    /// Scheduled faults.
    pub faults: Vec<Fault>,
    /// How the drive measures currents and speed.
    pub sensors: SensorConfig,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// Operator actions applied at their times, as if typed at the dashboard.
    pub actions: Vec<TimedAction>,
}

/// The running twin: the plant and the drive composed, with faults applied to the screw's
/// condition and the drive's sensors between them.
#[derive(Debug, Clone)]
pub struct Twin {
    params: Params,
    plant: Plant,
    drive: Drive,
    base: Condition,
    condition: Condition,
    faults: FaultSchedule,
    actions: Vec<TimedAction>,
    next_action: usize,
    sensors: Sensors,
    /// Whether the sensors use the electrical angle at all (not with ideal sensors).
    track_rotor: bool,
    /// Control period, s.
    ts: f64,
    /// Control periods done.
    k: u64,
}

/// Periods between exact evaluations of the electrical angle's sin and cos.
const RESYNC_STEPS: u64 = 1024;

impl Twin {
    /// A twin at standstill at t = 0.
    pub fn new(cfg: TwinConfig) -> Self {
        let p = cfg.params;
        let base = Condition::from_params(&p.ballscrew);
        let mut faults = FaultSchedule::new(cfg.faults);
        let condition = faults.condition_at(0.0, &base);
        let track_rotor = cfg.sensors.needs_angle();
        let plant = Plant::new(&p, &condition, track_rotor);
        let inertia = total_inertia_kg_m2(&p.motor, &p.ballscrew);
        let drive = Drive::new(&p.drive, *plant.motor(), inertia, cfg.profile, cfg.position);
        let mut actions = cfg.actions;
        actions.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        Self {
            actions,
            next_action: 0,
            plant,
            drive,
            base,
            condition,
            faults,
            sensors: Sensors::new(cfg.sensors, cfg.seed, p.drive.sample_time_s()),
            track_rotor,
            ts: p.drive.sample_time_s(),
            params: p,
            k: 0,
        }
    }

    /// The parameters the twin was built with.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The screw's condition now, faults included.
    pub fn condition(&self) -> &Condition {
        &self.condition
    }

    /// The condition the faults scheduled so far give at the present time: what the next step
    /// runs on. It differs from [`Twin::condition`] between an injection and that step (a
    /// paused dashboard).
    pub fn scheduled_condition(&self) -> Condition {
        self.faults.condition_of(self.time_s(), &self.base)
    }

    /// The speed profile.
    pub fn profile(&self) -> &SpeedProfile {
        self.drive.profile()
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.k as i64 as f64 * self.ts
    }

    /// Control period, s.
    pub fn sample_time_s(&self) -> f64 {
        self.ts
    }

    /// Control periods left before [`Twin::time_s`] reaches `end_s` (s): those whose start
    /// lies before it, counted as the time itself is (period count x period).
    pub fn periods_before(&self, end_s: f64) -> u64 {
        let at = |k: u64| k as f64 * self.ts;
        let mut m = (end_s / self.ts).ceil().max(0.0) as u64;
        while m > self.k && at(m - 1) >= end_s {
            m -= 1;
        }
        while m < u64::MAX && at(m) < end_s {
            m += 1;
        }
        m.saturating_sub(self.k)
    }

    /// Adds a fault now or later (the dashboard's injections).
    pub fn inject(&mut self, fault: Fault) {
        let now = self.time_s();
        self.faults.push(fault, now);
    }

    /// Applies an operator action at the current time; returns how many faults it touched.
    pub fn apply(&mut self, action: &Action) -> usize {
        let now = self.time_s();
        match *action {
            Action::Inject { kind, ramp_s, duration_s } => {
                self.inject(Fault { kind, at_s: now, ramp_s, until_s: duration_s.map(|d| now + d) });
                1
            }
            Action::Clear(which) => self.faults.clear(now, |k| which.is_none_or(|c| FaultFamily::of(k) == c)),
        }
    }

    /// The faults scheduled so far (scenario faults, actions and injections).
    pub fn faults(&self) -> &[Fault] {
        self.faults.faults()
    }

    /// What one more jam of `severity` (0-1) at `contact` amounts to now: a jam onset while the
    /// jam scheduled there is short of full, a seizure once it is full (at both contacts: once
    /// both are). Read from the schedule, not the condition, so that steps asked for within
    /// one control period all count.
    pub fn jam_step(&self, contact: Contact, severity: f64) -> FaultKind {
        let (nut, screw) = self.faults.jam_severity(self.time_s());
        let now = match contact {
            Contact::Nut => nut,
            Contact::Screw => screw,
            Contact::Both => nut.min(screw),
        };
        if now >= 1.0 - 1e-9 { FaultKind::Seizure } else { FaultKind::Jam { contact, severity } }
    }

    /// Advances one control period and returns the signals at its start.
    // Always inlined into the run loop: it returns a sample of some 230 bytes, which an outlined
    // call writes out and the loop reads back every period (2 to 3 % of a run's instructions).
    #[inline(always)]
    pub fn step(&mut self) -> Sample {
        // Time from the step count, so that long runs do not accumulate rounding (through i64,
        // which converts in one instruction where u64 takes several; 2^63 periods are never
        // reached).
        let t = self.k as i64 as f64 * self.ts;
        while self.next_action < self.actions.len() && t >= self.actions[self.next_action].at_s {
            let a = self.actions[self.next_action].action;
            self.apply(&a);
            self.next_action += 1;
        }
        if let Some(c) = self.faults.update(t, &self.base)
            && c != self.condition
        {
            self.condition = c;
            self.plant.set_condition(&self.params, &c);
        }
        let plant = &self.plant;
        let screw = plant.screw();
        let pp = plant.motor().pole_pairs;
        let (theta, omega, i) = (plant.angle_rad(), plant.speed_rad_s(), *plant.current());
        // The nut's position from the screw angle (an ideal multi-turn encoder).
        let position_m = screw.position_m(theta);
        let (speed_ref, position_demand_m) = self.drive.demand(t, position_m, screw.lead_per_rad(), self.ts);
        let theta_e = pp * theta;
        if self.track_rotor && self.k.is_multiple_of(RESYNC_STEPS) {
            self.plant.resync_rotor();
        }
        let plant = &self.plant;
        let (screw, motor) = (plant.screw(), plant.motor());
        let meas = self.sensors.measure(&i, theta, plant.rotor(), omega, pp);
        let (cmd, v) = self.drive.control(speed_ref, meas.speed_rad_s, &meas.i_dq, pp * meas.speed_rad_s);

        let load0 = screw.torque(omega);
        let stop = plant.end_stop();
        let te = motor.torque_nm(&i);
        let (friction_nm, external_nm) = plant.load_reported(&load0);
        let sample = Sample {
            t_s: t,
            speed_ref_rad_s: speed_ref,
            speed_rad_s: omega,
            speed_meas_rad_s: meas.speed_rad_s,
            i_dq: i,
            i_dq_meas: meas.i_dq,
            theta_e_rad: theta_e,
            v_dq: v,
            iq_ref_a: cmd.iq_ref_a,
            torque_nm: te,
            motor_viscous_nm: plant.motor_viscous_nm(),
            input_power_w: motor.input_power_w(&v, &i),
            copper_loss_w: motor.copper_loss_w(&i),
            mech_power_w: te * omega,
            stored_energy_j: motor.stored_energy_j(&i),
            // Held at rest, friction takes up exactly the torque that would move the screw: the
            // columns say what holds it.
            friction_torque_nm: friction_nm,
            load_torque_nm: external_nm,
            position_m,
            position_demand_m,
            end_stop_force_n: stop.map_or(0.0, |s| s.force_n(omega, screw.lead_per_rad())),
            at_end_stop: stop.is_some(),
            current_limited: cmd.current_limited,
            voltage_saturated: cmd.voltage_saturated,
        };
        self.plant.step(&v, load0);
        self.k += 1;
        sample
    }
}
