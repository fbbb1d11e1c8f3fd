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

A scheduler address is checked before anything else (:func:`check_scheduler_address`:
scheme, host, port), and reaching it is bounded as a whole
(:func:`connect_scheduler`): name lookup, TCP connection and Dask's handshake
together get ``connect_timeout_s`` (default :data:`CONNECT_TIMEOUT_S`), so a
refused port, an unknown host or an open port that is not a Dask scheduler
is one clear error within seconds.
"""

from __future__ import annotations

import re
import socket
import sys
import threading
import time

from ..errors import ParameterError, SolverTimeoutError
from ..validation import check, check_choice

__all__ = ["run_chunks", "TextProgress", "BACKENDS", "check_scheduler_address", "connect_scheduler",
           "CONNECT_TIMEOUT_S", "SCHEDULER_SCHEMES"]

#: Execution backends.
BACKENDS = ("inprocess", "dask")
#: Time (s) allowed to reach a scheduler given by address: lookup, connection and handshake together.
CONNECT_TIMEOUT_S = 5.0
#: Address schemes of a remote scheduler (Dask's TCP transport, plain or with TLS), and ``inproc`` of a
#: scheduler in this process (``LocalCluster(processes=False)``).
SCHEDULER_SCHEMES = ("tcp", "tls", "inproc")
_INPROC = re.compile(r"^inproc://[^\s/]+/\d+/\d+$")

_ADDRESS = re.compile(r"^(?:(?P<scheme>[A-Za-z][A-Za-z0-9+.-]*)://)?(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+)"
                      r":(?P<port>[0-9]{1,5})/?$")


def check_scheduler_address(address):
    """Check a Dask scheduler address and return it as ``scheme://host:port``.

    Parameters
    ----------
    address : str
        ``tcp://host:port`` or ``tls://host:port``; ``host:port`` means TCP.
        IPv6 hosts go in brackets, ``tcp://[::1]:8786``.

    Returns
    -------
    str

    Raises
    ------
    ParameterError
        Empty, malformed, an unknown scheme, or a port outside 1-65535.

    Examples
    --------
    >>> check_scheduler_address("scheduler.local:8786")
    'tcp://scheduler.local:8786'
    """
    example = "an address like tcp://host:8786"
    if not isinstance(address, str) or not address.strip():
        raise ParameterError(f"scheduler = {address!r} must be {example} (empty: leave the option out for a "
                             "local cluster)")
    if _INPROC.match(address.strip()):
        return address.strip()
    m = _ADDRESS.match(address.strip())
    if not m:
        raise ParameterError(f"scheduler = {address!r} is not {example} (scheme://host:port; IPv6 hosts in "
                             "brackets, tcp://[::1]:8786)")
    scheme = (m["scheme"] or "tcp").lower()
    if scheme not in SCHEDULER_SCHEMES or scheme == "inproc":
        raise ParameterError(f"scheduler = {address!r}: scheme '{scheme}' is not one of "
                             f"{', '.join(SCHEDULER_SCHEMES)}; give {example}")
    port = int(m["port"])
    if not 1 <= port <= 65535:
        raise ParameterError(f"scheduler = {address!r}: port {port} must lie in 1-65535")
    return f"{scheme}://{m['host']}:{port}"


def _in_thread(fn, timeout_s):
    """``fn()`` in a daemon thread, waiting at most ``timeout_s``: ``(done, result, error)``.

    A daemon thread, so a lookup or handshake that never returns cannot keep the process alive.
    """
    box = {}

    def target():
        try:
            box["result"] = fn()
        except BaseException as exc:  # reported to the caller
            box["error"] = exc

    th = threading.Thread(target=target, daemon=True, name="activemount-connect")
    th.start()
    th.join(max(timeout_s, 0.0))
    return not th.is_alive(), box.get("result"), box.get("error")


def _handshake(address, timeout_s):
    """Connect with Dask's protocol and ask for the peer's identity; its ``type`` (``"Scheduler"``)."""
    import asyncio

    from distributed.comm import connect

    async def probe():
        comm = await connect(address, timeout=timeout_s)
        try:
            await comm.write({"op": "identity", "reply": True})
            reply = await comm.read()
        finally:
            await comm.close()
        return reply.get("type") if isinstance(reply, dict) else None

    async def bounded():
        return await asyncio.wait_for(probe(), timeout_s)

    return asyncio.run(bounded())


def connect_scheduler(address, timeout_s=CONNECT_TIMEOUT_S):
    """A :class:`distributed.Client` of a running scheduler, every step of reaching it bounded.

    The address is checked (:func:`check_scheduler_address`); then name lookup,
    TCP connection, Dask's handshake (the peer must answer as a scheduler) and
    the client's own connection share one deadline of ``timeout_s``.

    Parameters
    ----------
    address : str
        Scheduler address (see :func:`check_scheduler_address`).
    timeout_s : float
        One deadline for every step, s.

    Returns
    -------
    distributed.Client

    Raises
    ------
    ParameterError
        Bad address, unknown host, refused or silent port, a peer that is not
        a Dask scheduler, or no answer in time; one line naming the address.
    """
    import distributed

    addr = check_scheduler_address(address)
    timeout_s = check("connect_timeout_s", timeout_s, shape=(), positive=True, upper=600)
    if addr.startswith("inproc://"):  # a scheduler of this process: no network to probe
        done, client, err = _in_thread(lambda: distributed.Client(addr, timeout=timeout_s), timeout_s + 0.5)
        if not done or err is not None:
            raise ParameterError(f"cannot reach the Dask scheduler at {address!r}: {err or 'no answer'}")
        return client
    rest = addr.split("://", 1)[1]
    host, _, port = rest.rpartition(":")
    host = host.strip("[]")
    end = time.monotonic() + timeout_s

    def left():
        return max(end - time.monotonic(), 0.05)

    def fail(why):
        raise ParameterError(f"cannot reach the Dask scheduler at {address!r}: {why}") from None

    done, _, err = _in_thread(lambda: socket.getaddrinfo(host, int(port), type=socket.SOCK_STREAM), left())
    if not done:
        fail(f"looking up host {host!r} took more than {timeout_s:g} s")
    if err is not None:
        fail(f"unknown host {host!r} ({err})")
    try:
        with socket.create_connection((host, int(port)), timeout=left()):
            pass
    except TimeoutError:
        fail(f"no answer from port {port} within {timeout_s:g} s (a firewall, or nothing listening)")
    except OSError as exc:
        fail(f"{exc.strerror or exc} (is the scheduler running, and is the port right?)")
    done, kind, err = _in_thread(lambda: _handshake(addr, left()), left() + 0.5)
    if not done or isinstance(err, (TimeoutError, OSError)):
        fail(f"port {port} is open but did not answer Dask's handshake within {timeout_s:g} s: not a Dask "
             "scheduler (or a TLS scheduler addressed as tcp://)")
    if err is not None:
        fail(f"the peer does not speak Dask's protocol ({type(err).__name__}: {err})")
    if kind != "Scheduler":
        fail(f"the peer answered as {kind!r}, not as a Dask scheduler")
    done, client, err = _in_thread(lambda: distributed.Client(addr, timeout=left()), left() + 0.5)
    if not done or err is not None:
        fail(f"the client could not connect within {timeout_s:g} s ({err or 'no answer'})")
    return client


def _is_terminal(stream):
    """True when ``stream`` is a terminal (a file-like without ``isatty``, or a closed one, is not)."""
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


class TextProgress:
    """Progress of a sweep on a stream (stderr by default): a bar on a terminal, a few plain lines elsewhere.

    On a terminal the bar is redrawn in place (carriage returns).  A stream
    that is not a terminal (a log file, a pipe, CI's captured output) gets no
    carriage return: one plain line each time another tenth of the chunks is
    done, and one at the end.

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

    #: Plain lines on a stream that is not a terminal: one per this fraction of the chunks.
    LINE_EVERY = 0.1

    def __init__(self, total, label="sweep", stream=None, width=30, enabled=True):
        self.total = max(int(total), 1)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.width = width
        self.enabled = enabled
        self.terminal = _is_terminal(self.stream)
        self.done = 0
        self._lines = 0  # tenths reported as plain lines
        self.t0 = time.perf_counter()
        self._draw()

    def _status(self):
        frac = self.done / self.total
        return frac, f"{self.done}/{self.total} chunks {100 * frac:5.1f}% {time.perf_counter() - self.t0:7.1f} s"

    def _draw(self, end=""):
        if not self.enabled:
            return
        frac, status = self._status()
        if self.terminal:
            bar = "#" * round(frac * self.width)
            self.stream.write(f"\r{self.label}: [{bar:<{self.width}}] {status}{end}")
        else:
            tenths = int(frac / self.LINE_EVERY + 1e-9)
            if not (end or tenths > self._lines) or self.done == 0:
                return
            self._lines = tenths
            self.stream.write(f"{self.label}: {' '.join(status.split())}\n")
        self.stream.flush()

    def update(self, k=1):
        """Count ``k`` more chunks done and show the progress."""
        self.done += k
        self._draw()

    def close(self):
        """End the bar (a newline on a terminal; the last plain line elsewhere)."""
        if self.terminal or self.done < self.total:  # else the last update wrote the 100 % line
            self._draw(end="\n")


def _local_client(n_workers, processes):
    from distributed import Client, LocalCluster

    # ":0": any free port, so several clusters (or a running one) never clash on 8787.
    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=processes, dashboard_address=":0")
    return Client(cluster), cluster


def run_chunks(fn, args_list, *, backend="inprocess", scheduler=None, client=None, n_workers=None, processes=True,
               progress=False, label="sweep", max_in_flight=None, timeout_s=None, connect_timeout_s=CONNECT_TIMEOUT_S):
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
        Time allowed to reach a scheduler given by address (:func:`connect_scheduler`).

    Returns
    -------
    list
    """
    check_choice("backend", backend, BACKENDS)
    args_list = list(args_list)
    if scheduler is not None:
        scheduler = check_scheduler_address(scheduler)  # before anything runs or is imported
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
            client = connect_scheduler(scheduler, connect_timeout_s)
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
