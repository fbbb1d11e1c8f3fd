"""Dask backend: identical results to the in-process path on a local cluster; scheduler address; errors."""

import io

import numpy as np
import pytest

import activemount as am
from activemount.errors import ParameterError
from activemount.sweep import Constraint, Quantity, Tolerances, monte_carlo, run_chunks
from activemount.sweep.distributed import TextProgress

from helpers import REPO

pytest.importorskip("distributed")

SYSTEM = REPO / "systems" / "transverse_4mount.toml"
TOL = Tolerances(stiffness=0.15, position_m=0.003, orientation_deg=1.0)
REQ = [Constraint(Quantity("frequency", "roll"), 6.5, 8.0), Constraint(Quantity("decoupling", "rx"), lower=85.0)]


def _square(x):
    return x * x


@pytest.mark.slow
@pytest.mark.timeout(90)
def test_dask_local_cluster_equals_inprocess():
    s = am.load_system(SYSTEM)
    kw = dict(seed=11, chunk_size=400)
    ref = monte_carlo(s, 2000, TOL, REQ, **kw)
    got = monte_carlo(s, 2000, TOL, REQ, backend="dask", n_workers=2, processes=True, **kw)
    np.testing.assert_array_equal(got.samples, ref.samples)
    np.testing.assert_array_equal(got.probability, ref.probability)
    assert got.probability_all == ref.probability_all


@pytest.mark.timeout(60)
def test_dask_scheduler_address_and_threads():
    from distributed import LocalCluster

    s = am.load_system(SYSTEM)
    ref = monte_carlo(s, 600, TOL, REQ, seed=2, chunk_size=150, kind="complex")
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=":0") as cluster:
        got = monte_carlo(s, 600, TOL, REQ, seed=2, chunk_size=150, kind="complex",
                          scheduler=cluster.scheduler_address)
    np.testing.assert_array_equal(got.samples, ref.samples)


@pytest.mark.timeout(60)
def test_run_chunks_keeps_order_with_small_window(capsys):
    out = run_chunks(_square, [(i,) for i in range(12)], backend="dask", n_workers=2, processes=False,
                     max_in_flight=2, progress=True, label="squares")
    assert out == [i * i for i in range(12)]
    err = capsys.readouterr().err  # captured: not a terminal, so plain lines and no bar
    assert "\r" not in err and err.splitlines()[-1].startswith("squares: 12/12 chunks 100.0%")


class _Terminal(io.StringIO):
    """A text stream that says it is a terminal."""

    def isatty(self):
        return True


def test_progress_bar_is_drawn_in_place_only_on_a_terminal():
    tty = _Terminal()
    bar = TextProgress(4, label="sweep", stream=tty, width=8)
    for _ in range(4):
        bar.update()
    bar.close()
    text = tty.getvalue()
    assert text.count("\r") == 6 and text.endswith("\n") and text.count("\n") == 1  # start, 4 updates, close
    assert "\rsweep: [####    ] 2/4 chunks  50.0%" in text and "[########] 4/4 chunks 100.0%" in text


def test_progress_off_a_terminal_is_a_few_plain_lines(tmp_path):
    # A log file gets no carriage return and no bar: one line per tenth of the chunks, none for the start.
    log = tmp_path / "sweep.log"
    with open(log, "w") as fh:
        bar = TextProgress(250, label="sweep", stream=fh)
        for _ in range(250):
            bar.update()
        bar.close()
    text = log.read_text()
    assert "\r" not in text and "[" not in text
    assert [ln.split()[1] for ln in text.splitlines()] == [f"{25 * k}/250" for k in range(1, 11)]


def test_progress_stopped_early_off_a_terminal_ends_with_how_far_it_got():
    log = io.StringIO()
    bar = TextProgress(250, label="sweep", stream=log)
    bar.update(3)  # under a tenth: no line yet
    assert log.getvalue() == ""
    bar.close()
    assert log.getvalue() == f"sweep: 3/250 chunks 1.2% {log.getvalue().split()[-2]} s\n"


def test_disabled_progress_writes_nothing():
    tty = _Terminal()
    bar = TextProgress(3, stream=tty, enabled=False)
    bar.update(3)
    bar.close()
    assert tty.getvalue() == ""


@pytest.mark.timeout(30)
def test_unreachable_scheduler_is_a_clear_error():
    with pytest.raises(ParameterError, match="cannot reach the Dask scheduler at 'tcp://127.0.0.1:9'"):
        run_chunks(_square, [(1,)], scheduler="tcp://127.0.0.1:9", connect_timeout_s=2)
