"""Shared fixtures (helpers live in ``helpers.py``)."""

from __future__ import annotations

import os

import pytest

from activemount.mounts import MOUNT_D, MOUNT_D_FREE


@pytest.fixture(params=[MOUNT_D, MOUNT_D_FREE], ids=["mount_D_fixed", "mount_D_free"])
def mount_d(request):
    """Mount D with the decoupler fixed and free."""
    return request.param


# A notes step of the study that fails is reported as skipped in a user's run; in the tests it raises (the
# study's STRICT_NOTES_ENV), so that a bug behind a note surfaces.  Tests of the skipping unset it.
os.environ.setdefault("ACTIVEMOUNT_STRICT_NOTES", "1")
