//! The plant's state and its integrator: the motor's currents, the rotor's speed and angle,
//! and the ballscrew that loads it, stepped through one control period under a held voltage.
//! Exact for the currents over each step, linearly implicit for the speed, refined where a step
//! cannot follow it. The drive that sets the voltage is [`crate::control`]; the twin composes
//! the two with faults and sensors.

use super::ballscrew::{Ballscrew, Condition, EndStopLoad, LoadTorque};
use super::elementary::running_max;
use super::mechanics::total_inertia_kg_m2;
use super::params::{Params, Standstill};
use super::pmsm::Pmsm;
use nalgebra::Vector2;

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

/// The motor and the screw it drives, with their state.
#[derive(Debug, Clone)]
pub struct Plant {
    motor: Pmsm,
    screw: Ballscrew,
    /// 1 / (total inertia at the motor, kg m^2).
    inv_inertia: f64,
    /// The motor's own viscous friction, N m s/rad.
    viscous_nm_s_per_rad: f64,
    /// Integration steps per control period.
    substeps: u32,
    /// Integration step, s.
    h: f64,
    /// The motor's current decay over one integration step ([`Pmsm::decay`]), and over its
    /// halvings by refinement (index: halvings).
    decays: [f64; MAX_REFINEMENTS as usize + 1],
    /// Torque the screw holds at rest under the stick model, N m; 0 without it.
    stick_nm: f64,
    /// The last integration step ended held by the stick model.
    held: bool,
    /// The friction that held it then: the torque that would have moved it, N m.
    held_friction_nm: f64,
    /// The external force's torque counted while it held, N m.
    held_external_nm: f64,
    /// Current error per second of step and rad/s of back-EMF speed error, A / (s rad/s):
    /// p psi / min(Ld, Lq).
    emf_error_a_per_rad_s: f64,
    /// Current under which a step's error is judged against this instead, A (1 % of the
    /// current limit).
    refine_floor_a: f64,
    /// Whether the electrical angle's (sin, cos) is advanced with the angle (the sensors use
    /// it; not with ideal sensors).
    track_rotor: bool,
    /// What an integration step changes.
    s: IntegrationState,
}

/// The state one integration step changes, kept whole so that a refined step restores it.
#[derive(Debug, Clone, Copy)]
struct IntegrationState {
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
    /// (sin, cos) of the electrical angle, advanced with it by small rotations; re-taken
    /// exactly by [`Plant::resync_rotor`].
    rotor: (f64, f64),
}

impl Plant {
    /// The plant of `p` at standstill, its screw in `condition`; `track_rotor` keeps the
    /// electrical angle's sin and cos for sensors that need them.
    pub fn new(p: &Params, condition: &Condition, track_rotor: bool) -> Self {
        let motor = Pmsm::new(&p.motor);
        let screw = Ballscrew::new(&p.ballscrew, &p.friction, condition);
        let ts = p.drive.sample_time_s();
        let substeps = p.drive.substeps.max(1);
        let h = ts / f64::from(substeps);
        Self {
            inv_inertia: 1.0 / total_inertia_kg_m2(&p.motor, &p.ballscrew),
            viscous_nm_s_per_rad: p.motor.viscous_nm_s_per_rad,
            substeps,
            h,
            decays: std::array::from_fn(|k| motor.decay(ts / f64::from(substeps) / f64::from(1u32 << k))),
            stick_nm: stick_nm(p, &screw),
            held: false,
            held_friction_nm: 0.0,
            held_external_nm: 0.0,
            emf_error_a_per_rad_s: motor.pole_pairs * motor.flux_wb / motor.ld_h.min(motor.lq_h),
            refine_floor_a: 1e-2 * p.drive.current_limit_a,
            track_rotor,
            s: IntegrationState {
                i: Vector2::zeros(),
                omega: 0.0,
                domega: 0.0,
                was_stiff: false,
                theta: 0.0,
                rotor: (0.0, 1.0),
            },
            motor,
            screw,
        }
    }

    /// The screw in `condition` from now on (a fault moved it).
    pub fn set_condition(&mut self, p: &Params, condition: &Condition) {
        self.screw = Ballscrew::new(&p.ballscrew, &p.friction, condition);
        self.stick_nm = stick_nm(p, &self.screw);
    }

    /// The motor.
    #[inline(always)]
    pub fn motor(&self) -> &Pmsm {
        &self.motor
    }

    /// The screw as the motor sees it.
    #[inline(always)]
    pub fn screw(&self) -> &Ballscrew {
        &self.screw
    }

    /// The currents (id, iq), A.
    #[inline(always)]
    pub fn current(&self) -> &Vector2<f64> {
        &self.s.i
    }

    /// The mechanical speed, rad/s.
    #[inline(always)]
    pub fn speed_rad_s(&self) -> f64 {
        self.s.omega
    }

    /// The mechanical angle, rad.
    #[inline(always)]
    pub fn angle_rad(&self) -> f64 {
        self.s.theta
    }

    /// The electrical angle's (sin, cos).
    #[inline(always)]
    pub fn rotor(&self) -> (f64, f64) {
        self.s.rotor
    }

    /// Takes the electrical angle's sin and cos exactly again, clearing the small rotations'
    /// rounding.
    #[inline(always)]
    pub fn resync_rotor(&mut self) {
        self.s.rotor = (self.motor.pole_pairs * self.s.theta).sin_cos();
    }

    /// The motor's viscous friction at the present speed, N m.
    #[inline(always)]
    pub fn motor_viscous_nm(&self) -> f64 {
        self.viscous_nm_s_per_rad * self.s.omega
    }

