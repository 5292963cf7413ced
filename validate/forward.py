"""Forward simulation of a plan in MuJoCo: the planned torques as feed-forward through motor
actuators, plus a light PD on the planned motion, integrated with RK4.

The simulation model is built from the same MJCF as the inverse-dynamics one, with motor
actuators (gear 1, unbounded) added and RK4 set, so it is a separate model: RK4 must not be set
where ``mj_inverse`` runs. The control is evaluated inside every RK4 stage (MuJoCo's control
callback sees each stage's time and state), so the integration keeps fourth order and the
feed-forward is exact in time rather than held over a step.

Gains (stated, "light"): ``Kp(t) = w^2 M(q_plan(t))`` and ``Kd(t) = 2 * 0.7 * w M(q_plan(t))``,
the mass matrix taken along the plan, so that the closed loop about the plan is the same
damped second-order system (natural frequency w, damping ratio 0.7) in every direction
however unequal the links (fixed or diagonal gains on a badly conditioned mass matrix make
some modes fast enough to upset RK4); w is the larger of ``2 pi * 4 / T`` (four
periods over the motion) and ``2 sqrt(g / l_min)``, twice the swing rate of the shortest link
as a pendulum: an arm held up against gravity is open-loop unstable at about that rate, so
the loop must be at least that fast to hold it on the plan, and no faster. With exact
feed-forward the loop only corrects integration error; how much torque it adds is reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray
from scipy.integrate import simpson

from planner import PlanarArm, Trajectory, inverse_dynamics, mass_matrix, tip_position

from .model import arm_spec

__all__ = ["Simulation", "simulate", "simulation_model"]

Array = NDArray[np.float64]


def simulation_model(arm: PlanarArm, timestep: float) -> mujoco.MjModel:
    """The arm with one motor per joint, RK4 at ``timestep`` [s], contacts disabled (the
    contact scan is a separate check)."""
    spec = arm_spec(arm)
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.timestep = timestep
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    for i in range(arm.n):
        spec.add_actuator(
            name=f"motor{i + 1}",
            target=f"joint{i + 1}",
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            gear=[1, 0, 0, 0, 0, 0],
        )
    return spec.compile()


@dataclass(frozen=True)
class Simulation:
    """A simulated run (sampled at the plan's sample times).

    Attributes:
        t: (N,) [s]. q, qd: (N, n) simulated state [rad], [rad/s].
        tip: (N, 2) simulated tip [m].
        tau_ff, tau_fb: (N, n) feed-forward and feedback torques [N m].
        w: the loop's natural frequency [rad/s] (gains ``w^2 M`` and ``1.4 w M``).
        timestep: RK4 step [s]. steps: steps taken.
        work: net mechanical work of the actuators over the motion [J] (integral of qd . u).
        abs_work: integral of sum |qd_i u_i| [J].
    """

    t: Array
    q: Array
    qd: Array
    tip: Array
    tau_ff: Array
    tau_fb: Array
    w: float
    timestep: float
    steps: int
    work: float
    abs_work: float

    @property
    def feedback_fraction(self) -> float:
        """RMS feedback torque over RMS feed-forward torque (all joints, all samples)."""
        ff = float(np.sqrt(np.mean(self.tau_ff**2)))
        fb = float(np.sqrt(np.mean(self.tau_fb**2)))
        return fb / ff if ff > 0 else (0.0 if fb == 0 else np.inf)


def simulate(arm: PlanarArm, trajectory: Trajectory, steps_per_motion: int = 4000) -> Simulation:
    """Run the plan forward from its start state for its duration, RK4 with step
    ``T / steps_per_motion`` (at most T / 2000), the number of steps rounded up so that
    every sample time is a step time (the state is recorded there, not up to h / 2 away)."""
    T = trajectory.duration
    steps = max(int(steps_per_motion), 2000)
    per = math.lcm(max(len(trajectory.t) - 1, 1), 2)  # even, for Simpson's rule
    steps = -(-steps // per) * per
    h = T / steps
    model = simulation_model(arm, h)
    data = mujoco.MjData(model)
    q0 = trajectory.q[0]  # the plan's start state
    w = max(2 * np.pi * 4 / T, 2 * np.sqrt(arm.gravity / float(np.min(arm.lengths))))
    # RK4 evaluates the control at t, t + h/2 (twice) and t + h: every stage time is a
    # multiple of h/2, so the plan is tabulated there once, exactly, from its basis.
    half = 0.5 * h
    grid = np.minimum(np.arange(2 * steps + 1) * half, T)
    qp, qdp, qddp = trajectory.evaluate(grid)
    ffp = inverse_dynamics(arm, qp, qdp, qddp)
    Mp = mass_matrix(arm, qp)  # (G, n, n)
    kp, kd = w**2 * Mp, 2 * 0.7 * w * Mp

    def index(t: float) -> int:
        return min(round(t / half), len(grid) - 1)

    def command(i: int, q: Array, qd: Array) -> tuple[Array, Array]:
        fb = kp[i] @ (qp[i] - q) + kd[i] @ (qdp[i] - qd)
        return ffp[i], fb

    def control(m: mujoco.MjModel, d: mujoco.MjData) -> None:
        ff, fb = command(index(d.time), d.qpos, d.qvel)
        d.ctrl[:] = ff + fb

    data.qpos[:] = q0
    data.qvel[:] = trajectory.qd[0]
    data.time = 0.0
    t_out = trajectory.t
    N, n = len(t_out), arm.n
    Q, QD = np.empty((N, n)), np.empty((N, n))
    FF, FB = np.empty((N, n)), np.empty((N, n))
    k = 0
    power = np.empty(steps + 1)
    abs_power = np.empty(steps + 1)
    mujoco.set_mjcb_control(control)
    try:
        for step in range(steps + 1):
            i = index(data.time)
            ff, fb = command(i, data.qpos, data.qvel)
            power[step] = float(np.dot(data.qvel, ff + fb))
            abs_power[step] = float(np.sum(np.abs(data.qvel * (ff + fb))))
            # Record at the sample times (each within h/2 of a step).
            while k < N and t_out[k] <= data.time + half:
                Q[k], QD[k], FF[k], FB[k] = data.qpos, data.qvel, ff, fb
                k += 1
            if step < steps:
                mujoco.mj_step(model, data)
    finally:
        mujoco.set_mjcb_control(None)
    # Simpson's rule on the steps (fourth order, like the integration).
    work = float(simpson(power, dx=h))
    abs_work = float(simpson(abs_power, dx=h))
    tip = tip_position(arm, Q)
    return Simulation(t_out.copy(), Q, QD, tip, FF, FB, float(w), h, steps, work, abs_work)
