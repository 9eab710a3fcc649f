"""Morphology variants (``robots/variants.py``, task key ``morphology_randomization``): a variant's legs, masses and
gains are scaled in its files, its morphology, descriptor and MuJoCo model follow from them, variants are written
once and drawn reproducibly, and what cannot be varied is refused."""

from __future__ import annotations

import numpy as np
import pytest

from robomimic_xfer.errors import XferError
from robomimic_xfer.robots import load_morphology, load_sim_model
from robomimic_xfer.robots.descriptor import FEATURES, morphology_descriptor
from robomimic_xfer.robots.variants import written_variant
from robomimic_xfer.sim.morphology_randomization import MorphologyRandomization, robot_variants
from robomimic_xfer.sim.task import load_task, with_overrides
from robomimic_xfer.yaml_config import ConfigError
from tests.robots.test_mjcf_robots import write_quad

FACTORS = {"segment_length": 1.2, "mass": 0.8, "pd_gains": 1.5}


def _features(descriptor: np.ndarray) -> dict[str, np.ndarray]:
    out, start = {}, 0
    for name, size, _ in FEATURES:
        out[name], start = descriptor[start : start + size], start + size
    return out


@pytest.mark.parametrize("robot", ["go1", "solo8"])
def test_a_variant_scales_legs_masses_and_gains_and_everything_derived_follows(robot):
    base = load_morphology(robot)
    variant = written_variant(robot, f"{robot}_scaled", FACTORS)
    scaled = load_morphology(variant.robot_yaml)
    assert scaled.robot == f"{robot}_scaled" and scaled.canonical_joints == base.canonical_joints
    for leg, info in scaled.legs.items():
        assert info.thigh == pytest.approx(1.2 * base.legs[leg].thigh, rel=1e-6)
        assert info.shank == pytest.approx(1.2 * base.legs[leg].shank, rel=1e-6)
        assert info.hip_offset == pytest.approx(base.legs[leg].hip_offset) and info.hip_position == pytest.approx(base.legs[leg].hip_position)
    assert scaled.total_mass == pytest.approx(0.8 * base.total_mass, rel=1e-6)
    assert scaled.spec.config.pd.kp == pytest.approx(1.5 * base.spec.config.pd.kp)
    assert scaled.standing_base_height > 1.1 * base.standing_base_height  # longer legs stand the base higher
    before, after = _features(morphology_descriptor(base)), _features(morphology_descriptor(scaled))
    changed = {name for name in before if not np.allclose(before[name], after[name])}
    assert changed == {"segments", "mass", "pd_gains", "standing_height"}
    sim, own = load_sim_model(variant.robot_yaml), load_sim_model(robot)  # the MuJoCo model, built the way every robot's is
    assert sim.model.body_mass.sum() == pytest.approx(0.8 * own.model.body_mass.sum(), rel=1e-5)


def test_variants_are_drawn_reproducibly_and_written_once():
    config = MorphologyRandomization(variants=3, segment_length=(0.9, 1.1), pd_gains=(0.8, 1.2))
    first, again = robot_variants("solo8", config, seed=4), robot_variants("solo8", config, seed=4)
    assert [v.robot_yaml for v in first] == [v.robot_yaml for v in again] and [v.name for v in first] == ["solo8_v0", "solo8_v1", "solo8_v2"]
    assert len({v.robot_yaml.parent for v in first}) == 3 and all(set(v.factors) == {"segment_length", "pd_gains"} for v in first)
    assert all(0.9 <= v.factors["segment_length"] <= 1.1 for v in first)
    stamp = first[0].robot_yaml.stat().st_mtime_ns
    robot_variants("solo8", config, seed=4)
    assert first[0].robot_yaml.stat().st_mtime_ns == stamp  # found in the cache, not written again
    assert [v.factors for v in robot_variants("solo8", config, seed=5)] != [v.factors for v in first]


def test_what_cannot_be_varied_is_refused(tmp_path):
    with pytest.raises(XferError, match=r"robot tinyquad .*quad.yaml\): morphology variants are made from a URDF, and this robot has an MJCF"):
        written_variant(write_quad(tmp_path), "tinyquad_v0", FACTORS)
    with pytest.raises(ValueError, match=r"variants 2: give a range for at least one of segment_length, mass, pd_gains"):
        MorphologyRandomization(variants=2)
    with pytest.raises(ValueError, match=r"segment_length: low must be above 0"):
        MorphologyRandomization(variants=2, segment_length=(0.0, 1.0))
    with pytest.raises(ConfigError, match=r"morphology_randomization.variants 2: one policy over a robot and its variants needs "
                                          r"observation.layout canonical, not 'robot'"):
        with_overrides(load_task(), {"morphology_randomization.variants": 2, "morphology_randomization.mass": [0.9, 1.1]}, "test")
