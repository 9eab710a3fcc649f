"""The evaluation protocol's schema: every scale and perturbation within its documented range (docs/metrics.md)."""

from __future__ import annotations

import pytest
import yaml
from typer.testing import CliRunner

from robomimic_xfer.cli import app
from robomimic_xfer.evaluate.protocol import PROTOCOLS_DIR, SWEEP_RANGES, load_protocol
from robomimic_xfer.sim.randomization import FACTORS
from robomimic_xfer.yaml_config import ConfigError


def test_every_factor_has_a_sweep_range_and_the_shipped_protocols_keep_to_them():
    assert set(SWEEP_RANGES) == set(FACTORS)
    assert load_protocol("robustness").sweep and load_protocol("default").gain_scales == [1.0, 0.9, 1.1]


@pytest.mark.parametrize(("change", "message"), [
    ({"gain_scales": [1.0, -1.0]}, r"gain_scales.1: Input should be greater than 0"),
    ({"gain_scales": [0.0]}, r"gain_scales.0: Input should be greater than 0"),
    ({"gain_scales": [50.0]}, r"gain_scales.0: Input should be less than or equal to 10"),
    ({"seeds": [-1]}, r"seeds.0: Input should be greater than or equal to 0"),
    ({"seeds": [3, 3]}, r"seeds: .*seed 3 given twice"),
    ({"joint_noise_rad": -0.01}, r"joint_noise_rad: Input should be greater than or equal to 0"),
    ({"joint_noise_rad": 2.0}, r"joint_noise_rad: Input should be less than or equal to 0.5"),
    ({"fall_tilt_rad": 4.0}, r"fall_tilt_rad: Input should be less than or equal to 3.14"),
    ({"fall_height_fraction": 1.5}, r"fall_height_fraction: Input should be less than 1"),
    ({"threads": 100000}, r"threads: Input should be less than or equal to 256"),
    ({"sweep": {"friction": [-0.5]}}, r"sweep: .*friction: -0.5 is outside \[0, 3\]"),
    ({"sweep": {"payload_fraction": [5.0]}}, r"sweep: .*payload_fraction: 5 is outside \[0, 1\]"),
    ({"sweep": {"motor_strength": [0.0]}}, r"sweep: .*motor_strength: 0 is outside \(0, 2\]"),
    ({"sweep": {"pd_gains": [-1.0]}}, r"sweep: .*pd_gains: -1 is outside \(0, 10\]"),
    ({"sweep": {"latency_ms": [1e9]}}, r"sweep: .*latency_ms: 1e\+09 is outside \[0, 500\]"),
    ({"sweep": {"push_mps": [-1.0]}}, r"sweep: .*push_mps: -1 is outside \[0, 5\]"),
])
def test_a_protocol_value_out_of_range_is_an_error_naming_the_file_and_key(tmp_path, change, message):
    content = yaml.safe_load((PROTOCOLS_DIR / "default.yaml").read_text()) | change
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(content))
    with pytest.raises(ConfigError, match=rf"bad.yaml: {message}"):
        load_protocol(path)


def test_xfer_eval_refuses_negated_gains_before_any_work(tmp_path):
    content = yaml.safe_load((PROTOCOLS_DIR / "default.yaml").read_text()) | {"gain_scales": [-1.0]}
    (tmp_path / "negated.yaml").write_text(yaml.safe_dump(content))
    outcome = CliRunner().invoke(app, ["eval", "--baseline", "open-loop", "--robot", "solo8", "--motion", "m",
                                       "--protocol", str(tmp_path / "negated.yaml"), "--store", str(tmp_path / "no-store")])
    assert outcome.exit_code == 1 and "negated.yaml: gain_scales.0: Input should be greater than 0" in str(outcome.exception)
