"""Study files (TOML) -> specs -> runs -> analysis -> reports."""

from multiscale.studies.runner import Study, default_study, run_study

__all__ = ["Study", "default_study", "run_study"]
