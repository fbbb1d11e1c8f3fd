"""Dynamic load sensing: the force a hydraulic mount transmits, estimated from its chamber pressure (a virtual sensor).

Yoon and Singh (2010) measure the force a hydraulic mount transmits to a
rigid base indirectly, from the upper-chamber pressure ``p_1`` and the
relative motion ``x`` of the mount: by the force balance of the top
(``docs/theory.md#linear-mount``), ``F_T = k_r x + b_r dx/dt + A_r p_1``, so
with the estimator's own values of the rubber and the piston area,

.. math::

    \\hat F = \\hat A_r\\, p_1 + \\hat k_r\\, x + \\hat b_r\\, \\dot x .

The estimate needs no force transducer in the load path: a pressure sensor
in the chamber and a displacement (or velocity) sensor across the mount.
Its error is that of the estimator's parameters: with ``p_1 / x = A_r G(s)``
of the lumped fluid model (``G = (K - k_r - b_r s) / A_r^2``),

.. math::

    \\frac{\\hat F - F_T}{x} = (\\hat k_r - k_r) + (\\hat b_r - b_r) s + (\\hat A_r - A_r) A_r G(s),

in closed form at every frequency (:meth:`LoadSensedMount.sensing_error`).
The parameters are either the nominal ones (:meth:`LoadSensor.nominal`) or
identified from a bench test that measured ``x``, ``p_1`` and ``F_T``
(:meth:`LoadSensor.identify`, linear least squares).

In a mounting system a :class:`LoadSensedMount` reports the estimate as the
plant output ``<mount>_F<axis>_est`` (N) and the pressure as
``<mount>_p_1`` (Pa), through the plant's monitored signals, so that a
design can feed the estimate back (``[signals] y`` of a design file).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..deprecation import moved_getattr
from ..errors import ParameterError
from ..results import Result, json_safe
from ..validation import check
from .elements import Element, _ret, as_f_hz
from .hydraulic import HydraulicMount

__all__ = ["LoadSensor", "LoadSensedMount", "LoadSensingAccuracy"]


@dataclass(frozen=True)
class LoadSensor:
    """Parameters of the force estimator ``F_est = A_r p_1 + k_r x + b_r x_dot`` (the estimator's own values)."""

    A_r: float
    """Effective piston area assumed by the estimator, m^2 (> 0)."""
    k_r: float
    """Rubber stiffness assumed by the estimator, N/m (>= 0)."""
    b_r: float = 0.0
    """Rubber viscous damping assumed by the estimator, N s/m (>= 0)."""

    def __post_init__(self):
        where = type(self).__name__
        object.__setattr__(self, "A_r", check("A_r", self.A_r, shape=(), positive=True, where=where))
        object.__setattr__(self, "k_r", check("k_r", self.k_r, shape=(), nonnegative=True, where=where))
        object.__setattr__(self, "b_r", check("b_r", self.b_r, shape=(), nonnegative=True, where=where))

    @classmethod
    def nominal(cls, mount):
        """The mount's own ``A_r, k_r, b_r`` (an estimator that knows the mount exactly)."""
        return cls(A_r=mount.A_r, k_r=mount.k_r, b_r=mount.b_r)

    @classmethod
    def identify(cls, f_hz, x, p_1, F_T):
        """Estimator parameters from a bench test: complex amplitudes of ``x`` (m), ``p_1`` (Pa) and ``F_T`` (N).

        Linear least squares of ``F_T = A_r p_1 + k_r x + b_r j omega x`` over all
        frequencies (real and imaginary parts), each equation weighted by ``1/|F_T|``
        so that every frequency counts alike.

        Raises
        ------
        ParameterError
            Fewer than two frequencies, non-finite values, or an estimate that is
            not physical (``A_r <= 0``, ``k_r < 0`` or ``b_r < 0``).
        """
        where = "LoadSensor.identify"
        f = check("f_hz", f_hz, shape=(None,), nonnegative=True, where=where)
        cols = []
        for name, v in (("x", x), ("p_1", p_1), ("F_T", F_T)):
            v = np.asarray(v, dtype=complex)
            if v.shape != f.shape or not np.all(np.isfinite(v)):
                raise ParameterError(f"{where}: parameter '{name}' must be finite complex amplitudes, one per "
                                     f"frequency (shape {f.shape})")
            cols.append(v)
        X, P, F = cols
        if f.size < 2:
            raise ParameterError(f"{where}: {f.size} frequencies are too few to identify A_r, k_r and b_r")
        w = 1 / np.maximum(np.abs(F), 1e-300)
        M = np.column_stack([P, X, 2j * np.pi * f * X]) * w[:, None]
        A = np.vstack([M.real, M.imag])
        scale = np.linalg.norm(A, axis=0)
        sol = np.linalg.lstsq(A / scale, np.concatenate([(F * w).real, (F * w).imag]), rcond=None)[0] / scale
        A_r, k_r, b_r = (float(v) for v in sol)
        if not (A_r > 0 and k_r >= 0 and b_r >= 0):
            raise ParameterError(f"{where}: the bench data give A_r = {A_r:.4g} m^2, k_r = {k_r:.4g} N/m, "
                                 f"b_r = {b_r:.4g} N s/m, which violate the rule A_r > 0, k_r >= 0, b_r >= 0")
        return cls(A_r=A_r, k_r=k_r, b_r=b_r)

    def estimate(self, f_hz, x, p_1):
        """``F_est`` (N, complex amplitudes) from the amplitudes of ``x`` (m) and ``p_1`` (Pa)."""
        f = as_f_hz(f_hz)
        F = self.A_r * np.asarray(p_1) + (self.k_r + 2j * np.pi * f * self.b_r) * np.asarray(x)
        return _ret(f_hz, F)


@dataclass(frozen=True, eq=False)
class LoadSensingAccuracy(Result):
    """The load-sensing estimate against the true force of the linear model, per unit deflection."""

    f_hz: np.ndarray
    """Frequencies, Hz."""
    estimate: np.ndarray = field(repr=False)
    """``F_est / x`` (N/m, complex)."""
    true: np.ndarray = field(repr=False)
    """``F_T / x`` = the mount's dynamic stiffness (N/m, complex)."""

    @property
    def relative_error(self):
        """``(F_est - F_T) / |F_T|`` (complex)."""
        return (self.estimate - self.true) / np.abs(self.true)

    @property
    def magnitude_error(self):
        """Relative error of ``|F_est|``."""
        return np.abs(self.estimate) / np.abs(self.true) - 1

    @property
    def phase_error_deg(self):
        """Phase of ``F_est / F_T``, degrees."""
        return np.degrees(np.angle(self.estimate / self.true))

    def summary(self):
        i = int(np.argmax(np.abs(self.relative_error)))
        return (f"load sensing {self.f_hz[0]:g}-{self.f_hz[-1]:g} Hz: largest error "
                f"{100 * abs(self.relative_error[i]):.3g} % of |F_T| at {self.f_hz[i]:.4g} Hz; |F| error up to "
                f"{100 * np.max(np.abs(self.magnitude_error)):.3g} %, phase up to "
                f"{np.max(np.abs(self.phase_error_deg)):.3g} deg")

    def to_dict(self):
        return json_safe(dict(f_hz=self.f_hz, magnitude_error=self.magnitude_error,
                              phase_error_deg=self.phase_error_deg,
                              max_relative_error=float(np.max(np.abs(self.relative_error)))))

    def plot(self, ax=None, **kwargs):
        """Error of the estimate against frequency (magnitude in percent, phase in degrees)."""
        from ..plotting._common import figure_axes

        fig, axes = figure_axes(ax, 2, 1, sharex=True, figsize=(6.4, 4.8))
        axes[0].semilogx(self.f_hz, 100 * self.magnitude_error)
        axes[1].semilogx(self.f_hz, self.phase_error_deg)
        axes[0].set_ylabel("|F_est|/|F_T| - 1 (%)")
        axes[1].set_ylabel("phase error (deg)")
        axes[1].set_xlabel("frequency (Hz)")
        for a in axes:
            a.grid(True, which="both", alpha=0.3)
        axes[0].set_title(kwargs.get("title", "load-sensing estimate against the true force"))
        return fig


@dataclass(frozen=True, eq=False)
class LoadSensedMount(Element):
    """A hydraulic mount with a load-sensing estimate of its force (Yoon and Singh 2010).

    Passive analyses see the mount itself (``dynamic_stiffness``, the
    ``[x, x_dot] -> F_T`` block); a mounting-system plant also reports the
    estimate ``F_T_est`` (N) and the pressure ``p_1`` (Pa) as outputs
    ``<mount>_F<axis>_est`` and ``<mount>_p_1``.

    Examples
    --------
    >>> from activemount.mounts import MOUNT_D
    >>> m = LoadSensedMount(MOUNT_D, LoadSensor(A_r=1.02 * MOUNT_D.A_r, k_r=MOUNT_D.k_r, b_r=MOUNT_D.b_r))
    >>> err = m.sensing_error([1.0, 100.0])
    >>> bool(abs(err.relative_error[1]) < 0.02)
    True
    """

    mount: HydraulicMount
    """The hydraulic mount (fixed or free decoupler)."""
    sensor: LoadSensor | None = None
    """The estimator's parameters; ``None``: the mount's own (:meth:`LoadSensor.nominal`)."""

    model = "hydraulic"
    monitor_signals: ClassVar[tuple] = (("F_T_est", "N", "load-sensing estimate of the transmitted force"),
                                        ("p_1", "Pa", "upper-chamber gauge pressure"))

    def __post_init__(self):
        if not isinstance(self.mount, HydraulicMount):
            raise ParameterError(f"LoadSensedMount: parameter 'mount' = {self.mount!r:.80} violates the rule: must "
                                 "be a HydraulicMount (the estimate needs its upper-chamber pressure)")
        sensor = LoadSensor.nominal(self.mount) if self.sensor is None else self.sensor
        if not isinstance(sensor, LoadSensor):
            raise ParameterError(f"LoadSensedMount: parameter 'sensor' = {sensor!r:.80} violates the rule: must be "
                                 "a LoadSensor (or None for the mount's own values)")
        object.__setattr__(self, "sensor", sensor)

    def dynamic_stiffness(self, f_hz):
        return self.mount.dynamic_stiffness(f_hz)

    @property
    def static_stiffness(self):
        return self.mount.static_stiffness

    def rates(self, f_hz):
        return self.mount.rates(f_hz)

    def pressure_per_deflection(self, f_hz):
        """``p_1 / x`` (Pa/m) in closed form, ``(K - k_r - b_r s) / A_r``."""
        f = as_f_hz(f_hz)
        s = 2j * np.pi * f
        m = self.mount
        return _ret(f_hz, (np.atleast_1d(m.dynamic_stiffness(f)) - m.k_r - m.b_r * s) / m.A_r)

    def estimate_per_deflection(self, f_hz):
        """``F_est / x`` (N/m) in closed form."""
        f = as_f_hz(f_hz)
        P = np.atleast_1d(self.pressure_per_deflection(f))
        return _ret(f_hz, np.atleast_1d(self.sensor.estimate(f, np.ones_like(P), P)))

    def sensing_error(self, f_hz):
        """:class:`LoadSensingAccuracy`: the estimate against the true force ``F_T = K x``, closed form."""
        f = as_f_hz(f_hz)
        return LoadSensingAccuracy(f_hz=f, estimate=np.atleast_1d(self.estimate_per_deflection(f)),
                                   true=np.atleast_1d(self.mount.dynamic_stiffness(f)))

    def statespace(self, name=None, internal=False):
        """The mount's block; with ``internal`` also ``F_T_est`` (N) after the mount's internal outputs."""
        import control

        blk = self.mount.statespace(internal=True)
        if not internal:
            return self.mount.statespace(name=name)
        A, B, C, D = (np.asarray(m, float) for m in (blk.A, blk.B, blk.C, blk.D))
        outs = list(blk.output_labels)
        ip = outs.index("p_1")
        sen = self.sensor
        C_est = sen.A_r * C[[ip]]
        D_est = sen.A_r * D[[ip]] + np.array([[sen.k_r, sen.b_r]])
        return control.ss(A, B, np.vstack([C, C_est]), np.vstack([D, D_est]), inputs=list(blk.input_labels),
                          outputs=outs + ["F_T_est"], states=list(blk.state_labels), name=name)


__getattr__ = moved_getattr(__name__)
