"""armplan's version: the one place it is written (``pyproject.toml`` reads it from here), so
that recording it in every trajectory and report needs no package metadata lookup."""

__version__ = "0.1.0"
