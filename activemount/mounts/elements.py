"""Mount elements: the common interface and the elastomeric (Voigt, tabulated) kinds.

An *element* is one axis of a mount: a linear relation between the deflection
``x`` of that axis (positive in compression) and the force ``F_T`` it transmits
to the base.  Every element offers

* ``dynamic_stiffness(f_hz)``: complex dynamic stiffness ``K(j omega)`` in N/m;
* ``rates(f_hz)``: the frequency-dependent rates ``k(omega) = Re K`` (N/m) and
  ``c(omega) = Im K / omega`` (N s/m) used by direct inversion;
* ``statespace()``: a minimal :class:`control.StateSpace` with inputs
  ``x`` (deflection, m) and ``x_dot`` (deflection rate, m/s) and output ``F_T``
  (N), when the element has a finite-dimensional realization.

Both inputs are needed because ``K(s)`` of a Voigt element (and of the rubber
path of every hydraulic mount) contains ``c s``, which is not proper on ``x``
alone.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.interpolate

from ..errors import NotRealizableError, OutOfRangeError, ShapeError
from ..validation import check, check_plausible

__all__ = [
    "Element",
    "VoigtElement",
    "TabulatedElement",
    "ELEMENT_INPUTS",
    "ELEMENT_OUTPUT",
    "as_f_hz",
]

#: Input names of every element block: deflection (m) and deflection rate (m/s).
ELEMENT_INPUTS = ("x", "x_dot")
#: Output name of every element block: force transmitted to the base (N).
ELEMENT_OUTPUT = "F_T"


def as_f_hz(f_hz, name="f_hz", where=None):
    """Validate a frequency argument in Hz: a scalar or a non-empty 1-D array, non-negative, finite.

    The values must lie within the ``frequency`` range of :data:`activemount.validation.PLAUSIBLE_RANGES`.

    Parameters
    ----------
    f_hz : float or array_like
        Frequency or frequencies, Hz.
    name : str
        Parameter name in the message.
    where : str, optional
        Context prefix of the message.

    Returns
    -------
    ndarray
        Shape ``(n,)`` float array (a scalar becomes one element).

    Raises
    ------
    ParameterError
        For an empty, 2-D, negative, NaN, infinite or implausibly high frequency.
    """
    arr = check(name, f_hz, nonnegative=True, where=where)
    if np.ndim(arr) > 1:
        raise ShapeError(f"{where + ': ' if where else ''}parameter '{name}' of shape {np.shape(arr)} violates the "
                         "rule: must be a scalar or one-dimensional")
    if np.size(arr) == 0:
        raise ShapeError(f"{where + ': ' if where else ''}parameter '{name}' = [] violates the rule: at least one "
                         "frequency is required")
    check_plausible(name, arr, "frequency", where=where)
    return np.atleast_1d(np.asarray(arr, dtype=float))


def _ret(f_in, values):
    """Return a scalar for a scalar query, an array otherwise."""
    return values[0] if np.ndim(f_in) == 0 else values


class Element:
    """Common interface of mount elements (mixin for frozen dataclasses).

    Subclasses implement :meth:`dynamic_stiffness` and, when realizable,
    :meth:`statespace`.
    """

    #: Model name used in system and parameter files.
    model = "element"
    #: True for active elements (an actuator command input ``u``; see ``mounts.active``).
    is_active = False
    #: Internal signals of the block that a mounting-system plant reports for this element:
    #: (name of the block output of ``statespace(internal=True)``, unit, what it is).
    monitor_signals = ()

    def dynamic_stiffness(self, f_hz):  # pragma: no cover - interface
        """Complex dynamic stiffness ``K(j 2 pi f)`` in N/m."""
        raise NotImplementedError

    def statespace(self, name=None):
        """Minimal state-space block ``[x, x_dot] -> F_T``."""
        raise NotRealizableError(
            f"{type(self).__name__} has no finite-dimensional state-space realization; "
            "use direct inversion (method='direct') for frequency responses"
        )

    def monitor_frf(self, f_hz):
        """Frequency responses of the :attr:`monitor_signals` to the deflection and to the command.

        Parameters
        ----------
        f_hz : array_like
            Frequencies, Hz.

        Returns
        -------
        per_deflection, per_command : ndarray, complex, shape (n_monitor, n_freq)
            Each monitored signal per unit deflection ``x`` (the ``x`` and
            ``x_dot`` paths combined, ``H_x + j omega H_xdot``) and per unit
            command ``u`` (m), in the signal's unit per m; zero per command for
            an element without one.
        """
        f = as_f_hz(f_hz)
        w = 2 * np.pi * f
        blk = self.statespace(internal=True)
        H = np.asarray(blk(1j * w)).reshape(blk.noutputs, blk.ninputs, f.size)
        rows = [list(blk.output_labels).index(name) for name, _, _ in self.monitor_signals]
        inputs = list(blk.input_labels)
        ix, ixd = inputs.index("x"), inputs.index("x_dot")
        per_u = H[rows, inputs.index("u")] if "u" in inputs else np.zeros((len(rows), f.size), complex)
        return H[rows, ix] + 1j * w * H[rows, ixd], per_u

    @property
    def realizable(self):
        """True when :meth:`statespace` is available."""
        try:
            self.statespace()
        except NotRealizableError:
            return False
        return True

    def loss_angle_deg(self, f_hz):
        """Loss angle ``atan2(Im K, Re K)`` in degrees."""
        return np.degrees(np.angle(self.dynamic_stiffness(f_hz)))

    def rates(self, f_hz):
        """Frequency-dependent rates ``(k, c)``: ``K = k + j omega c``.

        At ``f_hz = 0`` the damping rate is the limit ``dIm K / d omega``,
        computed from the state-space block.

        Returns
        -------
        k : ndarray
            Storage stiffness in N/m.
        c : ndarray
            Equivalent viscous damping in N s/m.
        """
        f = as_f_hz(f_hz)
        K = np.atleast_1d(self.dynamic_stiffness(f))
        omega = 2 * np.pi * f
        k = K.real.copy()
        c = np.empty_like(k)
        nz = omega > 0
        c[nz] = K.imag[nz] / omega[nz]
        if np.any(~nz):
            c[~nz] = self._zero_frequency_damping()
        return _ret(f_hz, k), _ret(f_hz, c)

    def _zero_frequency_damping(self):
        # K(s) = D_x + s D_v + C (sI - A)^-1 (B_x + s B_v); dK/ds at s = 0 is real.
        ss = self.statespace()
        A, B, C, D = (np.asarray(m, dtype=float) for m in (ss.A, ss.B, ss.C, ss.D))
        val = D[0, 1]
        if A.size:
            Ainv = np.linalg.inv(A)
            val += float(-(C @ Ainv @ Ainv @ B[:, [0]])[0, 0] - (C @ Ainv @ B[:, [1]])[0, 0])
        return val

    @property
    def static_stiffness(self):
        """Static stiffness ``K(0)`` in N/m."""
        return float(np.real(self.dynamic_stiffness(0.0)))

    def frd(self, f_hz, name=None):
        """Dynamic stiffness as :class:`control.FrequencyResponseData` (``x -> F_T``)."""
        import control

        f = as_f_hz(f_hz)
        K = np.atleast_1d(self.dynamic_stiffness(f))
        return control.frd(
            K.reshape(1, 1, -1), 2 * np.pi * f, inputs=["x"], outputs=[ELEMENT_OUTPUT], name=name
        )

    def plot(self, f_hz, ax=None, label=None, **kwargs):
        """Plot ``|K|`` (N/mm) and loss angle (deg); see :func:`activemount.plotting.plot_stiffness`."""
        from .. import plotting

        return plotting.plot_stiffness([self], f_hz, labels=[label] if label else None, ax=ax, **kwargs)


def _voigt_block(k, c, name=None):
    import control

    return control.ss(
        np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), np.array([[k, c]]),
        inputs=list(ELEMENT_INPUTS), outputs=[ELEMENT_OUTPUT], name=name,
    )


@dataclass(frozen=True)
class VoigtElement(Element):
    """Kelvin-Voigt element: spring ``k`` in parallel with a dashpot ``c``.

    ``K(j omega) = k + j omega c``.

    Examples
    --------
    >>> e = VoigtElement(k=200e3, c=2000.0)
    >>> complex(e.dynamic_stiffness(0.0))
    (200000+0j)
    """

    k: float
    """Stiffness in N/m (>= 0)."""
    c: float = 0.0
    """Viscous damping in N s/m (>= 0)."""

    model = "voigt"

    def __post_init__(self):
        where = type(self).__name__
        object.__setattr__(self, "k", check("k", self.k, shape=(), nonnegative=True, where=where))
        object.__setattr__(self, "c", check("c", self.c, shape=(), nonnegative=True, where=where))
        check_plausible("k", self.k, "element_rate", where=where)
        check_plausible("c", self.c, "element_damping", where=where)

    def dynamic_stiffness(self, f_hz):
        f = as_f_hz(f_hz)
        return _ret(f_hz, self.k + 1j * 2 * np.pi * f * self.c)

    def rates(self, f_hz):
        f = as_f_hz(f_hz)
        return _ret(f_hz, np.full(f.shape, self.k)), _ret(f_hz, np.full(f.shape, self.c))

    def statespace(self, name=None):
        return _voigt_block(self.k, self.c, name)


@dataclass(frozen=True)
class TabulatedElement(Element):
    """Element with tabulated, frequency-dependent rates ``k(f)`` and ``c(f)``.

    Values between table points are interpolated (monotone cubic, PCHIP, so
    that a monotone table stays monotone); a query outside the table raises
    :class:`~activemount.errors.OutOfRangeError` instead of extrapolating.

    The element has no finite state-space realization: use it with direct
    inversion, or take :meth:`voigt_at` a reference frequency.
    """

    frequency_hz: np.ndarray = field(repr=False)
    """Table frequencies in Hz, strictly increasing, >= 0."""
    stiffness: np.ndarray = field(repr=False)
    """Stiffness ``k(f)`` in N/m at each table frequency (>= 0)."""
    damping: np.ndarray = field(repr=False)
    """Viscous damping ``c(f)`` in N s/m at each table frequency (>= 0)."""

    model = "tabulated"

    def __post_init__(self):
        where = type(self).__name__
        f = check("frequency_hz", self.frequency_hz, shape=(None,), nonnegative=True, increasing=True, where=where)
        n = f.size
        if n < 2:
            raise ShapeError(f"{where}: parameter 'frequency_hz' with {n} value(s) violates the rule: a table needs "
                             "at least 2 frequencies")
        check_plausible("frequency_hz", f, "frequency", where=where)
        k = check("stiffness", self.stiffness, shape=(n,), nonnegative=True, where=where)
        c = check("damping", self.damping, shape=(n,), nonnegative=True, where=where)
        check_plausible("stiffness", k, "element_rate", where=where)
        check_plausible("damping", c, "element_damping", where=where)
        for attr, val in (("frequency_hz", f), ("stiffness", k), ("damping", c)):
            val = val.copy()
            val.setflags(write=False)
            object.__setattr__(self, attr, val)
        object.__setattr__(self, "_k_of_f", scipy.interpolate.PchipInterpolator(f, k, extrapolate=False))
        object.__setattr__(self, "_c_of_f", scipy.interpolate.PchipInterpolator(f, c, extrapolate=False))

    def __repr__(self):
        return (
            f"TabulatedElement({self.frequency_hz.size} points, "
            f"{self.frequency_hz[0]:g}-{self.frequency_hz[-1]:g} Hz)"
        )

    def _in_range(self, f):
        lo, hi = self.frequency_hz[0], self.frequency_hz[-1]
        bad = (f < lo * (1 - 1e-12)) | (f > hi * (1 + 1e-12))
        if np.any(bad):
            raise OutOfRangeError(
                f"TabulatedElement: frequency {f[bad][0]:.6g} Hz is outside the table "
                f"[{lo:g}, {hi:g}] Hz; extend the table rather than extrapolate"
            )
        return np.clip(f, lo, hi)

    def rates(self, f_hz):
        f = self._in_range(as_f_hz(f_hz))
        return _ret(f_hz, self._k_of_f(f)), _ret(f_hz, self._c_of_f(f))

    def dynamic_stiffness(self, f_hz):
        f = as_f_hz(f_hz)
        k, c = self.rates(f)
        return _ret(f_hz, k + 1j * 2 * np.pi * f * c)

    @property
    def static_stiffness(self):
        """Stiffness at the lowest table frequency (N/m); exact when the table starts at 0 Hz."""
        return float(self.stiffness[0])

    def voigt_at(self, f_hz):
        """Constant-rate Voigt element equal to this one at ``f_hz``."""
        k, c = self.rates(float(f_hz))
        return VoigtElement(k=float(k), c=float(c))
