"""Every notebook opens by saying what it studies and which published source it follows, and executes
from a clean kernel within a time limit."""

from __future__ import annotations

import json
import re

import pytest

from helpers import REPO

NOTEBOOKS = sorted((REPO / "notebooks").glob("*.ipynb"))
#: The keyed bibliography the notebooks cite (``<a id="Key"></a>`` before each entry).
REFERENCES = REPO / "docs" / "references.md"
#: Per-notebook wall-time limit (s); the whole notebook, not one cell.
NOTEBOOK_TIMEOUT_S = 900


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_has_no_stored_outputs(path):
    nb = json.loads(path.read_text())
    stored = [i for i, c in enumerate(nb["cells"])
              if c["cell_type"] == "code" and (c.get("outputs") or c.get("execution_count"))]
    assert not stored, f"{path.name}: cells {stored} carry stored outputs; strip them"


def reference_keys():
    """Keys of docs/references.md, read from its anchors."""
    keys = re.findall(r'<a id="([^"]+)"></a>', REFERENCES.read_text())
    assert len(keys) > 10 and "Review" in keys, f"{REFERENCES}: anchors not found"
    return keys


def cited_references(text, keys):
    """Keys of ``keys`` that ``text`` cites, as ``[Key]`` or by author and year ("He and Singh (2005)")."""
    cited = {k for k in keys if f"[{k}]" in text}
    for k in keys:
        # keys are first author + year (He2005, Singh1992); "Name", "Name and Other", "Name et al." + year
        m = re.fullmatch(r"([A-Z][A-Za-z]+)(\d{4})", k)
        if m and re.search(rf"\b{m[1]}(?: et al\.| and [A-Z][A-Za-z]+)?,? \(?{m[2]}\b", text):
            cited.add(k)
    return cited


def test_citation_check_can_fail():
    keys = reference_keys()
    assert cited_references("[Review] Fig. 2; He and Singh (2005); Singh et al. 1992", keys) == \
        {"Review", "He2005", "Singh1992"}
    # unknown keys, a wrong year, and the documents that are not in the repository cite nothing
    assert not cited_references("[Nobody2001]; He and Singh (2006); [seed] Fig. 2; [theory]", keys)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_opens_with_what_it_studies_and_its_source(path):
    # checked without a kernel, so a missing reference fails fast
    cells = json.loads(path.read_text())["cells"]
    assert cells and cells[0]["cell_type"] == "markdown", f"{path.name}: the first cell must be markdown"
    src = "".join(cells[0]["source"])
    title, _, prose = src.partition("\n")
    assert title.startswith("# ") and len(prose.split()) >= 25, \
        f"{path.name}: the first cell must open with a '# title' and say in prose what the notebook studies"
    assert cited_references(src, reference_keys()), \
        f"{path.name}: the first cell must cite a source of docs/references.md ([Key] or author and year)"


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
@pytest.mark.timeout(NOTEBOOK_TIMEOUT_S)
def test_notebook_executes(path, tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=NOTEBOOK_TIMEOUT_S, kernel_name="python3",
                                     resources={"metadata": {"path": str(path.parent)}})
    client.execute()
