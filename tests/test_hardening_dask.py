"""Issue 15, class 9: Dask scheduler addresses are checked first and reaching them is bounded as a whole.

A garbage address, an unknown scheme, a bad port or ``--scheduler ''`` is one line at once; a refused port,
an unknown host or an open port that is not a Dask scheduler is one line within ``CONNECT_TIMEOUT_S``
(5 s) plus the command's start.
"""

from __future__ import annotations

import socket
import threading
import time

import pytest

from activemount.errors import ParameterError
from activemount.sweep.distributed import CONNECT_TIMEOUT_S, check_scheduler_address, connect_scheduler, run_chunks

from helpers import REPO, bad_input

SWEEP = str(REPO / "designs" / "robustness_sweep.toml")
#: Generous bound on a refused connection: the connect timeout, the command's start and a loaded machine.
BOUND_S = CONNECT_TIMEOUT_S + 25


def _square(x):
    return x * x


def _serve(answer):
    """A local TCP server on a free port calling ``answer(connection)`` for each client; yields the port."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(8)
    conns, stop = [], threading.Event()

    def loop():
        srv.settimeout(0.2)
        while not stop.is_set():
            try:
                c = srv.accept()[0]
            except OSError:
                continue
            conns.append(c)
            answer(c)

    th = threading.Thread(target=loop, daemon=True)
    th.start()
    try:
        yield srv.getsockname()[1]
    finally:
        stop.set()
        th.join(2)
        for c in conns:
            c.close()
        srv.close()


@pytest.fixture
def silent_port():
    """A TCP port that accepts connections and never says a word (not a Dask scheduler)."""
    yield from _serve(lambda c: None)


@pytest.fixture
def chatty_port():
    """A TCP port that answers every connection with HTTP-like text and hangs up."""
    def answer(c):
        c.sendall(b"HTTP/1.0 400 Bad Request\r\n\r\n" * 4)
        c.close()

    yield from _serve(answer)


@pytest.fixture
def refused_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


BAD_ADDRESSES = [
    ("garbage", "::::garbage", r"is not an address like tcp://host:8786"),
    ("unknown-scheme", "foo://host:1", r"scheme 'foo' is not one of tcp, tls"),
    ("empty", "", r"must be an address like tcp://host:8786 \(empty: leave the option out"),
    ("blank", "  ", r"must be an address"),
    ("no-port", "tcp://host", r"is not an address like"),
    ("port-99999", "tcp://127.0.0.1:99999", r"port 99999 must lie in 1-65535"),
    ("port-0", "tcp://127.0.0.1:0", r"port 0 must lie in 1-65535"),
    ("spaces", "tcp://my host:8786", r"is not an address like"),
    ("ipv6-without-brackets", "tcp://::1:8786", r"is not an address like"),
]


@pytest.mark.parametrize("case, address, match", BAD_ADDRESSES, ids=[b[0] for b in BAD_ADDRESSES])
def test_bad_addresses_fail_at_once(tmp_path, monkeypatch, capsys, case, address, match):
    monkeypatch.chdir(tmp_path)
    bad_input(capsys, tmp_path, "sweep", SWEEP, "--samples", "10", "--no-progress", "--scheduler", address,
              match=r"--scheduler: .*" + match, bound_s=10)


@pytest.mark.parametrize("case, address, match", BAD_ADDRESSES, ids=[b[0] for b in BAD_ADDRESSES])
def test_bad_addresses_in_a_sweep_file(tmp_path, monkeypatch, capsys, case, address, match):
    monkeypatch.chdir(tmp_path)
    text = (REPO / "designs" / "robustness_sweep.toml").read_text().replace("../systems/", f"{REPO}/systems/")
    (tmp_path / "sw.toml").write_text(text.replace('backend = "inprocess"', f'scheduler = "{address}"'))
    bad_input(capsys, tmp_path, "sweep", "sw.toml", "--samples", "10", "--no-progress",
              match=r"sw\.toml: key 'sweep\.scheduler': .*" + match, bound_s=10)


def test_refused_port_fails_fast(tmp_path, monkeypatch, capsys, refused_port):
    monkeypatch.chdir(tmp_path)
    bad_input(capsys, tmp_path, "sweep", SWEEP, "--samples", "10", "--no-progress", "--scheduler",
              f"tcp://127.0.0.1:{refused_port}", match=r"--scheduler: cannot reach .*[Cc]onnection refused",
              bound_s=BOUND_S)


@pytest.mark.slow
def test_open_port_that_is_not_a_scheduler_fails_within_the_timeout(tmp_path, monkeypatch, capsys, silent_port):
    monkeypatch.chdir(tmp_path)
    bad_input(capsys, tmp_path, "sweep", SWEEP, "--samples", "10", "--no-progress", "--scheduler",
              f"tcp://127.0.0.1:{silent_port}", match=r"is open but did not answer Dask's handshake within 5 s",
              bound_s=BOUND_S)


def test_a_server_speaking_another_protocol_fails_within_the_timeout(chatty_port):
    t0 = time.monotonic()
    with pytest.raises(ParameterError, match="cannot reach the Dask scheduler"):
        connect_scheduler(f"tcp://127.0.0.1:{chatty_port}", timeout_s=3)
    assert time.monotonic() - t0 < 20


def test_unknown_host_fails_within_the_timeout():
    t0 = time.monotonic()
    with pytest.raises(ParameterError, match=r"unknown host 'no-such-host\.invalid'|took more than"):
        run_chunks(_square, [(1,)], scheduler="tcp://no-such-host.invalid:8786", connect_timeout_s=3)
    assert time.monotonic() - t0 < 20


def test_address_forms():
    assert check_scheduler_address("host:8786") == "tcp://host:8786"
    assert check_scheduler_address(" TLS://10.0.0.2:8786 ") == "tls://10.0.0.2:8786"
    assert check_scheduler_address("tcp://[::1]:8786") == "tcp://[::1]:8786"
    assert check_scheduler_address("inproc://10.1.2.3/4711/1") == "inproc://10.1.2.3/4711/1"
    for bad in (None, 8786, "inproc://x:1"):
        with pytest.raises(ParameterError):
            check_scheduler_address(bad)


@pytest.mark.timeout(120)
def test_a_real_scheduler_is_reached(tmp_path):
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0",
                      protocol="tcp") as cluster:
        assert cluster.scheduler_address.startswith("tcp://")
        out = run_chunks(_square, [(i,) for i in range(4)], scheduler=cluster.scheduler_address)
    assert out == [0, 1, 4, 9]
