"""Shared fixtures: the repository (IMAPSIM_SOURCE_DIR, set by CTest) and its scenario YAMLs."""
import os
from pathlib import Path

import pytest

REPO = Path(os.environ.get("IMAPSIM_SOURCE_DIR", Path(__file__).resolve().parents[2]))
SCENARIOS = sorted(str(p.relative_to(REPO)) for p in
                   list((REPO / "scenarios").glob("*.yaml")) + list((REPO / "scenarios" / "planning").glob("*.yaml")))
DEFAULT = "scenarios/default.yaml"
EMBEDDED_SCENE = "scenarios/womd/tfrecord-00132-of-00150_246.json.gz"


@pytest.fixture(autouse=True)
def _repository_root(monkeypatch):
    # The shipped YAMLs name their models relative to the repository root (as the CLI does).
    monkeypatch.chdir(REPO)


def random_actions(env, rng):
    return {a: rng.uniform(env.action_space(a).low, env.action_space(a).high).astype("float32") for a in env.agents}
