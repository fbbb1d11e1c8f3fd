"""The directly assembled plant against ``control.interconnect`` of the same blocks.

``MountingSystem.plant()`` writes ``A, B, C, D`` from the rigid body and the
element blocks; ``_interconnect_plant()`` connects the body block and the
element blocks with :func:`control.interconnect` (python-control's own
algebra).  Both must give the same signal names, the same state order and
the same matrices, hence the same FRFs, for the shipped systems, a compliant
base, active mounts (their monitored outputs included), two active axes on
one mount, and many mounts.
"""

from __future__ import annotations

import dataclasses
from typing import ClassVar

import numpy as np
import pytest

import activemount as am
from activemount.mounts import MOUNT_D, VoigtElement
from activemount.mounts.active import ACTIVE_MOUNT_D, PIEZO_MOUNT, HydraulicActiveMount
from activemount.system import Base, Mount, MountingSystem

from helpers import SYSTEMS, frf_rel_err

#: Two assemblies of the same linear model differ by round-off in the products only.
RTOL_MATRICES = 1e-12
#: Equal matrices to 1e-12 give FRFs equal to about cond(j omega I - A) times that; the piezo
#: mount's stiff stack makes that condition number large (3.8e-10 measured on the active system).
RTOL_FRF = 1e-8


def assert_same_plant(system, wrench_inputs=False):
    P = system.plant(wrench_inputs=wrench_inputs)
    R = system._interconnect_plant(wrench_inputs=wrench_inputs)
    assert list(P.input_labels) == list(R.input_labels)
    assert list(P.output_labels) == list(R.output_labels) == system.output_names()
    assert list(P.state_labels) == list(R.state_labels)
    for name in "ABCD":
        a, b = np.asarray(getattr(P, name)), np.asarray(getattr(R, name))
        scale = max(np.max(np.abs(b)), 1.0) if b.size else 1.0
        assert a.shape == b.shape, name
        assert np.max(np.abs(a - b), initial=0.0) <= RTOL_MATRICES * scale, name
    w = 2 * np.pi * np.geomspace(0.5, 500.0, 60)
    assert frf_rel_err(np.asarray(P(1j * w)), np.asarray(R(1j * w))) <= RTOL_FRF
    return P


@pytest.mark.parametrize("path", SYSTEMS, ids=lambda p: p.stem)
@pytest.mark.parametrize("wrench", [False, True])
def test_shipped_systems(path, wrench):
    assert_same_plant(am.load_system(path), wrench_inputs=wrench)


def test_compliant_base_and_mixed_elements():
    s = am.load_system(SYSTEMS[-1])
    mounts = [dataclasses.replace(m, base=Base(mass=4.0 + i, stiffness=[1e6, 2e6, 3e6], damping=[10.0, 20.0, 30.0]))
              if i % 2 == 0 else m for i, m in enumerate(s.mounts)]
    P = assert_same_plant(MountingSystem(s.powertrain, mounts, name="base"))
    assert P.nstates > 2 * 6 + 6  # base coordinates are states


def _active_system():
    s = am.load_system(am.io.shipped_file("systems", "transverse_4mount.toml"))
    m0, m1, m2, m3 = s.mounts
    mounts = [dataclasses.replace(m0, elements=(m0.elements[0], m0.elements[1], ACTIVE_MOUNT_D)),
              # two active axes on one mount: inputs and monitors carry the axis
              dataclasses.replace(m1, elements=(PIEZO_MOUNT, m1.elements[1], ACTIVE_MOUNT_D)),
              m2, dataclasses.replace(m3, elements=(m3.elements[0], MOUNT_D, m3.elements[2]))]
    return MountingSystem(s.powertrain, mounts, name="active")


def test_active_elements_and_monitors():
    system = _active_system()
    P = assert_same_plant(system)
    assert P.input_labels == ["T", "engine_u", "transmission_up", "transmission_ur"]
    for name in ("engine_x_A", "engine_p_1", "transmission_x_A_p", "transmission_p_p", "transmission_p_1_r"):
        assert name in P.output_labels


@dataclasses.dataclass(frozen=True)
class _LoadSensingMount(HydraulicActiveMount):
    """An active mount that also reports its lower-chamber pressure: monitors are whatever an element lists."""

    monitor_signals: ClassVar[tuple] = HydraulicActiveMount.monitor_signals + (("p_2", "Pa", "lower chamber"),)


def test_any_listed_monitor_signal_is_an_output():
    s = am.load_system(am.io.shipped_file("systems", "transverse_4mount.toml"))
    el = _LoadSensingMount(**{f.name: getattr(ACTIVE_MOUNT_D, f.name) for f in dataclasses.fields(ACTIVE_MOUNT_D)})
    m0 = s.mounts[0]
    system = MountingSystem(s.powertrain, [dataclasses.replace(m0, elements=m0.elements[:2] + (el,))]
                            + list(s.mounts[1:]), name="load_sensing")
    P = assert_same_plant(system)
    assert P.output_labels[-3:] == ["engine_x_A", "engine_p_1", "engine_p_2"]


def test_many_mounts():
    s = _active_system()
    mounts = [dataclasses.replace(m, name=f"{m.name}{i}", position=m.position * (1 + 0.05 * i))
              for i in range(6) for m in s.mounts]
    mounts.append(Mount(name="soft", position=[0.0, 0.0, -0.3], elements=(VoigtElement(k=0.0),) * 3))
    P = assert_same_plant(MountingSystem(s.powertrain, mounts, name="many"))
    assert P.ninputs == 1 + 6 * 3
