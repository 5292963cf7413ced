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
integration error.

Step. RK4's error on a correct plan falls as h^4, as ``C (w_max h)^4`` with ``w_max`` the
fastest of the loop (``w``), the plan's own rate ``max_j max|qdd_j| / max|qd_j|`` and the
velocity coupling ``max_t rho(M^-1 D)``: C is about 1e-6 rad where the arm's rate sets the loop,
and up to 3e-3 rad where the loop's four periods over the motion do (there ``MIN_STEPS`` keeps
``w h`` below 8 pi / 2000). The first step is ``h = STEP_FRACTION / w_max`` (at most the motion
over ``MIN_STEPS``), split so that every sample time is a step boundary: the simulated state is
compared with the plan at the sample, not within a step of it. Every run is repeated with twice
the step, and ``|q_h - q_2h| / 15`` (Richardson: the error of ``q_h`` when it falls as h^4)
estimates the integration error at the samples, likewise that of the actuators' work; while
either exceeds its target (``ACCURACY``, ``ENERGY_ACCURACY``) the step is halved, up to
``MAX_STEPS``. Measured over links of 1 cm to 1 m, motions of 0.5 s to 30 s and n = 2..6, a
correct plan then tracks to 1e-12 to 1e-9 rad (its estimate within 10%), at least three orders
below the tracking tolerance, while a torque or model error of a fraction eps gives a
feedback share of eps and moves the arm by up to about eps rad.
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

__all__ = [
    "ACCURACY",
    "DAMPING",
    "ENERGY_ACCURACY",
    "MAX_STEPS",
    "MIN_STEPS",
    "STEP_FRACTION",
    "Simulation",
    "TimeScales",
    "simulate",
    "simulation_model",
    "time_scales",
]

Array = NDArray[np.float64]

#: Damping ratio zeta of the closed loop about the plan.
DAMPING = 0.7
#: The loop makes at least this many periods over the motion.
LOOP_PERIODS = 4
#: RK4 step times the fastest rate, ``w_max h``, of the first try (then halved until the
#: estimated errors are within ``ACCURACY`` and ``ENERGY_ACCURACY``).
STEP_FRACTION = 0.15
#: Fewest RK4 steps over a motion.
MIN_STEPS = 2000
#: Most RK4 steps over a motion (the step is not halved beyond this).
MAX_STEPS = 64_000
#: Most memory [bytes] the tabulated gains may take: for many links this, not MAX_STEPS,
#: bounds the steps (a run that cannot reach its accuracy then says so in its error estimate).
GAIN_MEMORY = 256 * 2**20
#: Target of the estimated integration error of q at the samples [rad].
ACCURACY = 1e-9
#: Target of the estimated integration error of the actuators' work, relative to the work
#: done in absolute value, a tenth of the energy check's tolerance (RK4 errs more in energy
#: than in q: the paper's cases do 3e-8 in the first try, a 30 s motion of a 1 m arm 9e-8).
ENERGY_ACCURACY = 1e-7
#: Points on which the time scales are measured along the plan.
SCALE_POINTS = 2001
_CHUNK = 4096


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

    @property
    def fastest(self) -> float:
        """``w_max``, the rate the step resolves [rad/s]."""
        return max(self.loop, self.velocity, self.plan)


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
        timestep: the longest RK4 step [s]. steps: steps taken.
        work: net mechanical work of the actuators over the motion [J] (integral of qd . u).
        abs_work: integral of sum |qd_i u_i| [J].
        integration_error: estimated RK4 error of q at the samples [rad] (Richardson, from the
            same run with twice the step).
        energy_error: estimated error of ``work`` relative to ``abs_work`` (likewise).
        scales: the time scales that set ``w`` and the step.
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
    integration_error: float = math.nan
    energy_error: float = math.nan
    scales: TimeScales | None = None

    @property
    def feedback_fraction(self) -> float:
        """RMS feedback torque over RMS feed-forward torque (all joints, all samples)."""
        ff = float(np.sqrt(np.mean(self.tau_ff**2)))
        fb = float(np.sqrt(np.mean(self.tau_fb**2)))
        return fb / ff if ff > 0 else (0.0 if fb == 0 else np.inf)


def _knots(t: Array, T: float) -> Array:
    """The sample times, and the end of the motion when it comes after the last sample."""
    knots = np.asarray(t, dtype=float)
    return np.append(knots, T) if T > knots[-1] * (1 + 1e-12) else knots


def _step_counts(knots: Array, h: float) -> Array:
    """An even number of equal steps of at most ``h`` [s] in each interval between knots."""
    # (less a hair, so that an interval of exactly m steps of h is not rounded up to m + 2)
    return 2 * np.ceil(np.diff(knots) / (2 * h) - 1e-9).astype(int).clip(1)


