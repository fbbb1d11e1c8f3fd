"""The state-space FRF in modal form against python-control's direct evaluation of the same plant.

``compute_frf(method="statespace")`` sums ``C v_k w_k^T B / (j omega - lambda_k)``
over the plant's eigenvalues.  Its accuracy depends on the condition number
of the eigenvector matrix (about 1e3 on the shipped systems): it must agree
with ``control.frequency_response`` (one solve per frequency) to
``RTOL_MODAL`` of each output/input pair's peak, and fall back to that
evaluation when the eigenvectors are ill-conditioned or a frequency sits on
an eigenvalue.
"""

from __future__ import annotations

import dataclasses

import control
import numpy as np
import pytest
import scipy.linalg

import activemount as am
from activemount.mounts.active import ACTIVE_MOUNT_D, PIEZO_MOUNT
from activemount.system import Base, MountingSystem
from activemount.system import frf as frf_module

from helpers import SYSTEMS, frf_rel_err

#: Modal FRF against the one-solve reference, relative to each pair's peak: the modal sum loses ~eps cond(V)
#: (<= 1.6e3: 4e-13), the reference ~eps cond(jwI - A) (<= 1.7e6 on the shipped systems: 4e-10).
RTOL_MODAL = 1e-9
#: With a piezo stack mount cond(jwI - A) reaches 5e7: the reference's round-off is ~eps x 5e7 = 1e-8.
RTOL_PIEZO = 1e-8
F = np.geomspace(0.2, 1000.0, 400)


def _active_piezo():
    s = am.load_system(am.io.shipped_file("systems", "transverse_4mount.toml"))
    m0, m1 = s.mounts[:2]
    mounts = [dataclasses.replace(m0, elements=m0.elements[:2] + (ACTIVE_MOUNT_D,)),
              dataclasses.replace(m1, elements=(PIEZO_MOUNT,) + m1.elements[1:],
                                  base=Base(mass=8.0, stiffness=[2e6, 2e6, 4e6], damping=[50.0, 50.0, 80.0]))]
    return MountingSystem(s.powertrain, mounts + list(s.mounts[2:]), name="active_piezo_base")


CASES = [pytest.param(lambda p=p: am.load_system(p), RTOL_MODAL, id=p.stem) for p in SYSTEMS] + [
    pytest.param(_active_piezo, RTOL_PIEZO, id="active_piezo_base")]


def _reference(system):
    P = system.plant()
    return np.asarray(control.frequency_response(P, 2 * np.pi * F).complex)


@pytest.mark.parametrize(("make", "rtol"), CASES)
def test_modal_equals_frequency_response(make, rtol):
    system = make()
    H = np.asarray(system.frf(F, method="statespace").frdata)
    assert frf_rel_err(H, _reference(system)) <= rtol
    assert frf_module._modal_form(system)[0] is not None  # the modal form was used


def test_piezo_modal_equals_balanced_direct_solve():
    system = _active_piezo()
    P = system.plant()
    A, B, C, D = (np.asarray(X, float) for X in (P.A, P.B, P.C, P.D))
    Ab, (sc, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    s = 2j * np.pi * F
    X = np.linalg.solve(s[:, None, None] * np.eye(A.shape[0]) - Ab,
                        np.broadcast_to((B / sc[:, None]).astype(complex), (s.size,) + B.shape))
    ref = np.einsum("pk,fkm->pmf", C * sc[None, :], X) + D[:, :, None]
    # the balanced plant's jwI - A has cond <= 6e4: its solve is good to ~1e-11, the modal sum to ~eps cond(V)
    assert frf_rel_err(system.frf(F, method="statespace").frdata, ref) <= 1e-9


def test_selected_signals_and_agreement_with_direct_inversion():
    system = _active_piezo()
    outs, ins = ["engine_Fr", "front_dq", "engine_x_A", "x"], ["transmission_u", "T"]
    a = system.frf(F, outputs=outs, inputs=ins, method="statespace")
    b = system.frf(F, outputs=outs, inputs=ins, method="direct")
    assert list(a.output_labels) == outs and list(a.input_labels) == ins
    assert frf_rel_err(a.frdata, b.frdata) <= 1e-7  # two independent methods (direct: element FRFs)


def test_ill_conditioned_eigenvectors_fall_back(monkeypatch):
    system = am.load_system(SYSTEMS[0])
    monkeypatch.setattr(frf_module, "MODAL_COND_LIMIT", 0.0)
    H = np.asarray(system.frf(F, method="statespace").frdata)
    assert frf_module._modal_form(system)[0] is None
    assert np.array_equal(H, _reference(system))


def test_frequency_on_an_eigenvalue_is_evaluated_directly():
    # Dampers only (no stiffness): the rigid-body DOFs are free, A has the eigenvalue 0 six times.
    s = am.load_system(am.io.shipped_file("systems", "transverse_4mount.toml"))
    soft = [dataclasses.replace(m, elements=tuple(am.mounts.VoigtElement(k=0.0, c=300.0) for _ in range(3)))
            for m in s.mounts]
    system = MountingSystem(s.powertrain, soft, name="free")
    lam = np.linalg.eigvals(np.asarray(system.plant().A))
    # zero eigenvalues come out within ~eps ||A|| (||A|| = 34: 8e-15); the next is 6 rad/s
    assert np.sum(np.abs(lam) < 1e-9) == 6
    f = np.array([0.0, 1.0, 10.0])
    outs = ["x", "engine_Fp"]
    # system.frf refuses a free body (FreeBodyError, tests/test_hardening_free_bodies.py); the modal
    # evaluation underneath is exercised directly here.
    from activemount.system.frf import statespace_response

    idx = [system.output_names().index(o) for o in outs]
    # python-control warns at its singular point: the 0 Hz response came from its evaluation.
    with pytest.warns(RuntimeWarning, match="singular matrix"):
        H = statespace_response(system, 2 * np.pi * f, idx, [0])
    with pytest.warns(RuntimeWarning, match="singular matrix"):
        ref = np.asarray(system.plant()(2j * np.pi * f))[idx][:, [0]]
    assert np.isfinite(H[:, :, 1:]).all()
    assert frf_rel_err(H[:, :, 1:], ref[:, :, 1:]) <= RTOL_MODAL
    np.testing.assert_array_equal(H[:, :, 0], ref[:, :, 0])  # the direct evaluation's own value at 0 Hz
