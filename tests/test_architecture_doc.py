"""The worked examples of docs/architecture.md run as written, against the package's current API."""

import re

import pytest

from helpers import REPO

DOC = (REPO / "docs" / "architecture.md").read_text()
BLOCKS = re.findall(r"^```python\n(.*?)^```", DOC, re.S | re.M)


def test_the_guide_has_its_four_worked_examples():
    assert len(BLOCKS) == 4


@pytest.mark.parametrize("k", range(len(BLOCKS)), ids=["mount-model", "controller-objective", "report-section",
                                                       "file-format"][: len(BLOCKS)])
def test_worked_example_runs(k, monkeypatch, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    monkeypatch.chdir(REPO)  # the examples name the repository's files by relative path
    exec(compile(BLOCKS[k], f"docs/architecture.md python block {k + 1}", "exec"), {"__name__": "__doc_example__",
                                                                                   "TMP": tmp_path})
