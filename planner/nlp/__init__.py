"""The optimisation problem: variables and their maps to the motion (:mod:`.layout`), the
shared evaluation at a point (:mod:`.evaluation`), objectives (:mod:`.objectives`),
constraint blocks with exact Jacobians (:mod:`.constraints`), and the assembled
:class:`~.problem.TrajectoryProblem` built from a task (:mod:`.build`). Between the scenario
and the solver: it knows nothing of how it is solved."""
