"""Constraint blocks: the interface (:mod:`.base`) and one module per kind: boundary
conditions and goals, joint limits, the path corridor, obstacle clearance."""
