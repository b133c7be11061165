//! The twin: motor, drive, ballscrew and sensors composed and stepped in fixed time steps,
//! with faults applied to the screw's condition as the run goes.

pub mod actions;
pub mod alarm_hold;
pub mod alarms;
pub mod faults;
pub mod paper;
pub mod run;
pub mod sample;
pub mod sensors;
pub mod signals;

pub use sample::Sample;

use crate::control::foc::Foc;
use crate::control::position::PositionLoop;
use crate::model::ballscrew::{Ballscrew, Condition, LoadTorque};
use crate::model::elementary::running_max;
use crate::model::mechanics::total_inertia_kg_m2;
use crate::model::params::{Params, Standstill};
use crate::model::pmsm::Pmsm;
use crate::model::profile::SpeedProfile;
use actions::{Action, FaultClass, TimedAction};
use faults::{Contact, Fault, FaultKind, FaultSchedule};
use nalgebra::Vector2;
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

/// The running twin.
#[derive(Debug, Clone)]
pub struct Twin {
    params: Params,
    motor: Pmsm,
    foc: Foc,
    screw: Ballscrew,
    base: Condition,
    condition: Condition,
    profile: SpeedProfile,
    position: Option<PositionLoop>,
    faults: FaultSchedule,
    actions: Vec<TimedAction>,
    next_action: usize,
    sensors: Sensors,
    /// 1 / (total inertia at the motor, kg m^2).
    inv_inertia: f64,
    viscous_nm_s_per_rad: f64,
    ts: f64,
    substeps: u32,
    /// Control periods done.
    k: u64,
    /// (id A, iq A).
    i: Vector2<f64>,
    /// Mechanical speed, rad/s.
    omega: f64,
    /// The speed's change over the last integration step, rad/s.
    domega: f64,
    /// Whether the last integration step was stiff (landed on the load's equilibrium).
    was_stiff: bool,
    /// Mechanical angle, rad.
    theta: f64,
    /// (sin, cos) of the electrical angle, advanced with it by small rotations and re-taken
    /// exactly every [`RESYNC_STEPS`] periods, so the sensors need no trigonometry per step.
    rotor: (f64, f64),
    /// Whether the sensors use the electrical angle at all (not with ideal sensors).
    track_rotor: bool,
    /// Integration step, s.
    h: f64,
    /// The motor's current decay over one integration step ([`Pmsm::decay`]), and over its
    /// halvings by refinement (index: halvings).
    decays: [f64; MAX_REFINEMENTS as usize + 1],
    /// The drive's one-period computation delay is on.
    delay: bool,
    /// Torque the screw holds at rest under the stick model, N m; 0 without it.
    stick_nm: f64,
    /// The last integration step ended held by the stick model.
    held: bool,
    /// The friction that held it then: the torque that would have moved it, N m.
    held_friction_nm: f64,
    /// The external force's torque counted while it held, N m.
    held_external_nm: f64,
    /// The voltage computed last period, waiting to go out (with the delay on), V.
    v_pending: Vector2<f64>,
    /// Current error per second of step and rad/s of back-EMF speed error, A / (s rad/s):
    /// p psi / min(Ld, Lq).
    emf_error_a_per_rad_s: f64,
    /// Current under which a step's error is judged against this instead, A (1 % of the
    /// current limit).
    refine_floor_a: f64,
}

/// The state one integration step changes.
#[derive(Clone, Copy)]
struct IntegrationState {
    i: Vector2<f64>,
    omega: f64,
    domega: f64,
    was_stiff: bool,
    theta: f64,
    rotor: (f64, f64),
}

/// Current error one step may make through its back-EMF, as a fraction of the current: a
/// step over it is done again in halves.
const REFINE_TOLERANCE: f64 = 1e-6;
/// Halvings a step may be refined by (64 parts).
const MAX_REFINEMENTS: u32 = 6;

/// The torque the stick model holds `screw` with at rest, N m; 0 with the smooth law.
fn stick_nm(p: &Params, screw: &Ballscrew) -> f64 {
    match p.friction.standstill {
        Standstill::Smooth => 0.0,
        Standstill::Stick => screw.breakaway_nm(),
    }
}

/// Periods between exact evaluations of the electrical angle's sin and cos.
const RESYNC_STEPS: u64 = 1024;

