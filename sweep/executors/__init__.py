"""Executors: where the points of a sweep are planned.

Both take :class:`~sweep.worker.PointTask` objects from a lazy iterator, keep a bounded
number in flight, and yield a :class:`~sweep.executors.base.Finished` per point as it ends,
in completion order. A point that runs past its timeout or whose worker process dies
becomes a ``timeout`` or ``error`` row; the sweep goes on.

* :class:`~sweep.executors.local.LocalPool`: worker processes on this machine.
* :class:`~sweep.executors.ray_cluster.RayCluster`: tasks on a Ray cluster (a local one it
  starts, bound to 127.0.0.1, or one it joins).
"""

from .base import Executor, Finished
from .local import LocalPool, default_workers
from .ray_cluster import RayCluster, start_local_ray  # imports Ray only when used

__all__ = ["Executor", "Finished", "LocalPool", "RayCluster", "default_workers", "start_local_ray"]
