"""Issue 15: property-based bad input.  Random and mutated system, design and CSV files fed to the loaders.

Starting from the shipped files, hypothesis deletes, retypes and rescales keys (by up to 1e+-300), puts in
NaN and infinity, nests values thousands deep, truncates, flips bytes and re-encodes.  Every outcome must
be either one clear error (the package's own, one line, naming the file) or a success with finite
results; never another exception, a hang (each example is bounded) or a file left behind.

Examples are derandomised (the same on every run) and their number is bounded, so the module takes well
under a minute on two cores.
"""

from __future__ import annotations

import json
import math
import tempfile
import tomllib
import warnings
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import activemount as am
from activemount.errors import ActiveMountError
from activemount.io.design import load_design

from helpers import GOOD, REPO, run_cli, tree

SYSTEM_TEXTS = [p.read_text() for p in sorted((REPO / "systems").glob("*.toml"))] + [GOOD]
DESIGN_TEXTS = [(REPO / "designs" / n).read_text() for n in ("sdof_hinf.toml", "powertrain_lqg.toml")]
STIFFNESS_CSV = (REPO / "data" / "mount_D_like_stiffness.csv").read_text()
PROFILE_CSV = "time_s,displacement_mm\n" + "".join(f"{0.01 * i:.3f},{np.sin(i / 3):.4f}\n" for i in range(40))

FUZZ = settings(max_examples=150, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


# ----------------------------------------------------------------------------- a small TOML writer
class _Nested:
    """A value wrapped in ``depth`` arrays, written as text (no Python recursion on either side)."""

    def __init__(self, value, depth):
        self.value, self.depth = value, depth


def _value(v):
    if isinstance(v, _Nested):
        return "[" * v.depth + _value(v.value) + "]" * v.depth
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v))
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(str(k))} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def dump_toml(doc):
    """Every top-level key as ``"key" = <inline value>``: valid TOML for any tree of tables and arrays."""
    return "".join(f"{json.dumps(str(k))} = {_value(v)}\n" for k, v in doc.items())


# ----------------------------------------------------------------------------- mutations
def _paths(node, prefix=()):
    """Every (path, value) in a parsed document."""
    out = []
    if len(prefix) > 20:  # deeper than any shipped file: nothing more to mutate there
        return []
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else []
    for k, v in items:
        out.append((prefix + (k,), v))
        out += _paths(v, prefix + (k,))
    return out


def _set(doc, path, value):
    node = doc
    for k in path[:-1]:
        node = node[k]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value


_DELETE = object()
REPLACEMENTS = st.one_of(
    st.just(_DELETE), st.just(math.nan), st.just(math.inf), st.just(-math.inf), st.just("nan"), st.just(True),
    st.just("x"), st.just([]), st.just({}), st.just(0), st.just(-1.0), st.just(1e308),
    st.integers(-10**20, 10**20), st.text(max_size=8), st.lists(st.floats(allow_nan=True), max_size=4),
)


@st.composite
def mutated_documents(draw, texts):
    doc = tomllib.loads(draw(st.sampled_from(texts)))
    for _ in range(draw(st.integers(0, 3))):  # 0: the shipped file itself, which must load
        paths = _paths(doc)
        if not paths:
            break
        path, value = draw(st.sampled_from(paths))
        kind = draw(st.sampled_from(["replace", "scale", "nest"]))
        if kind == "scale" and isinstance(value, (int, float)) and not isinstance(value, bool):
            new = value * 10.0 ** draw(st.sampled_from([-300, -30, -3, -1, 1, 3, 30, 300]))
        elif kind == "nest" and not isinstance(value, _Nested):
            new = _Nested(value, draw(st.sampled_from([2, 40, 3000])))
        else:
            new = draw(REPLACEMENTS)
        _set(doc, path, new)
    return dump_toml(doc)


@st.composite
def mangled_bytes(draw, texts):
    data = draw(st.sampled_from(texts)).encode()
    kind = draw(st.sampled_from(["truncate", "flip", "utf-16", "latin-1", "bom", "nul", "duplicate-line"]))
    if kind == "truncate":
        return data[: draw(st.integers(0, len(data)))]
    if kind == "flip":
        i = draw(st.integers(0, len(data) - 1))
        return data[:i] + bytes([draw(st.integers(0, 255))]) + data[i + 1:]
    if kind == "utf-16":
        return data.decode().encode("utf-16")
    if kind == "latin-1":
        return data.replace(b"\n", " é\n".encode("latin-1"), 1)
    if kind == "bom":
        return b"\xef\xbb\xbf" + data
    if kind == "nul":
        return data + b"\x00"
    lines = data.splitlines(keepends=True)
    i = draw(st.integers(0, len(lines) - 1))
    return b"".join(lines[: i + 1] + [lines[i]] + lines[i + 1:])