    /// The nut's end stop, when it is on one.
    #[inline(always)]
    pub fn end_stop(&self) -> Option<EndStopLoad> {
        self.screw.end_stop(self.s.theta)
    }

    /// The screw's friction and external torques on the motor at the present speed, N m; held
    /// at rest by the stick model, the torques that hold it (the smooth law's value there is
    /// 0), so that the torques still balance.
    #[inline(always)]
    pub fn load_reported(&self, load: &LoadTorque) -> (f64, f64) {
        if self.held {
            (self.held_friction_nm, self.held_external_nm)
        } else {
            (load.friction_nm, load.external_nm)
        }
    }

    /// One control period under the voltage `v` (V, dq), the screw's torque at its start
    /// `load0` (as [`Ballscrew::torque`] gives it at the present speed).
    #[inline(always)]
    pub fn step(&mut self, v: &Vector2<f64>, load0: LoadTorque) {
        let (h, decay) = (self.h, self.decays[0]);
        let mut load = load0;
        for n in 0..self.substeps {
            if n > 0 {
                load = self.screw.torque(self.s.omega);
            }
            self.advance_refined(v, &load, h, decay, 0);
        }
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
        let error_a = (used - 0.5 * (start.omega + self.s.omega)).abs() * self.emf_error_a_per_rad_s * h;
        // The floor alone passes most steps, without the norm's square root.
        if depth < MAX_REFINEMENTS
            && error_a > REFINE_TOLERANCE * self.refine_floor_a
            && error_a > REFINE_TOLERANCE * (self.s.i.norm() + self.refine_floor_a)
        {
            self.refine(start, v, load, h, depth);
        }
    }

    /// Does the step from `start` again as two halves of `h` (s) (see [`Plant::advance_refined`]).
    #[cold]
    #[inline(never)]
    fn refine(&mut self, start: IntegrationState, v: &Vector2<f64>, load: &LoadTorque, h: f64, depth: u32) {
        self.restore(start);
        // The extrapolation is per step: half a step changes the speed by half as much.
        self.s.domega *= 0.5;
        let (h2, decay2) = (0.5 * h, self.decays[depth as usize + 1]);
        self.advance_refined(v, load, h2, decay2, depth + 1);
        let load = self.screw.torque(self.s.omega);
        self.advance_refined(v, &load, h2, decay2, depth + 1);
        self.s.domega *= 2.0;
    }

    /// What one integration step changes, to undo it.
    #[inline]
    fn integration_state(&self) -> IntegrationState {
        self.s
    }

    fn restore(&mut self, s: IntegrationState) {
        self.s = s;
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
        let mut resisting = load.friction_nm + load.external_nm + b * self.s.omega;
        let mut stiff = load.slope_nm_s_per_rad + b;
        if let Some(stop) = self.screw.end_stop(self.s.theta) {
            let lead = self.screw.lead_per_rad();
            resisting += stop.torque_nm(self.s.omega, lead) + stop.stiffness_nm_per_rad * h * self.s.omega;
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
        let i0 = self.s.i;
        // The back-EMF at the mid-step speed, extrapolated from the last step's change: at the
        // step's start speed it would lag by h/2, an error of first order in h (1 % in the first
        // period of a motor back-driven from rest). A predictor from this step's starting torque
        // does no better on the convergence test and costs a fifth of the throughput, as the
        // current step then waits for it.
        let mid = self.s.omega + 0.5 * self.s.domega;
        // The theta method weighs the step's end torque as it weighs its end speed: a stiff
        // step lands on the equilibrium under the torque at its end, not at its middle (a lag
        // of h/2, first order, where friction around standstill follows a rising current),
        // leaning towards it by 1/2 - 1/x.
        let speed_step = |i1: &Vector2<f64>| {
            let te = m.torque_nm(&((i0 + i1) * 0.5));
            let te_theta =
                if x <= 2.0 { te } else { te + (0.5 - 1.0 / x) * (m.torque_nm(i1) - m.torque_nm(&i0)) };
            (te, self.s.omega + gain * (te_theta - resisting))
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
            && (self.s.omega == 0.0
                || omega1.abs() < self.screw.regularisation_rad_s()
                || omega1 * self.s.omega < 0.0);
        let drive = te - b * self.s.omega;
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
            self.s.domega = 0.0;
            self.s.was_stiff = false;
        } else {
            if x > 2.0 && !self.s.was_stiff {
                // A jump onto the equilibrium: the speed gets there within the step, relaxing
                // with the time constant h / x, so the back-EMF over the step is that
                // exponential's mean, not the start speed (an error of first order in h after
                // a step load).
                let mean = omega1 - (omega1 - self.s.omega) * (1.0 - (-x).exp()) / x;
                i1 = m.step_currents_with(&i0, v, m.pole_pairs * mean, h, decay);
                omega1 = speed_step(&i1).1;
                used = mean;
            }
            // The first stiff step's change is a jump onto the equilibrium (a seizure's friction,
            // a steep damper inside the regularisation band, lands the rotor there within
            // microseconds), not a trend to extrapolate into the next step's back-EMF; the
            // following ones track the equilibrium as it moves.
            self.s.domega = if x <= 2.0 || self.s.was_stiff { omega1 - self.s.omega } else { 0.0 };
            self.s.was_stiff = x > 2.0;
        }
        let dtheta = 0.5 * h * (self.s.omega + omega1);
        self.s.theta += dtheta;
        if self.track_rotor {
            let (sd, cd) = crate::model::elementary::small_sin_cos(m.pole_pairs * dtheta);
            let (s, c) = self.s.rotor;
            self.s.rotor = (s * cd + c * sd, c * cd - s * sd);
        }
        self.s.omega = omega1;
        self.s.i = i1;
        used
    }
}