impl Twin {
    /// A twin at standstill at t = 0.
    pub fn new(cfg: TwinConfig) -> Self {
        let p = cfg.params;
        let motor = Pmsm::new(&p.motor);
        let inertia = total_inertia_kg_m2(&p.motor, &p.ballscrew);
        let base = Condition::from_params(&p.ballscrew);
        let mut faults = FaultSchedule::new(cfg.faults);
        let condition = faults.condition_at(0.0, &base);
        let screw = Ballscrew::new(&p.ballscrew, &p.friction, &condition);
        let stick = stick_nm(&p, &screw);
        let mut actions = cfg.actions;
        actions.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        Self {
            actions,
            next_action: 0,
            foc: Foc::new(&p.drive, motor, inertia),
            screw,
            base,
            condition,
            profile: cfg.profile,
            position: cfg.position,
            faults,
            sensors: Sensors::new(cfg.sensors, cfg.seed, p.drive.sample_time_s()),
            inv_inertia: 1.0 / inertia,
            viscous_nm_s_per_rad: p.motor.viscous_nm_s_per_rad,
            ts: p.drive.sample_time_s(),
            substeps: p.drive.substeps.max(1),
            rotor: (0.0, 1.0),
            track_rotor: cfg.sensors.needs_angle(),
            h: p.drive.sample_time_s() / f64::from(p.drive.substeps.max(1)),
            decays: std::array::from_fn(|k| {
                motor.decay(
                    p.drive.sample_time_s() / f64::from(p.drive.substeps.max(1)) / f64::from(1u32 << k),
                )
            }),
            delay: p.drive.computation_delay,
            stick_nm: stick,
            held: false,
            held_friction_nm: 0.0,
            held_external_nm: 0.0,
            v_pending: Vector2::zeros(),
            emf_error_a_per_rad_s: motor.pole_pairs * motor.flux_wb / motor.ld_h.min(motor.lq_h),
            refine_floor_a: 1e-2 * p.drive.current_limit_a,
            motor,
            params: p,
            k: 0,
            i: Vector2::zeros(),
            omega: 0.0,
            domega: 0.0,
            was_stiff: false,
            theta: 0.0,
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
        &self.profile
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
            Action::Clear(which) => self.faults.clear(now, |k| which.is_none_or(|c| FaultClass::of(k) == c)),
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
            self.screw = Ballscrew::new(&self.params.ballscrew, &self.params.friction, &c);
            self.stick_nm = stick_nm(&self.params, &self.screw);
        }
        let pp = self.motor.pole_pairs;
        // The nut's position from the screw angle (an ideal multi-turn encoder).
        let position_m = self.screw.position_m(self.theta);
        let (speed_ref, position_demand_m) = match &mut self.position {
            Some(l) => (l.speed_demand(t, position_m, self.screw.lead_per_rad(), self.ts), l.position_m(t)),
            None => (self.profile.at(t), position_m),
        };
        let theta_e = pp * self.theta;
        if self.track_rotor && self.k.is_multiple_of(RESYNC_STEPS) {
            self.rotor = theta_e.sin_cos();
        }
        let meas = self.sensors.measure(&self.i, self.theta, self.rotor, self.omega, pp);
        let cmd = self.foc.step(speed_ref, meas.speed_rad_s, &meas.i_dq, pp * meas.speed_rad_s);
        // With the delay, this period applies what was computed from the last samples.
        let v = if self.delay { std::mem::replace(&mut self.v_pending, cmd.v_dq) } else { cmd.v_dq };

        let load0 = self.screw.torque(self.omega);
        let stop = self.screw.end_stop(self.theta);
        let te = self.motor.torque_nm(&self.i);
        let sample = Sample {
            t_s: t,
            speed_ref_rad_s: speed_ref,
            speed_rad_s: self.omega,
            speed_meas_rad_s: meas.speed_rad_s,
            i_dq: self.i,
            i_dq_meas: meas.i_dq,
            theta_e_rad: theta_e,
            v_dq: v,
            iq_ref_a: cmd.iq_ref_a,
            torque_nm: te,
            motor_viscous_nm: self.viscous_nm_s_per_rad * self.omega,
            input_power_w: self.motor.input_power_w(&v, &self.i),
            copper_loss_w: self.motor.copper_loss_w(&self.i),
            mech_power_w: te * self.omega,
            stored_energy_j: self.motor.stored_energy_j(&self.i),
            // Held at rest, friction takes up exactly the torque that would move the screw (the
            // smooth law's value there is 0): the columns say what holds it.
            friction_torque_nm: if self.held { self.held_friction_nm } else { load0.friction_nm },
            load_torque_nm: if self.held { self.held_external_nm } else { load0.external_nm },
            position_m,
            position_demand_m,
            end_stop_force_n: stop.map_or(0.0, |s| s.force_n(self.omega, self.screw.lead_per_rad())),
            at_end_stop: stop.is_some(),
            current_limited: cmd.current_limited,
            voltage_saturated: cmd.voltage_saturated,
        };

        let (h, decay) = (self.h, self.decays[0]);
        let mut load = load0;
        for n in 0..self.substeps {
            if n > 0 {
                load = self.screw.torque(self.omega);
            }
            self.advance_refined(&v, &load, h, decay, 0);
        }
        self.k += 1;
        sample
    }

