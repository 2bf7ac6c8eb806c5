"""Parameter studies of the InstrumentInTube FMU on Dask: a study file (TOML) defines the cases,
each case is one fmpy run in a Dask worker, the results go to one Parquet table with plots.

    python -m instrument_in_tube_studies run studies/smoke.toml --out out/smoke [--scheduler ADDRESS]

See docs/studies.md.
"""

from .spec import Study, StudyError, load  # noqa: F401
from .runner import run_study  # noqa: F401
