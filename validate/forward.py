"""Forward simulation of a plan in MuJoCo: the planned torques as feed-forward through motor
actuators, plus a light feedback on the planned motion, integrated with RK4.

The simulation model is built from the same MJCF as the inverse-dynamics one, with motor
actuators (gear 1, unbounded) added and RK4 set, so it is a separate model: RK4 must not be set
where ``mj_inverse`` runs. The control is evaluated inside every RK4 stage (MuJoCo's control
callback sees each stage's time and state), so the integration keeps fourth order and the
feed-forward is exact in time rather than held over a step.

Gains. Along the plan (q_p, qd_p, qdd_p)(t) the planner's exact derivatives linearise the arm:
``M = dtau/dqdd``, ``K = dtau/dq``, ``D = dtau/dqd`` (each (n, n)). The feedback

    u_fb = (w^2 M - K) (q_p - q) + (2 zeta w M - D) (qd_p - qd),     zeta = 0.7,

makes the error e = q - q_p obey ``e'' + 2 zeta w e' + w^2 e = O(|e|^2)`` in every direction,
whatever the arm's own stiffness. (A plain ``w^2 M`` is not enough: an arm held up against
gravity has eigenvalues of ``M^-1 K`` down to about -10 g / l for the paper's 3R arm and -32 g / l
for six equal links, so a loop at ``w = 2 sqrt(g / l)`` is unstable there, and integration
error and round-off grow at up to sqrt(6 g / l) = 77 rad/s until a correct plan fails.)
``w`` is the larger of ``2 pi * 4 / T`` (four periods over the motion) and the arm's own rate
``w_arm = sqrt(max_t rho(M^-1 K))`` along the plan (rho the spectral radius: gravity's pull,
stabilising or not, and the velocity and acceleration terms): the loop is as fast as the arm
and no faster, so a torque error of a fraction eps of the gravity torque moves the arm by
about eps rad instead of (w_arm / w)^2 eps, and the feedback share (``Simulation.
feedback_fraction``) then measures eps. With exact feed-forward the loop only corrects
integration error; how much torque it adds is reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray
from scipy.integrate import simpson

from planner import PlanarArm, Trajectory, inverse_dynamics_derivatives, tip_position

from .model import arm_spec

__all__ = ["DAMPING", "Simulation", "TimeScales", "simulate", "simulation_model", "time_scales"]

Array = NDArray[np.float64]

#: Damping ratio zeta of the closed loop about the plan.
DAMPING = 0.7
#: The loop makes at least this many periods over the motion.
LOOP_PERIODS = 4
#: Points on which the time scales are measured along the plan.
SCALE_POINTS = 2001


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
class TimeScales:
    """The rates [rad/s] that set the loop and the step, measured along a plan.

    Attributes:
        arm: ``sqrt(max rho(M^-1 dtau/dq))``, the arm's own fastest rate (gravity, velocity
            and acceleration terms) linearised about the plan.
        velocity: ``max rho(M^-1 dtau/dqd)``, the velocity coupling.
        plan: ``max_j max|qdd_j| / max|qd_j|``, how fast the planned velocities change.
        loop: ``w``, the larger of ``2 pi LOOP_PERIODS / T`` and ``arm``.
    """

    arm: float
    velocity: float
    plan: float
    loop: float


def time_scales(arm: PlanarArm, trajectory: Trajectory) -> TimeScales:
    """The :class:`TimeScales` of ``trajectory`` for ``arm``, on ``SCALE_POINTS`` times."""
    T = trajectory.duration
    t = np.linspace(float(trajectory.t[0]), T, SCALE_POINTS)
    q, qd, qdd = trajectory.evaluate(t)
    d = inverse_dynamics_derivatives(arm, q, qd, qdd)
    # (a pseudo-inverse: a link with no inertia about its joint gives a singular M, and the
    # direction it leaves free has no dynamics of its own)
    Minv = np.linalg.pinv(d.mass, hermitian=True)
    stiff = float(np.max(np.abs(np.linalg.eigvals(Minv @ d.dtau_dq))))
    coupling = float(np.max(np.abs(np.linalg.eigvals(Minv @ d.dtau_dqd))))
    speed = np.max(np.abs(qd), axis=0)
    rate = np.max(np.abs(qdd), axis=0) / np.where(speed > 0, speed, np.inf)
    rate_arm = math.sqrt(stiff)
    loop = max(2 * math.pi * LOOP_PERIODS / T, rate_arm)
    return TimeScales(rate_arm, coupling, float(np.max(rate)), loop)


@dataclass(frozen=True)
class Simulation:
    """A simulated run (sampled at the plan's sample times).

    Attributes:
        t: (N,) [s]. q, qd: (N, n) simulated state [rad], [rad/s].
        tip: (N, 2) simulated tip [m].
        tau_ff, tau_fb: (N, n) feed-forward and feedback torques [N m].
        w: the loop's natural frequency [rad/s] (gains ``w^2 M - K`` and ``1.4 w M - D``).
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
    ``T / steps_per_motion`` (at most T / 2000)."""
    T = trajectory.duration
    steps = max(int(steps_per_motion), 2000)
    steps += steps % 2  # even, for Simpson's rule
    h = T / steps
    model = simulation_model(arm, h)
    data = mujoco.MjData(model)
    q0 = trajectory.q[0]  # the plan's start state
    w = time_scales(arm, trajectory).loop
    # RK4 evaluates the control at t, t + h/2 (twice) and t + h: every stage time is a
    # multiple of h/2, so the plan is tabulated there once, exactly, from its basis.
    half = 0.5 * h
    grid = np.minimum(np.arange(2 * steps + 1) * half, T)
    qp, qdp, qddp = trajectory.evaluate(grid)
    lin = inverse_dynamics_derivatives(arm, qp, qdp, qddp)  # (G, n), (G, n, n) x 3
    ffp = lin.tau
    kp = w**2 * lin.mass - lin.dtau_dq
    kd = 2 * DAMPING * w * lin.mass - lin.dtau_dqd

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
