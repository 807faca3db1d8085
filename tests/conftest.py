"""Shared test settings: Warp on the CPU, quiet, so the suite runs on CI's GPU-less machines; every test starts
from the same random state, so a test's draws do not depend on which tests ran before it."""

import random

import numpy as np
import pytest
import torch
import warp as wp

wp.config.log_level = wp.LOG_WARNING


@pytest.fixture(autouse=True)
def _seeded_random_state() -> None:
    """torch, numpy and Python draws seeded per test (a draw outside a test's assumptions once failed only when
    other tests had run first)."""
    torch.manual_seed(0)
    np.random.seed(0)
    random.seed(0)


@pytest.fixture
def foreach_copy_calls(monkeypatch) -> list[int]:
    """The list length of every ``torch._foreach_copy_`` call the test makes (``copy_all`` groups copies so)."""
    calls: list[int] = []
    original = torch._foreach_copy_
    monkeypatch.setattr(torch, "_foreach_copy_", lambda dst, src: calls.append(len(dst)) or original(dst, src))
    return calls
