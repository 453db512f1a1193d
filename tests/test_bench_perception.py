"""Tests of the perception benchmark (cograsp.benchmarks.perception)."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from cograsp.benchmarks.perception import _open3d_peer


def test_open3d_peer_without_open3d_says_how_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    """Without open3d the peer reports itself unavailable, with the install command."""
    monkeypatch.setitem(sys.modules, "open3d", None)  # `import open3d` raises ImportError
    out = _open3d_peer(np.zeros((10, 3)), np.eye(4), lambda p: np.ones(len(p), bool), {}, 1)
    assert out == {"available": False, "install": "pip install open3d"}
