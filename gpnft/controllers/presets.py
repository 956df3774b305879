"""The named controllers shipped with gpnft: (law, estimator) pairs with a one-line description.

``compare_default``: run by ``gpnft compare`` without ``--controllers``. A scenario may add its own
pairs under ``controllers.combinations``; a package or test adds one with ``registry.register``.
"""

from __future__ import annotations

from . import anftsm, eso_ntsm, nfttsm, oracle, pid  # noqa: F401 - the laws and estimators the pairs name
from .registry import ControllerSpec, register

for _name, _law_name, _est, _desc, _default in (
    ("gp-nfttsm", "nfttsm", "gp", "law (25) with the GP's mean and variance (the paper's GP-NFTTSM)", True),
    ("nfttsm", "nfttsm", "none", "law (25) without compensation (the paper's u_wGPR)", True),
    ("eso-ntsm", "ntsm41", "eso", "baseline (41): NTSM with its extended state observer", True),
    ("anftsm", "anftsm", "none", "baseline (42): adaptive NFTSM", True),
    ("pid", "pid", "none", "PID", True),
    ("oracle-nfttsm", "nfttsm", "oracle", "law (25) with d_k-1 of the true state (exact-information bound)", False),
    ("tde-nfttsm", "nfttsm", "tde", "law (25) with the time-delay estimate from measured signals", False),
    ("gp-eso-ntsm", "ntsm41", "gp+eso", "law (41) with the GP's mean and an ESO on its residual", False),
    ("gp-eso-nfttsm", "nfttsm", "gp+eso", "law (25) with the GP's mean and an ESO on its residual", False),
    ("gp-ntsm", "ntsm41", "gp", "law (41) with the GP's mean in place of its ESO", False),
    ("eso-nfttsm", "nfttsm", "eso", "law (25) with the ESO of (41) in place of the GP", False),
):
    register(ControllerSpec(_name, _desc, _law_name, _est, compare_default=_default))
