//! One control period's signals, as the twin hands them to every consumer.

use crate::model::park::phase_currents;
use nalgebra::{Vector2, Vector3};

/// One control period's worth of signals, taken at its start.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Simulated time, s.
    pub t_s: f64,
    /// Speed demand, rad/s (mechanical).
    pub speed_ref_rad_s: f64,
    /// Actual speed, rad/s (mechanical).
    pub speed_rad_s: f64,
    /// Speed as the drive measures it, rad/s (mechanical).
    pub speed_meas_rad_s: f64,
    /// True dq currents, A.
    pub i_dq: Vector2<f64>,
    /// Measured dq currents, A.
    pub i_dq_meas: Vector2<f64>,
    /// Electrical angle, rad.
    pub theta_e_rad: f64,
    /// Applied dq voltage, V.
    pub v_dq: Vector2<f64>,
    /// q-current reference, A.
    pub iq_ref_a: f64,
    /// Electromagnetic torque, N m.
    pub torque_nm: f64,
    /// The motor's own viscous torque B w, N m.
    pub motor_viscous_nm: f64,
    /// Electrical power into the windings, 1.5 v.i, W.
    pub input_power_w: f64,
    /// Copper loss, 1.5 Rs |i|^2, W.
    pub copper_loss_w: f64,
    /// Mechanical power at the shaft, Te w, W.
    pub mech_power_w: f64,
    /// Magnetic energy in the windings, J.
    pub stored_energy_j: f64,
    /// Friction torque at the motor, N m.
    pub friction_torque_nm: f64,
    /// External-load torque at the motor, N m.
    pub load_torque_nm: f64,
    /// Nut position, m.
    pub position_m: f64,
    /// Position demand, m (the nut's own position without position control).
    pub position_demand_m: f64,
    /// Force an end stop puts on the nut, N (positive opposes positive speed; 0 off the stops).
    pub end_stop_force_n: f64,
    /// The nut is pressed into an end stop.
    pub at_end_stop: bool,
    /// Speed loop held at the current limit this period.
    pub current_limited: bool,
    /// Inverter voltage limit reached this period.
    pub voltage_saturated: bool,
}

impl Sample {
    /// Measured phase currents (ia, ib, ic), A.
    pub fn phase_currents(&self) -> Vector3<f64> {
        phase_currents(&self.i_dq_meas, self.theta_e_rad)
    }
}
