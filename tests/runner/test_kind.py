"""runner.kind: one function tells a study, an overlay, a calibration and an experiment apart."""
from pathlib import Path

import pytest

from motorde.runner.kind import KINDS, config_kind
from motorde.runner.overrides import load_with_base, reading_names

CONFIGS = Path(__file__).resolve().parents[2] / "configs"


@pytest.mark.parametrize("raw, kind", [
    ({"study": {}}, "study"),
    ({"reading": {"family": "dc_motor"}}, "overlay"),
    ({"study": {}, "reading": {"family": "dc_motor"}}, "overlay"),  # a top-level reading: an overlay
    ({"reading": "not a mapping"}, "overlay"),                     # its own checks then name the field
    ({"calibration": {}}, "calibration"),
    ({"family": "cvt", "experiment": "x"}, "experiment"),
    ({}, "experiment"),
    (None, "experiment"),
    (["a", "list"], "experiment"),
])
def test_kind_of_a_mapping(raw, kind):
    assert config_kind(raw) == kind and kind in KINDS


def test_kind_of_every_shipped_config():
    kinds = {p.relative_to(CONFIGS).as_posix(): config_kind(load_with_base(p)) for p in CONFIGS.rglob("*.yaml")}
    assert kinds["readings/study.yaml"] == "study"
    assert kinds["cvt_calibration.yaml"] == "calibration"
    assert {kinds[f"readings/{n}.yaml"] for n in reading_names()} == {"overlay"}
    assert all(kinds[f"{n}.yaml"] == "experiment" for n in ("exp1", "exp2", "exp3", "exp4", "benchmarks",
                                                             "cvt_goal_attainment", "cvt_mde"))
    # the overlay listing is what the kind says, not a second test of the keys
    assert set(reading_names()) == {Path(k).stem for k, v in kinds.items() if k.startswith("readings/") and v == "overlay"}
