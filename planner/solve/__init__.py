"""Solving: initial guesses (:mod:`.guesses`, :mod:`.rrt`), one attempt per guess through a
solver backend (:mod:`.attempt`, :mod:`.backends`), racing the starts (:mod:`.starts`), the
dense re-check and refinement (:mod:`.recheck`, :mod:`.refine`), and :func:`~.plan.plan`
returning a :class:`~.result.PlanResult`. The last stage of the planner: its output is the
trajectory that validation replays."""
