"""Studies of the ring under load: study files (TOML) -> specs -> runs -> analysis -> reports.

- :mod:`.spec`: the study file as validated frozen dataclasses (:func:`read_study`);
- :mod:`.runner`: the ramps of every realisation, saved as they come and reused (one
  task of :mod:`multiscale.parallel` per realisation);
- :mod:`.analysis`: curves, G fits, table rows of one realisation (pure, frozen
  dataclasses);
- :mod:`.ensemble`: a configuration's realisations as mean ± standard deviation;
- :mod:`.trends`: trends against P and the verdict on the paper's claims (in the
  ensemble mean and per realisation);
- :mod:`.report`: CSV, VTU, PNG and ``summary.md``;
- :mod:`.pipeline`: :func:`run_study`, all of it.

Importing this package imports only the spec (fast, so that a study file is checked
before the model and matplotlib are loaded); ``run_study`` comes from
:mod:`multiscale.studies.pipeline`.
"""

from multiscale.studies.spec import StudySpec, default_study, read_study

__all__ = ["StudySpec", "default_study", "read_study"]
