"""The arm and its physics: parameters (:mod:`.arm`), forward kinematics (:mod:`.kinematics`),
inverse kinematics (:mod:`.ik`) and the analytic Lagrange dynamics with exact derivatives
(:mod:`.dynamics`). First in the data flow: every later stage evaluates the arm through
these functions, vectorised over samples."""