@st.composite
def mutated_csv(draw, text):
    lines = text.splitlines()
    head = next(i for i, ln in enumerate(lines) if ln and not ln.startswith("#"))
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(head, len(lines) - 1))
        cells = lines[i].split(",")
        j = draw(st.integers(0, len(cells) - 1))
        cells[j] = draw(st.sampled_from(["nan", "inf", "-inf", "1_0", "", "1e999", "1e-320", "x", "0x10", " 1 ",
                                         "-1", "0", "1e300", "-1e300", "1,5", "\"2\"", "frequency_hz"]))
        lines[i] = ",".join(cells)
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------- the property
def _check_error(exc, path):
    assert isinstance(exc, ActiveMountError), f"{type(exc).__name__}: {exc}"
    msg = str(exc)
    assert "\n" not in msg and msg, msg


def _finite(values):
    arr = np.asarray(values, dtype=complex)
    assert np.all(np.isfinite(arr)), values


def _load_and_use_system(path):
    s = am.load_system(path)
    M, K, C = s.matrices()
    _finite(M), _finite(K), _finite(C)
    _finite(s.modes("real").natural_frequency_hz)


def _run_loader(data, name, use):
    with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore", am.errors.PlausibilityWarning)  # unusual but possible: a warning only
        warnings.simplefilter("error", RuntimeWarning)  # an overflow or NaN on the way is a failure
        folder = Path(tmp)
        path = folder / name
        (path.write_bytes if isinstance(data, bytes) else path.write_text)(data)
        before = tree(folder)
        try:
            use(path)
        except Exception as exc:
            _check_error(exc, path)
        assert tree(folder) == before


@FUZZ
@given(st.one_of(mutated_documents(SYSTEM_TEXTS), mangled_bytes(SYSTEM_TEXTS)))
def test_system_loader_on_mutated_files(data):
    _run_loader(data, "s.toml", _load_and_use_system)


def _load_design(path):
    d = load_design(path)
    assert d.timeout_s > 0 and all(math.isfinite(b) for b in d.band_hz)


@FUZZ
@given(st.one_of(mutated_documents(DESIGN_TEXTS), mangled_bytes(DESIGN_TEXTS)))
def test_design_loader_on_mutated_files(data):
    # relative system paths of the shipped designs: resolve them from a copy next to the file
    text = data if isinstance(data, str) else None
    if text is not None:
        data = text.replace("../systems/", f"{REPO}/systems/")
    _run_loader(data, "d.toml", _load_design)


def _read_stiffness(path):
    d = am.read_stiffness_data(path)
    _finite(d.stiffness), _finite(d.frequency_hz), _finite(d.amplitude_mm)


def _read_profile(path):
    p = am.read_profile(path)
    _finite(p.x(np.linspace(0, p.t_last, 7)))


@FUZZ
@given(st.one_of(mutated_csv(STIFFNESS_CSV), mangled_bytes([STIFFNESS_CSV])))
def test_stiffness_csv_reader_on_mutated_files(data):
    _run_loader(data, "k.csv", _read_stiffness)


@FUZZ
@given(st.one_of(mutated_csv(PROFILE_CSV), mangled_bytes([PROFILE_CSV])))
def test_profile_csv_reader_on_mutated_files(data):
    _run_loader(data, "p.csv", _read_profile)


def _strict_json(text):
    def refuse(name):
        raise AssertionError(f"non-finite number {name} in JSON")

    return json.loads(text, parse_constant=refuse)


@settings(FUZZ, max_examples=50)
@given(st.one_of(mutated_documents(SYSTEM_TEXTS), mangled_bytes(SYSTEM_TEXTS)))
def test_command_line_on_mutated_system_files(capsys, data):
    # The command line's contract: exit 2 with one line, or exit 0 with finite JSON; nothing left behind.
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        path = folder / "s.toml"
        (path.write_bytes if isinstance(data, bytes) else path.write_text)(data)
        before = tree(folder)
        rc, out, err = run_cli(capsys, "modes", str(path), "--undamped", "--json")
        assert "Traceback" not in err
        errors = [ln for ln in err.splitlines() if not ln.startswith("activemount: warning: ")]
        if rc == 2:
            assert len(errors) == 1 and errors[0].startswith("activemount: error: "), err
        else:
            assert rc == 0 and not errors, err
            modes = _strict_json(out)["modes"]
            assert all(math.isfinite(m["natural_frequency_hz"]) for m in modes)
        assert tree(folder) == before
