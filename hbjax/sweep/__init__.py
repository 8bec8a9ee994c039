r"""Design sweeps at scale (``hb.sweep``): a grid or a random sample of parameter sets for one model constructor,
a job per set, run in compiled batches, written chunk by chunk to a resumable Parquet table.

::

    sets = hb.sweep.grid(beta=np.linspace(0.2, 5, 40), zeta=[0.005, 0.01, 0.02])
    job = hb.sweep.Peak(omega=(0.5, 2.5), harmonics=5)            # or FRFSummary, Coulomb, Function(fn)
    table = hb.sweep.run(sets, job, model=hb.models.griffin, fixed={"eta": 0.9}, out="out/map")
    table["amplitude"], table["status"]                            # one row per set
    hb.sweep.run(..., devices=2)            # each chunk sharded over 2 local devices (jax.sharding)
    hb.sweep.run(..., scheduler="local:4")  # chunks on a Dask LocalCluster (or a scheduler address)

- sets: :func:`grid`, :func:`sample` (:mod:`hbjax.sweep.sets`);
- jobs: :class:`FRFSummary`, :class:`Peak`, :class:`Coulomb`, :class:`Function` (:mod:`hbjax.sweep.jobs`);
- the run: :func:`run` (:mod:`hbjax.sweep.runner`), on devices (:mod:`hbjax.sweep.devices`) or Dask
  (:mod:`hbjax.sweep.distributed`);
- the table: :func:`load`, :class:`Table` (:mod:`hbjax.sweep.store`; Parquet, readable by pandas, polars,
  DuckDB, Spark).
"""

from .jobs import Coulomb as Coulomb, FRFSummary as FRFSummary, Function as Function, Job as Job, Peak as Peak
from .jobs import SWEEP_CODES as SWEEP_CODES, status_info as status_info
from .runner import run as run
from .sets import Sets as Sets, grid as grid, parse_grid as parse_grid, parse_sample as parse_sample
from .sets import sample as sample
from .store import Table as Table, load as load

__all__ = ["run", "grid", "sample", "parse_grid", "parse_sample", "Sets", "Job", "FRFSummary", "Peak", "Coulomb",
           "Function", "SWEEP_CODES", "status_info", "Table", "load"]
