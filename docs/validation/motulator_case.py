"""motulator 0.18 runs of the drive validation case of docs/model.md (paper motor alone on a
viscous load, 8 kHz, 600 V; motulator's current-vector control with a 2DOF speed controller of
bandwidth 2 pi 4 rad/s). Prints one JSON line per case. RTOL=1e-7 tightens the solver (the
results do not change). Not used by the tests."""
import sys, json
from math import pi
import numpy as np
import os
from motulator.common.model import SolverCfg
RTOL = float(os.environ.get("RTOL", "0"))
from motulator.drive import model
import motulator.drive.control.sm as control
from motulator.drive.model import SynchronousMachinePars

def run(n_rpm, ramp_s=1.0, t_stop=4.0, u_dc=600.0, alpha_s=2*pi*4, i_max=28.7):
    par = SynchronousMachinePars(n_p=3, R_s=1.1, L_d=7.4e-3, L_q=7.4e-3, psi_f=0.355556)
    J, B = 0.01381496, 0.0489
    mdl = model.Drive(model.SynchronousMachine(par), model.MechanicalSystem(J=J, B_L=B),
                      model.VoltageSourceConverter(u_dc=u_dc))
    cfg = control.CurrentVectorControllerCfg(i_s_max=i_max, sensorless=False, T_s=125e-6)
    vc = control.CurrentVectorController(par, cfg)
    sc = control.SpeedController(J=J, alpha_s=alpha_s)
    ctrl = control.VectorControlSystem(vc, sc)
    w = n_rpm * 2 * pi / 60
    ctrl.set_speed_ref(lambda t: w * min(t / ramp_s, 1.0))
    cfg_s = SolverCfg(rtol=RTOL, atol=1e-9) if RTOL else None
    res = model.Simulation(mdl, ctrl, show_progress=False, cfg=cfg_s).simulate(t_stop=t_stop)
    t = res.mdl.t
    i = res.mdl.machine.i_s_dq
    wM = res.mdl.mechanics.w_M
    iq, idd = np.imag(i), np.real(i)
    return dict(rpm=n_rpm, ramp_s=ramp_s, u_dc=u_dc,
                peak_iq=float(iq.max()), t_peak=float(t[iq.argmax()]),
                steady_iq=float(np.mean(iq[t > t_stop - 0.5])),
                steady_id=float(np.mean(idd[t > t_stop - 0.5])),
                steady_rpm=float(np.mean(wM[t > t_stop - 0.5]) * 60 / 2 / pi),
                max_rpm=float(wM.max() * 60 / 2 / pi))

if __name__ == "__main__":
    for args in [(500, 1.0), (1500, 1.0), (1500, 2.0), (3000, 2.0)]:
        print(json.dumps(run(*args)), flush=True)
