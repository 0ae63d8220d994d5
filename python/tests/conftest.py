"""Shared fixtures: the repository (IMAPSIM_SOURCE_DIR, set by CTest) and its scenario YAMLs."""
import os
from pathlib import Path

import pytest

REPO = Path(os.environ.get("IMAPSIM_SOURCE_DIR", Path(__file__).resolve().parents[2]))

# Real data: $IMAPSIM_DATA, else the shared folder beside the repository (as the C++ tests).
# Missing data fails the run, it never skips tests.
DATA = Path(os.environ.get("IMAPSIM_DATA") or REPO / ".." / "shared" / "data").resolve()
if not (DATA / "womd" / "val").is_dir():
    raise RuntimeError(f"real WOMD data not found at {DATA}/womd/val: set IMAPSIM_DATA (see ../shared/data/README)")
os.environ["IMAPSIM_DATA"] = str(DATA)  # the planning scenarios name their scenes $IMAPSIM_DATA/...
SCENARIOS = sorted(str(p) for p in
                   list((REPO / "scenarios").glob("*.yaml")) + list((REPO / "scenarios" / "planning").glob("*.yaml")))
DEFAULT = str(REPO / "scenarios" / "default.yaml")
EMBEDDED_SCENE = str(REPO / "scenarios" / "womd" / "tfrecord-00132-of-00150_246.json.gz")


@pytest.fixture(autouse=True)
def _elsewhere(tmp_path, monkeypatch):
    # Every test runs outside the repository: scenario files resolve their scenes and model
    # files against their own folder, not the working directory.
    monkeypatch.chdir(tmp_path)


def random_actions(env, rng):
    return {a: rng.uniform(env.action_space(a).low, env.action_space(a).high).astype("float32") for a in env.agents}
