"""Joint motion in time: the trajectory bases (:mod:`.basis`, q, qd, qdd as linear maps of the
coefficients), simple rest-to-rest profiles for initial guesses (:mod:`.profiles`), and the
planned :class:`~.trajectory.Trajectory` with its file format (:mod:`.trajectory`,
:mod:`.trajectory_file`). What the solver optimises and what validation replays."""
