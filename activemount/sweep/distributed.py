"""Chunked execution of large sweeps: in-process or on a Dask cluster.

A sweep is a list of independent *chunks*; each chunk is one task that makes
(samples) its own designs from a chunk index and a seed, evaluates them with
the batched engine and returns a small result.  So no task holds more than
``chunk_size`` designs, the client never materialises the designs, and at
most ``max_in_flight`` chunks are pending at once (bounded memory on both
sides).  Results are put back in chunk order, so the in-process and the Dask
paths give identical numbers.

Dask (``dask.distributed``): a :class:`distributed.LocalCluster` of
``n_workers`` single-threaded worker processes by default, or a running
scheduler given by its address (``tcp://host:8786``).  Clusters started here
are always closed again.
"""

from __future__ import annotations

import sys
import time

from ..errors import ParameterError, SolverTimeoutError
from ..validation import check, check_choice

__all__ = ["run_chunks", "TextProgress", "BACKENDS"]

#: Execution backends.
BACKENDS = ("inprocess", "dask")


class TextProgress:
    """A one-line text progress bar on a stream (stderr by default).

    Parameters
    ----------
    total : int
        Number of chunks that make 100 % (at least 1 is used).
    label : str
        Text before the bar.
    stream : file-like, optional
        Where the bar is written (default ``sys.stderr``).
    width : int
        Characters of the bar.
    enabled : bool
        ``False`` writes nothing (the calls still count).
    """

    def __init__(self, total, label="sweep", stream=None, width=30, enabled=True):
        self.total = max(int(total), 1)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.enabled = enabled
        self.done = 0
        self.t0 = time.perf_counter()
        self._draw()

    def _draw(self, end=""):
        if not self.enabled:
            return
        frac = self.done / self.total
        bar = "#" * round(frac * self.width)
        el = time.perf_counter() - self.t0
        self.stream.write(f"\r{self.label}: [{bar:<{self.width}}] {self.done}/{self.total} chunks "
                          f"{100 * frac:5.1f}% {el:7.1f} s{end}")
        self.stream.flush()

    def update(self, k=1):
        self.done += k
        self._draw()

    def close(self):
        self._draw(end="\n")


def _local_client(n_workers, processes):
    from distributed import Client, LocalCluster

    # ":0": any free port, so several clusters (or a running one) never clash on 8787.
    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=processes, dashboard_address=":0")
    return Client(cluster), cluster


def run_chunks(fn, args_list, *, backend="inprocess", scheduler=None, client=None, n_workers=None, processes=True,
               progress=False, label="sweep", max_in_flight=None, timeout_s=None, connect_timeout_s=30):
    """Run ``fn(*args)`` for every entry of ``args_list``; results in the order of ``args_list``.

    Parameters
    ----------
    fn : callable
        A module-level function (it is pickled for Dask).
    args_list : sequence of tuple
    backend : {"inprocess", "dask"}
    scheduler : str, optional
        Address of a running Dask scheduler (implies ``backend="dask"``).
    client : distributed.Client, optional
        An existing client (implies ``backend="dask"``; not closed here).
    n_workers : int, optional
        Workers of the local cluster (default 2).
    processes : bool
        Local cluster of processes (default) or of threads in this process.
    progress : bool
        Text progress bar on stderr.
    max_in_flight : int, optional
        Chunks pending at once (default four per worker).
    timeout_s : float, optional
        Give up (and cancel) after this many seconds.
    connect_timeout_s : float
        Time allowed to reach a scheduler given by address.

    Returns
    -------
    list
    """
    check_choice("backend", backend, BACKENDS)
    args_list = list(args_list)
    if scheduler is not None or client is not None:
        backend = "dask"
    bar = TextProgress(len(args_list), label=label, enabled=progress)
    if backend == "inprocess":
        out = []
        t0 = time.perf_counter()
        for a in args_list:
            out.append(fn(*a))
            bar.update()
            if timeout_s is not None and time.perf_counter() - t0 > timeout_s:
                raise SolverTimeoutError(f"{label}: stopped after {timeout_s:g} s ({len(out)}/{len(args_list)} chunks)")
        bar.close()
        return out

    try:
        import distributed
    except ImportError:  # pragma: no cover - dask is a dependency
        raise ParameterError("backend 'dask' needs dask[distributed]: pip install 'dask[distributed]'") from None
    own = None
    if client is None:
        if scheduler is not None:
            if not isinstance(scheduler, str) or not scheduler:
                raise ParameterError(f"scheduler = {scheduler!r} must be an address like 'tcp://host:8786'")
            try:
                client = distributed.Client(scheduler, timeout=connect_timeout_s)
            except (OSError, TimeoutError) as exc:
                raise ParameterError(f"cannot reach the Dask scheduler at {scheduler!r}: {exc}") from None
            own = (client, None)
        else:
            nw = 2 if n_workers is None else check("n_workers", n_workers, integer=True, lower=1, upper=256)
            client, cluster = _local_client(nw, processes)
            own = (client, cluster)
    try:
        nworkers = max(1, len(client.scheduler_info().get("workers", {})) or (n_workers or 1))
        window = max_in_flight or 4 * nworkers
        results = [None] * len(args_list)
        pending = {}
        ac = distributed.as_completed()
        it = iter(enumerate(args_list))
        t0 = time.perf_counter()

        def submit_next():
            try:
                i, a = next(it)
            except StopIteration:
                return False
            fut = client.submit(fn, *a, pure=False)
            pending[fut.key] = (i, fut)
            ac.add(fut)
            return True

        for _ in range(window):
            if not submit_next():
                break
        for fut in ac:
            i, _ = pending.pop(fut.key)
            results[i] = fut.result()
            fut.release()
            bar.update()
            submit_next()
            if timeout_s is not None and time.perf_counter() - t0 > timeout_s:
                client.cancel([f for _, f in pending.values()])
                raise SolverTimeoutError(f"{label}: stopped after {timeout_s:g} s")
        bar.close()
        return results
    finally:
        if own is not None:
            own[0].close()
            if own[1] is not None:
                own[1].close()