    /// One integration step of length `h` (s), refined where it cannot follow the speed (a
    /// step load on a rotor at rest, a breakaway): there the back-EMF it assumed departs from
    /// the step's own mean speed, and past a tolerance the step is done again as two halves,
    /// down to [`MAX_REFINEMENTS`] halvings. Smooth stretches of a run never refine, so the
    /// fixed step stays the rule, and the refinement allocates nothing.
    // Inlined into the step, with the refinement out of line: the floats live across a call
    // are spilled to memory around it (the System V ABI keeps no vector register across a
    // call), which cost about a tenth of a period's instructions while this was a call.
    #[inline(always)]
    fn advance_refined(&mut self, v: &Vector2<f64>, load: &LoadTorque, h: f64, decay: f64, depth: u32) {
        let start = self.integration_state();
        let used = self.advance(v, load, h, decay);
        let error_a = (used - 0.5 * (start.omega + self.omega)).abs() * self.emf_error_a_per_rad_s * h;
        // The floor alone passes most steps, without the norm's square root.
        if depth < MAX_REFINEMENTS
            && error_a > REFINE_TOLERANCE * self.refine_floor_a
            && error_a > REFINE_TOLERANCE * (self.i.norm() + self.refine_floor_a)
        {
            self.refine(start, v, load, h, depth);
        }
    }

    /// Does the step from `start` again as two halves of `h` (s) (see [`Twin::advance_refined`]).
    #[cold]
    #[inline(never)]
    fn refine(&mut self, start: IntegrationState, v: &Vector2<f64>, load: &LoadTorque, h: f64, depth: u32) {
        self.restore(start);
        // The extrapolation is per step: half a step changes the speed by half as much.
        self.domega *= 0.5;
        let (h2, decay2) = (0.5 * h, self.decays[depth as usize + 1]);
        self.advance_refined(v, load, h2, decay2, depth + 1);
        let load = self.screw.torque(self.omega);
        self.advance_refined(v, &load, h2, decay2, depth + 1);
        self.domega *= 2.0;
    }

    /// What one integration step changes, to undo it.
    #[inline]
    fn integration_state(&self) -> IntegrationState {
        IntegrationState {
            i: self.i,
            omega: self.omega,
            domega: self.domega,
            was_stiff: self.was_stiff,
            theta: self.theta,
            rotor: self.rotor,
        }
    }

    fn restore(&mut self, s: IntegrationState) {
        (self.i, self.omega, self.domega, self.was_stiff, self.theta, self.rotor) =
            (s.i, s.omega, s.domega, s.was_stiff, s.theta, s.rotor);
    }

