"""Exception and warning hierarchy of activemount.

Every error the package raises on purpose derives from :class:`ActiveMountError`
and from the Python built-in that fits it, so ``except ValueError`` keeps working
for users who do not know this package's types.
"""

__all__ = [
    "ActiveMountError",
    "ParameterError",
    "ShapeError",
    "OutOfRangeError",
    "ImplausibleValueError",
    "FreeBodyError",
    "SizeLimitError",
    "SystemFileError",
    "DataFileError",
    "StudyOutputError",
    "NotRealizableError",
    "SynthesisError",
    "PreconditionError",
    "RequirementError",
    "SolverError",
    "SolverTimeoutError",
    "NoRealModesError",
    "ActiveMountWarning",
    "ActiveMountDeprecationWarning",
    "ClampWarning",
    "PlausibilityWarning",
    "NormMismatchWarning",
]


class ActiveMountError(Exception):
    """Base class of every error raised on purpose by activemount."""


class ParameterError(ActiveMountError, ValueError):
    """A parameter has a bad value (sign, finiteness, range, type)."""


class ShapeError(ParameterError):
    """An array parameter has the wrong shape."""


class OutOfRangeError(ParameterError):
    """A query lies outside the range where data or a model is defined."""


class ImplausibleValueError(ParameterError):
    """A value lies outside the physically possible range stated for its quantity.

    The ranges are :data:`activemount.validation.PLAUSIBLE_RANGES`; the message
    names the value, the range and why the range is what it is.
    """


class FreeBodyError(ParameterError):
    """The mounts leave the powertrain free to move in some direction (a free body or a mechanism).

    The static stiffness matrix is singular; the message names the free
    translations and rotations, so that no 0 Hz mode or infinite static
    deflection is reported as a result.
    """


class SizeLimitError(ParameterError):
    """A request would need more work or memory than a stated limit.

    The message gives the estimate, the limit (a named constant) and how to
    go on (fewer points, chunks, or the option that raises the limit).
    """


class SystemFileError(ParameterError):
    """A system, design or parameter file is malformed.

    The message names the file and the key.
    """


class DataFileError(ParameterError):
    """A measured-data file (CSV) is malformed.

    The message names the file, the line and the column.
    """


class StudyOutputError(ActiveMountError, OSError):
    """An output folder cannot be written (the message names the path and the reason)."""


class NotRealizableError(ActiveMountError, ValueError):
    """A model has no finite-dimensional state-space realization."""


class SynthesisError(ActiveMountError, ValueError):
    """A controller synthesis problem cannot be solved as posed."""


class PreconditionError(SynthesisError):
    """A synthesis precondition (rank, stabilisability, ...) is violated."""


class RequirementError(SynthesisError):
    """A design does not reach a margin it requires (its ``[requirements]``).

    The message names the requirement, the value reached, the value required and the shortfall.
    """


class SolverError(ActiveMountError, RuntimeError):
    """A numerical solver failed."""


class SolverTimeoutError(SolverError, TimeoutError):
    """A numerical solver did not finish within its time bound."""


class NoRealModesError(SolverError):
    """A system has no real (undamped, constant-rate) modes at the frequency asked for.

    An element's storage stiffness ``Re K(f)`` is negative there (a hydraulic
    mount between its notch and its inertia-track resonance, for one), so the
    constant-rate stiffness matrix is not positive semi-definite and ``K phi =
    omega^2 M phi`` has an imaginary "frequency".  The message names the
    frequency, each element (mount and axis) with a negative storage stiffness
    and its value in N/m; the complex modes, which take each element's full
    ``K(s)``, exist.
    """


class ActiveMountWarning(UserWarning):
    """Base class of activemount's warnings."""


class ActiveMountDeprecationWarning(ActiveMountWarning, DeprecationWarning):
    """A deprecated name of activemount was used; the message names the current one."""


class ClampWarning(ActiveMountWarning):
    """A query outside a model's range was clamped to the nearest bound."""


class PlausibilityWarning(ActiveMountWarning):
    """A value is possible but unusual for its quantity (outside the advisory range); the message names it."""


class NormMismatchWarning(ActiveMountWarning):
    """A solver's claimed norm differs from the achieved closed-loop norm."""
