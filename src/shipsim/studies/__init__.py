"""Fast-time channel studies: hundreds of runs of the design ship along an access channel, their swept paths,
track envelopes and the channel width they need, beside the PIANC (2014) concept width.

* :mod:`~shipsim.studies.config` the study file (TOML, validated); built-ins in ``shipsim/data/studies/``;
* :mod:`~shipsim.studies.plan` each run's condition, seed, start and scenario;
* :mod:`~shipsim.studies.channel` chainage and offset along the centreline, the swept-path kernel;
* :mod:`~shipsim.studies.outcome` one run computed and reduced per chainage bin (:func:`compute_run`);
* :mod:`~shipsim.studies.stats` the statistics over the runs; :mod:`~shipsim.studies.pianc` the concept width;
* :mod:`~shipsim.studies.report` tables, figures and ``report.html``;
* :mod:`~shipsim.studies.execute` the executors (a local process pool or a Dask cluster), storage and resume.
"""

from shipsim.studies.config import Study, builtin_studies, load_study, study_from_dict
from shipsim.studies.outcome import RunOutcome, compute_run
from shipsim.studies.stats import StudySummary, summarize

__all__ = ["RunOutcome", "Study", "StudySummary", "builtin_studies", "compute_run", "load_study", "study_from_dict",
           "summarize"]
