"""What to plan: the task (:mod:`.task`), the planner's options (:mod:`.options`) and the
whole :class:`~.scenario.Scenario`, read and validated from TOML files (:mod:`.loader`,
:mod:`.toml_table`, :mod:`.admissible`). The input of the data flow: everything after it
takes a scenario as given and valid."""
