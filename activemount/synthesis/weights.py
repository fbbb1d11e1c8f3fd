"""Frequency weights of a generalized plant, shaped by corner frequencies in Hz.

A weight is ``W(s) = gain * prod(1 + s/w_z) prod(s^2/w_n^2 + 2 zeta s/w_n + 1)
/ (the same over the poles)`` with ``w = 2 pi f``: ``gain`` is therefore the
static gain and each corner frequency is where its factor turns.  This is the
loop-shaping convention of Skogestad and Postlethwaite (2005, ch. 2-3).

A performance weight that asks for force reduction only above a corner (where
an actuator has authority) is a second-order high-pass with a floor,
``W(s) = gain s^2 / (s^2 + 2 zeta w_c s + w_c^2) + floor``
(:func:`high_pass_weight`): ``gain + floor`` well above the corner, ``floor``
at 0 Hz, falling 40 dB per decade in between.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..validation import check

__all__ = ["shaped_weight", "high_pass_weight"]


def shaped_weight(gain, zeros_hz=(), poles_hz=(), zero_pairs=(), pole_pairs=()):
    """A proper SISO weight from its static gain and corner frequencies.

    Parameters
    ----------
    gain : float
        Static gain (finite, non-zero), in the unit of the weighted signal's inverse.
    zeros_hz, poles_hz : sequence of float
        Real corner frequencies in Hz (> 0).
    zero_pairs, pole_pairs : sequence of (f_hz, zeta)
        Complex pairs: natural frequency in Hz (> 0) and damping ratio (> 0).

    Returns
    -------
    float or control.TransferFunction
        A float when there is no pole (a constant weight).

    Raises
    ------
    ParameterError
        For a non-finite or zero gain, a non-positive frequency or damping
        ratio, or more zeros than poles (an improper weight).

    Examples
    --------
    >>> W = shaped_weight(1e-3, zeros_hz=[8.0], poles_hz=[80.0])
    >>> round(abs(complex(W(2j * np.pi * 1e4))), 6)   # high-frequency gain 1e-3 * 80 / 8
    0.01
    """
    g = check("gain", gain, shape=())
    if g == 0:
        raise ParameterError("shaped_weight: parameter 'gain' = 0 violates the rule: must be non-zero")
    zs = check("zeros_hz", list(zeros_hz), shape=(None,), positive=True) if len(zeros_hz) else np.zeros(0)
    ps = check("poles_hz", list(poles_hz), shape=(None,), positive=True) if len(poles_hz) else np.zeros(0)
    zp = check("zero_pairs", list(zero_pairs), shape=(None, 2), positive=True) if len(zero_pairs) else np.zeros((0, 2))
    pp = check("pole_pairs", list(pole_pairs), shape=(None, 2), positive=True) if len(pole_pairs) else np.zeros((0, 2))
    nz, npole = zs.size + 2 * len(zp), ps.size + 2 * len(pp)
    if nz > npole:
        raise ParameterError(f"shaped_weight: the weight has {nz} zeros but {npole} poles (improper); "
                             "add poles above the band")
    if npole == 0:
        return float(g)
    import control

    def poly(real, pairs):
        p = np.array([1.0])
        for f in real:
            p = np.polymul(p, [1 / (2 * np.pi * f), 1.0])
        for f, z in pairs:
            w = 2 * np.pi * f
            p = np.polymul(p, [1 / w**2, 2 * z / w, 1.0])
        return p

    return control.tf(g * poly(zs, zp), poly(ps, pp))


def high_pass_weight(gain, f_hz, zeta=0.5 ** 0.5, floor=0.0):
    """A second-order high-pass weight with a floor, ``gain s^2 / (s^2 + 2 zeta w s + w^2) + floor``.

    Parameters
    ----------
    gain : float
        Gain well above the corner (finite, non-zero; the unit of the weighted signal's inverse).
    f_hz : float
        Corner frequency in Hz (> 0), ``w = 2 pi f_hz``.
    zeta : float
        Damping ratio of the corner (> 0; ``1/sqrt(2)``: Butterworth, 0.5: 0 dB at the corner).
    floor : float
        Constant added (>= 0): the weight at 0 Hz.  A floor keeps the weight from vanishing at
        0 Hz, where its zeros would otherwise sit on the imaginary axis.

    Returns
    -------
    control.TransferFunction

    Examples
    --------
    >>> W = high_pass_weight(2e-2, 20.0, zeta=0.5, floor=1e-3)
    >>> [round(abs(complex(W(2j * np.pi * f))), 5) for f in (0.0, 20.0, 1e5)]
    [0.001, 0.02002, 0.021]
    """
    g = check("gain", gain, shape=())
    if g == 0:
        raise ParameterError("high_pass_weight: parameter 'gain' = 0 violates the rule: must be non-zero")
    f = check("f_hz", f_hz, shape=(), positive=True)
    z = check("zeta", zeta, shape=(), positive=True)
    fl = check("floor", floor, shape=(), nonnegative=True)
    import control

    w = 2 * np.pi * f
    den = [1.0, 2 * z * w, w * w]
    return control.tf(np.polyadd([g, 0.0, 0.0], np.multiply(fl, den)), den)