def _boundaries(knots: Array, counts: Array, samples: int) -> tuple[Array, Array]:
    """Step boundaries with ``counts`` equal steps between consecutive knots (so every sample
    time is a boundary, and with even counts a boundary of the run with twice the step too),
    and the boundary index of each of the first ``samples`` knots."""
    ends = np.cumsum(counts)
    k = np.repeat(np.arange(len(counts)), counts)  # the interval of each step
    step = np.arange(ends[-1]) - (ends - counts)[k]  # its place in the interval
    bounds = np.append(knots[k] + step * (np.diff(knots) / counts)[k], knots[-1])
    where = np.concatenate([[0], ends])[:samples]
    return bounds, where


@dataclass(frozen=True)
class _Plan:
    """The plan tabulated at every RK4 stage time of a run: boundaries (S + 1,), and on the
    stage grid (2S + 1,) of boundaries and step midpoints the feed-forward ``ff`` (G, n), the
    gains ``gain = [Kp | Kd]`` (G, n, 2n) and ``u0 = ff + gain @ [q_p; qd_p]`` (G, n), so
    that the control at a state x = [q; qd] is ``u0 - gain @ x`` (one product per stage)."""

    bounds: Array
    ff: Array
    gain: Array
    u0: Array

    @classmethod
    def tabulate(cls, arm: PlanarArm, trajectory: Trajectory, bounds: Array, w: float) -> _Plan:
        grid = np.empty(2 * len(bounds) - 1)
        grid[0::2] = bounds
        grid[1::2] = 0.5 * (bounds[:-1] + bounds[1:])
        grid = np.minimum(grid, trajectory.duration)
        G, n = len(grid), trajectory.n
        ff, gain, u0 = np.empty((G, n)), np.empty((G, n, 2 * n)), np.empty((G, n))
        # In chunks: memory stays bounded (the derivatives' intermediates, the basis cache).
        for a in range(0, G, _CHUNK):
            b = slice(a, a + _CHUNK)
            q, qd, qdd = trajectory.evaluate(grid[b])
            d = inverse_dynamics_derivatives(arm, q, qd, qdd)
            ff[b] = d.tau
            gain[b, :, :n] = w**2 * d.mass - d.dtau_dq
            gain[b, :, n:] = 2 * DAMPING * w * d.mass - d.dtau_dqd
            u0[b] = d.tau + np.einsum("gij,gj->gi", gain[b], np.concatenate([q, qd], axis=1))
        return cls(bounds, ff, gain, u0)

    def coarse(self) -> _Plan:
        """The same plan for the run with twice the step (every other boundary)."""
        return _Plan(self.bounds[::2], self.ff[::2], self.gain[::2], self.u0[::2])


@dataclass(frozen=True)
class _Run:
    q: Array
    qd: Array
    ff: Array
    fb: Array
    work: float
    abs_work: float


def _run(model: mujoco.MjModel, plan: _Plan, where: Array, q0: Array, qd0: Array) -> _Run:
    """One RK4 run over ``plan.bounds`` from (q0, qd0), recorded at boundaries ``where``."""
    data = mujoco.MjData(model)
    bounds = plan.bounds.tolist()
    steps = len(bounds) - 1
    H = np.diff(plan.bounds).tolist()
    ff, gain, u0 = plan.ff, plan.gain, plan.u0
    # The step the loop below is taking: its first stage index, start time, 2 / step.
    first, start, scale = 0, 0.0, 0.0

    def control(m: mujoco.MjModel, d: mujoco.MjData) -> None:
        # RK4's stages sit at the step's start, middle (twice) and end.
        i = first + round((d.time - start) * scale)
        d.ctrl[:] = u0[i] - gain[i] @ np.concatenate((d.qpos, d.qvel))

    n = model.nu
    X = np.empty((steps + 1, 2 * n))  # the state [q, qd] at every boundary
    data.qpos[:] = q0
    data.qvel[:] = qd0
    mujoco.set_mjcb_control(control)
    try:
        for j in range(steps):
            X[j, :n] = data.qpos
            X[j, n:] = data.qvel
            first, start, scale = 2 * j, bounds[j], 2.0 / H[j]
            data.time = start
            model.opt.timestep = H[j]
            mujoco.mj_step(model, data)
        X[steps, :n] = data.qpos
        X[steps, n:] = data.qvel
    finally:
        mujoco.set_mjcb_control(None)
    # The control at the boundaries, as the first stage of each step computed it.
    U = u0[::2] - np.einsum("bij,bj->bi", gain[::2], X)
    P = X[:, n:] * U
    # Simpson's rule on the steps (fourth order, like the integration; an even number of
    # equal steps in each sample interval).
    work = float(simpson(P.sum(axis=1), x=plan.bounds))
    abs_work = float(simpson(np.abs(P).sum(axis=1), x=plan.bounds))
    i = 2 * where
    Q, QD, FF = X[where, :n], X[where, n:], ff[i]
    FB = U[where] - FF
    return _Run(Q, QD, FF, FB, work, abs_work)


