"""The result protocol (activemount.results): JSON-safe data, and one shape for every result."""

from __future__ import annotations

import json

import numpy as np
import pytest

import activemount as am
from activemount.results import Result, dumps, json_safe

from helpers import REPO


def test_json_safe_never_writes_non_finite_numbers():
    data = {"f_hz": np.array([1.0, np.nan, np.inf]), "n": np.int64(3), "ok": np.bool_(True),
            "z": np.array([1 + 2j]), "nested": [{"x": -np.inf}], "m": np.array([[1.0, np.nan], [2.0, 3.0]])}
    out = json_safe(data)
    assert out == {"f_hz": [1.0, None, None], "n": 3, "ok": True, "z": {"re": [1.0], "im": [2.0]},
                   "nested": [{"x": None}], "m": [[1.0, None], [2.0, 3.0]]}
    json.loads(dumps(data))  # strict: allow_nan=False would raise on NaN


def _results():
    system = am.load_system(REPO / "systems" / "transverse_4mount.toml")
    f = np.geomspace(1, 100, 30)
    from activemount.mounts import MOUNT_D, compare_models, step_excitation
    from activemount.system import parametric_modes

    yield "modes", system.modes()
    yield "real_modes", system.modes("real")
    yield "decoupling", system.decoupling(f)
    yield "parametric", parametric_modes(system, "front", "position.z", [-0.12, -0.08], kind="real")
    yield "transients", compare_models({"linear": MOUNT_D}, step_excitation(0.0, 1.0, 0.01), 0.05)


RESULTS = list(_results())


@pytest.mark.parametrize("result", [r for _, r in RESULTS], ids=[n for n, _ in RESULTS])
def test_every_result_has_the_protocol(result):
    assert isinstance(result, Result)
    text = result.summary()
    assert isinstance(text, str) and text.strip() and str(result) == text
    json.dumps(result.to_dict(), allow_nan=False)
    fig = result.plot()
    assert fig is not None
    import matplotlib.pyplot as plt

    plt.close("all")