    /// One integration step of length `h` (s) with the voltage held (zero-order hold): the
    /// exact solution for the currents at the extrapolated mid-step speed, then a linearly
    /// implicit step for the speed (trapezoidal where that is stable without ringing, landing
    /// on the equilibrium where friction around standstill is steeper). Returns the speed the
    /// back-EMF was taken at, rad/s.
    #[inline(always)]
    fn advance(&mut self, v: &Vector2<f64>, load: &LoadTorque, h: f64, decay: f64) -> f64 {
        let m = &self.motor;
        let b = self.viscous_nm_s_per_rad;
        // An end stop is a spring and damper on the nut, taken implicitly (the spring through
        // the angle the step is about to cover), so any stiffness is stable at any step.
        let mut resisting = load.friction_nm + load.external_nm + b * self.omega;
        let mut stiff = load.slope_nm_s_per_rad + b;
        if let Some(stop) = self.screw.end_stop(self.theta) {
            let lead = self.screw.lead_per_rad();
            resisting += stop.torque_nm(self.omega, lead) + stop.stiffness_nm_per_rad * h * self.omega;
            stiff += stop.damping_nm_s_per_rad + h * stop.stiffness_nm_per_rad;
        }
        let stiff = stiff * self.inv_inertia;
        // The theta method: weight 1/2 (the trapezoidal rule, second order) while h x stiff <= 2,
        // past that the weight that lands on the linearised equilibrium, so the speed never
        // rings. The Stribeck fall's negative slope is taken as well (second order through the
        // breakaway), but never so far that the denominator drops under 1/2.
        // `gain` is h / (J (1 + weight h stiff)).
        let x = h * stiff;
        let gain = h * self.inv_inertia / if x <= 2.0 { 1.0 + 0.5 * running_max(-1.0, x) } else { x };
        let i0 = self.i;
        // The back-EMF at the mid-step speed, extrapolated from the last step's change: at the
        // step's start speed it would lag by h/2, an error of first order in h (1 % in the first
        // period of a motor back-driven from rest). A predictor from this step's starting torque
        // does no better on the convergence test and costs a fifth of the throughput, as the
        // current step then waits for it.
        let mid = self.omega + 0.5 * self.domega;
        // The theta method weighs the step's end torque as it weighs its end speed: a stiff
        // step lands on the equilibrium under the torque at its end, not at its middle (a lag
        // of h/2, first order, where friction around standstill follows a rising current),
        // leaning towards it by 1/2 - 1/x.
        let speed_step = |i1: &Vector2<f64>| {
            let te = m.torque_nm(&((i0 + i1) * 0.5));
            let te_theta =
                if x <= 2.0 { te } else { te + (0.5 - 1.0 / x) * (m.torque_nm(i1) - m.torque_nm(&i0)) };
            (te, self.omega + gain * (te_theta - resisting))
        };
        let mut used = mid;
        let mut i1 = m.step_currents_with(&i0, v, m.pole_pairs * mid, h, decay);
        let (te, mut omega1) = speed_step(&i1);
        // Karnopp stick band: ending the step at rest, inside the regularisation band (where
        // the stick model's friction direction is still rising to its full value, so a slow
        // screw would settle into a creep there) or across zero, while the torque that would
        // move it either way is below breakaway, the screw holds: friction takes up the
        // drive's torque exactly. The external force counts as it would in each direction
        // (through 1/eta driven against, through eta back-driving), not by its blend at rest.
        // Judged first, so a held step keeps its currents (from rest, with no back-EMF: `mid`
        // is 0).
        let resting = self.stick_nm > 0.0
            && (self.omega == 0.0
                || omega1.abs() < self.screw.regularisation_rad_s()
                || omega1 * self.omega < 0.0);
        let drive = te - b * self.omega;
        // The columns report the external torque nearest the drive's, so friction reports the
        // least it must hold (never over breakaway) and the columns still balance at rest.
        let external = if resting { self.screw.external_at_rest_nm(drive) } else { 0.0 };
        let held = resting && (drive - external).abs() <= self.stick_nm;
        self.held = held;
        if held {
            omega1 = 0.0;
            self.held_external_nm = external;
            self.held_friction_nm = drive - external;
            // Held: the next step starts from rest, not from this step's change.
            self.domega = 0.0;
            self.was_stiff = false;
        } else {
            if x > 2.0 && !self.was_stiff {
                // A jump onto the equilibrium: the speed gets there within the step, relaxing
                // with the time constant h / x, so the back-EMF over the step is that
                // exponential's mean, not the start speed (an error of first order in h after
                // a step load).
                let mean = omega1 - (omega1 - self.omega) * (1.0 - (-x).exp()) / x;
                i1 = m.step_currents_with(&i0, v, m.pole_pairs * mean, h, decay);
                omega1 = speed_step(&i1).1;
                used = mean;
            }
            // The first stiff step's change is a jump onto the equilibrium (a seizure's friction,
            // a steep damper inside the regularisation band, lands the rotor there within
            // microseconds), not a trend to extrapolate into the next step's back-EMF; the
            // following ones track the equilibrium as it moves.
            self.domega = if x <= 2.0 || self.was_stiff { omega1 - self.omega } else { 0.0 };
            self.was_stiff = x > 2.0;
        }
        let dtheta = 0.5 * h * (self.omega + omega1);
        self.theta += dtheta;
        if self.track_rotor {
            let (sd, cd) = crate::model::elementary::small_sin_cos(m.pole_pairs * dtheta);
            let (s, c) = self.rotor;
            self.rotor = (s * cd + c * sd, c * cd - s * sd);
        }
        self.omega = omega1;
        self.i = i1;
        used
    }
}