def _differences(a: _Run, b: _Run) -> tuple[float, float]:
    """Estimated errors of ``a`` from ``b`` run with twice the step: of q [rad] and of the
    work relative to the work in absolute value (NaN if either run diverged)."""
    diff = np.abs(a.q - b.q)
    if not (np.all(np.isfinite(diff)) and math.isfinite(a.work - b.work)):
        return math.nan, math.nan
    work = abs(a.work - b.work) / 15
    return float(np.max(diff)) / 15, work / a.abs_work if a.abs_work > 0 else work * math.inf


def max_steps(n: int) -> int:
    """The most RK4 steps for an n-joint arm: MAX_STEPS, or fewer where the gains tabulated at
    every stage, (2 steps + 1) x n x 2n floats, would exceed GAIN_MEMORY."""
    return int(min(MAX_STEPS, GAIN_MEMORY // (8 * 2 * n * 2 * n * 2)))


def simulate(
    arm: PlanarArm,
    trajectory: Trajectory,
    steps: int | None = None,
    *,
    plant: PlanarArm | None = None,
) -> Simulation:
    """Run the plan forward from its first sample's state to the end of the motion.

    Args:
        arm: the planned arm (feed-forward and gains are computed on it).
        trajectory: the plan.
        steps: RK4 steps over the motion; None chooses them from the time scales and halves
            the step until the estimated errors are within ``ACCURACY`` and
            ``ENERGY_ACCURACY`` (see the module docstring). A given number is rounded up so
            that every sample interval has an even number of equal steps, and run once more
            with twice the step only for the error estimates.
        plant: the arm MuJoCo simulates, default ``arm`` (another one shows how far a model
            error moves the arm).
    """
    scales = time_scales(arm, trajectory)
    w = scales.loop
    t = trajectory.t
    knots = _knots(t, trajectory.duration)
    most = max_steps(arm.n)
    h = _first_step(float(knots[-1] - knots[0]), scales, steps, most)
    counts = _step_counts(knots, h)
    model = simulation_model(plant or arm, h)
    bounds, fine, coarse = _converge(model, arm, trajectory, knots, counts, w, steps, most)
    error, energy = _differences(fine, coarse)
    return Simulation(
        t.copy(),
        fine.q,
        fine.qd,
        tip_position(arm, fine.q),
        fine.ff,
        fine.fb,
        float(w),
        float(np.max(np.diff(bounds))),
        len(bounds) - 1,
        fine.work,
        fine.abs_work,
        error,
        energy,
        scales,
    )


def _converge(
    model: mujoco.MjModel,
    arm: PlanarArm,
    trajectory: Trajectory,
    knots: Array,
    counts: Array,
    w: float,
    steps: int | None,
    most: int,
) -> tuple[Array, _Run, _Run]:
    """Runs with ``counts`` steps per sample interval and with twice the step; while the
    estimated errors exceed their targets (and ``steps`` was not given), halve the step.
    Returns the finest run's boundaries, that run and the one before it."""
    t, q0, qd0 = trajectory.t, trajectory.q[0], trajectory.qd[0]
    bounds, where = _boundaries(knots, counts, len(t))
    plan = _Plan.tabulate(arm, trajectory, bounds, w)
    coarse = _run(model, plan.coarse(), where // 2, q0, qd0)
    fine = _run(model, plan, where, q0, qd0)
    error, energy = _differences(fine, coarse)
    # Not "error <= ACCURACY": a NaN (a run that diverged) stops here too.
    while (
        steps is None
        and (error > ACCURACY or energy > ENERGY_ACCURACY)
        and 2 * counts.sum() <= most
    ):
        counts = 2 * counts
        bounds, where = _boundaries(knots, counts, len(t))
        plan = _Plan.tabulate(arm, trajectory, bounds, w)
        coarse, fine = fine, _run(model, plan, where, q0, qd0)
        error, energy = _differences(fine, coarse)
    return bounds, fine, coarse


def _first_step(span: float, scales: TimeScales, steps: int | None, most: int) -> float:
    """The first try's step [s]: given by ``steps``, or from the fastest rate within
    [span / most, span / MIN_STEPS]."""
    if steps is not None:
        return span / max(int(steps), 2)
    h = min(span / MIN_STEPS, STEP_FRACTION / scales.fastest)
    return max(h, span / most)
