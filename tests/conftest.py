from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def arm_path() -> Path:
    return ROOT / "configs" / "arm.yaml"


@pytest.fixture
def rdv_path() -> Path:
    return ROOT / "configs" / "rendezvous.yaml"


@pytest.fixture
def arm(arm_path):
    from gpnft.config import load_scenario

    return load_scenario(arm_path)


@pytest.fixture
def rdv(rdv_path):
    from gpnft.config import load_scenario

    return load_scenario(rdv_path)
