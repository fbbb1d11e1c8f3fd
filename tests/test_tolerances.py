"""Every numerical tolerance of the suite states its reason.

A tolerance is a float literal in e-notation on a line that compares (``< 1e-9``, ``rel=5e-4``), or any
number given to a keyword named like a tolerance (``rtol``, ``atol``, ``rel``, ``abs``, ``tol``, ...).  Its
reason is a comment on its line or on one of the four lines above it (a comment block over the statement,
or the comment of a named constant): the method's accuracy, never the last value measured on one machine.
"""

from __future__ import annotations

import io
import re
import tokenize
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
TOL_KEYWORDS = {"rtol", "atol", "rel", "abs", "tol", "rtol_db", "atol_db", "tol_db"}
#: Lines above a tolerance where its comment may stand.
WINDOW = 4
#: A literal in e-notation counts as a tolerance on a line that compares.
COMPARES = re.compile(r"assert|approx|allclose|isclose|[<>]|rel_err|_close")
E_NOTATION = re.compile(r"\d+(\.\d*)?e-\d+")


def unexplained(source):
    """``(line, text)`` of every tolerance in ``source`` without a comment near it."""
    toks = list(tokenize.generate_tokens(io.StringIO(source).readline))
    comment_lines = {t.start[0] for t in toks if t.type == tokenize.COMMENT}
    found = []
    for i, t in enumerate(toks):
        if t.type != tokenize.NUMBER:
            continue
        prev = [x for x in toks[max(0, i - 3):i] if x.type not in (tokenize.NL, tokenize.NEWLINE)]
        keyword = len(prev) >= 2 and prev[-1].string == "=" and prev[-2].string in TOL_KEYWORDS
        literal = bool(E_NOTATION.fullmatch(t.string.lower().replace("_", "")))
        if prev and prev[-1].string == "==" and not keyword:
            continue  # an exact equality of a parameter value, not a tolerance
        if not (keyword or (literal and COMPARES.search(t.line))):
            continue
        line = t.start[0]
        if not any(n in comment_lines for n in range(line - WINDOW, line + 1)):
            found.append((line, t.line.strip()))
    return found


def test_the_scanner_finds_what_it_should():
    # The rule itself: flagged without a reason, accepted with one, exact equalities and parameters ignored.
    bare = "def f(x):\n    assert abs(x - 1) < 1e-9\n    assert x == pytest.approx(1, rel=0.01)\n"
    assert [ln for ln, _ in unexplained(bare)] == [2, 3]
    explained = "def f(x):\n    # two evaluations of one model: round-off\n    assert abs(x - 1) < 1e-9\n"
    assert unexplained(explained) == []
    assert unexplained("def f(m):\n    assert m.C == 1e-11\n    g(mass=1e-3)\n") == []


@pytest.mark.parametrize("path", sorted(TESTS.glob("*.py")), ids=lambda p: p.name)
def test_every_tolerance_states_its_reason(path):
    found = unexplained(path.read_text())
    assert not found, f"{path.name}: tolerances without a reason:\n" + "\n".join(f"  {ln}: {s}" for ln, s in found)
