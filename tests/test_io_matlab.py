"""MATLAB export: A, B, C, D, names and units survive a round trip through scipy.io.loadmat."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.io

from activemount import __version__, export_mat, load_system
from activemount.errors import ParameterError
from activemount.mounts import ACTIVE_MOUNT_D, MOUNT_D

from helpers import REPO


def _load(path):
    m = scipy.io.loadmat(path)

    def names(key):
        return [str(c[0]) if c.size else "" for c in m[key].ravel()]

    return m, names


@pytest.mark.parametrize("model, sys", [
    ("mount_D", MOUNT_D.statespace()),
    ("active_mount_D", ACTIVE_MOUNT_D.statespace()),
    (REPO / "systems" / "powertrain_1active_3passive.toml",
     load_system(REPO / "systems" / "powertrain_1active_3passive.toml").plant()),
], ids=["hydraulic", "active", "plant"])
def test_round_trip_reproduces_matrices_names_and_units(tmp_path, model, sys):
    out = export_mat(model, tmp_path / "m.mat")
    m, names = _load(out)
    for key in "ABCD":
        expect = np.asarray(getattr(sys, key), float).reshape(m[key].shape)
        assert np.array_equal(m[key], expect), key  # bit for bit: format 5 stores doubles
    assert names("InputName") == list(sys.input_labels)
    assert names("OutputName") == list(sys.output_labels)
    assert names("StateName") == list(sys.state_labels)
    units = dict(zip(names("InputName") + names("OutputName"), names("InputUnit") + names("OutputUnit")))
    for signal, unit in {"x": "m", "x_dot": "m/s", "u": "m", "F_T": "N", "T": "N.m", "engine_u": "m",
                         "engine_Fr": "N", "rx": "rad"}.items():
        if signal in units:
            assert units[signal] == unit, signal
    assert str(m["generator"][0]) == f"activemount {__version__}"
    assert str(m["description"][0])


def test_closed_loop_of_a_design(tmp_path):
    from activemount import run_design
    from activemount.io import design_closed_loop

    design = REPO / "designs" / "powertrain_hinf.toml"
    m, names = _load(export_mat(design, tmp_path / "cl.mat"))
    cl = design_closed_loop(run_design(design))
    assert np.array_equal(m["A"], np.asarray(cl.A)) and names("InputName") == ["T"]
    assert names("OutputName")[-1] == "engine_u"


def test_nonlinear_model_and_bad_paths_are_refused(tmp_path):
    with pytest.raises(ParameterError, match="has no state space"):
        export_mat("mount_D_nonlinear", tmp_path / "n.mat")
    with pytest.raises(ParameterError, match="must end in .mat"):
        export_mat("mount_D", tmp_path / "n.fmu")
    with pytest.raises(ParameterError, match="does not exist"):
        export_mat("mount_D", tmp_path / "missing" / "n.mat")
    with pytest.raises(ParameterError, match="known model"):
        export_mat("mount_Q", tmp_path / "n.mat")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("umask", [0o022, 0o002, 0o077], ids=lambda m: f"umask {m:03o}")
def test_mat_file_gets_the_mode_of_a_newly_created_file(tmp_path, umask):
    # Written beside the output and renamed onto it: the mode must still be a new file's, 0o666 less the umask.
    import os
    import stat

    old = os.umask(umask)
    try:
        out = export_mat("mount_D", tmp_path / "m.mat")
    finally:
        os.umask(old)
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~umask
    assert [p.name for p in tmp_path.iterdir()] == ["m.mat"]  # no temporary file left
