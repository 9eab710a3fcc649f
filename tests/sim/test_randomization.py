"""Domain randomisation: each factor changes what it should and nothing else, seeds reproduce, the tasks' keys."""

from __future__ import annotations

import numpy as np
import pytest

from robomimic_xfer.robots import load_sim_model
from robomimic_xfer.sim.env import ImitationEnv
from robomimic_xfer.sim.randomization import FACTORS, Randomization, Randomizer, nominal_factors
from robomimic_xfer.sim.task import TaskConfig, load_task, with_overrides
from robomimic_xfer.yaml_config import ConfigError
from tests.sim.test_env import _cut, _reference

TASK = load_task()
ROBUST = load_task("robust")
MODEL_FIELDS = ("geom_friction", "body_mass", "body_ipos", "actuator_gainprm", "actuator_biasprm", "actuator_forcerange")


@pytest.fixture(scope="module")
def solo8():
    return load_sim_model("solo8")


def _fixed(solo8, **values) -> Randomizer:
    return Randomizer(Randomization(), solo8, 1, 0.02, np.random.default_rng(0), {name: [value] for name, value in values.items()})


def _changed(model, nominal) -> set[str]:
    return {name for name in MODEL_FIELDS if not np.array_equal(getattr(model, name), getattr(nominal, name))}


def test_shipped_tasks_randomise_only_in_robust():
    assert TASK.randomization == Randomization() and load_task("paper").randomization == Randomization()
    assert set(ROBUST.randomization.ranges) == set(FACTORS) - {"latency_ms"}  # latency costs tracking for no robustness
    # robust extends faithful: everything else is the default task's
    assert ROBUST.model_copy(update={"randomization": Randomization()}) == TASK


@pytest.mark.parametrize("bad, message", [
    ({"friction": [1.2, 0.5]}, "low 1.2 is above high 0.5"),
    ({"motor_strength": [0.0, 1.0]}, "motor_strength: low must be above 0"),
    ({"latency_ms": [-5, 10]}, "greater than or equal to 0"),
    ({"gravity": [1, 2]}, "gravity"),
])
def test_bad_ranges_are_errors_naming_the_key(bad, message):
    with pytest.raises(ConfigError, match=message):
        with_overrides(TASK, {"randomization": bad}, "task.yaml")


def test_task_extends_another_and_errors_name_the_file(tmp_path):
    child = tmp_path / "child.yaml"
    child.write_text("extends: faithful\nrandomization:\n  friction: [0.8, 0.9]\nppo:\n  envs: 8\n")
    task = load_task(child)
    assert task.randomization.friction == (0.8, 0.9) and task.ppo.envs == 8 and task.ppo.steps_per_env == TASK.ppo.steps_per_env
    loop = tmp_path / "loop.yaml"
    loop.write_text("extends: loop.yaml\n")
    with pytest.raises(ConfigError, match="loop.yaml: extends: more than"):
        load_task(loop)
    bad = tmp_path / "bad.yaml"
    bad.write_text("extends: faithful\nrandomization:\n  friction: [2, 1]\n")
    with pytest.raises(ConfigError, match=r"bad.yaml.*randomization.friction"):
        load_task(bad)


@pytest.mark.parametrize("factor, value, changes", [
    ("friction", 0.5, {"geom_friction"}),
    ("payload_fraction", 0.3, {"body_mass"}),
    ("motor_strength", 0.8, {"actuator_gainprm", "actuator_biasprm", "actuator_forcerange"}),
    ("pd_gains", 1.1, {"actuator_gainprm", "actuator_biasprm"}),
    ("latency_ms", 30.0, set()),
    ("push_mps", 0.5, set()),
])
def test_each_factor_changes_its_model_fields_only(solo8, factor, value, changes):
    randomizer = _fixed(solo8, **{factor: value})
    nominal = solo8.model
    model = nominal if randomizer.models is None else randomizer.models[0]
    assert _changed(model, nominal) == changes
    actuators = solo8.actuator_index
    if factor == "friction":
        assert np.all(model.geom_friction[:, 0] == 0.5) and np.array_equal(model.geom_friction[:, 1:], nominal.geom_friction[:, 1:])
    if factor == "payload_fraction":
        base = 1
        assert model.body_mass[base] == pytest.approx(nominal.body_mass[base] + 0.3 * solo8.morphology.total_mass)
    if factor == "motor_strength":
        assert np.allclose(model.actuator_forcerange[actuators], 0.8 * nominal.actuator_forcerange[actuators])
        assert np.allclose(randomizer.torque_limits(np.ones(8)), 0.8) and randomizer.pd_scale()[0] == pytest.approx(0.8)
    if factor == "pd_gains":
        assert np.allclose(model.actuator_gainprm[actuators, 0], 1.1 * nominal.actuator_gainprm[actuators, 0])
        assert np.allclose(randomizer.torque_limits(np.ones(8)), 1.0) and randomizer.pd_scale()[0] == pytest.approx(1.1)


def test_centre_of_mass_offset_moves_the_base_inertial_frame_only(solo8):
    randomizer = Randomizer(Randomization(com_offset_m=0.02), solo8, 4, 0.02, np.random.default_rng(0))
    randomizer.draw(np.arange(4))
    offsets = np.array([model.body_ipos[1] - solo8.model.body_ipos[1] for model in randomizer.models])
    assert np.allclose(offsets, randomizer.com_offset) and np.all(np.abs(offsets) <= 0.02) and np.abs(offsets).max() > 0.005
    assert all(_changed(model, solo8.model) == {"body_ipos"} for model in randomizer.models)


@pytest.mark.parametrize("latency_ms, older_substeps, whole_steps", [(0, 0, 0), (5, 5, 0), (20, 0, 1), (25, 5, 1), (45, 5, 2)])
def test_latency_delays_targets_by_whole_steps_then_physics_steps(solo8, latency_ms, older_substeps, whole_steps):
    randomizer = _fixed(solo8, latency_ms=latency_ms)
    history = np.arange(randomizer.history_length())[None, :, None].astype(float)  # entry k: the targets of k steps ago
    applied = randomizer.delayed(history, 20)[0, :, 0]
    expected = np.r_[np.full(older_substeps, whole_steps + 1), np.full(20 - older_substeps, whole_steps)]
    assert np.array_equal(applied, expected)


def test_pushes_kick_the_due_copies_by_their_speed(solo8):
    randomizer = Randomizer(Randomization(), solo8, 3, 0.02, np.random.default_rng(0), {"push_mps": [0.0, 0.5, 0.5]})
    assert np.all((randomizer.next_push >= 50) & (randomizer.next_push <= 150))  # 1-3 s of 20 ms steps
    steps = randomizer.next_push.copy()
    steps[2] -= 1  # copy 2 is not due yet
    kicks = randomizer.push(steps)
    assert np.linalg.norm(kicks[1]) == pytest.approx(0.5) and not kicks[0].any() and not kicks[2].any()
    assert randomizer.next_push[1] > steps[1] and randomizer.next_push[2] == steps[2] + 1


def test_observation_noise_is_off_by_default_and_as_configured_when_on(solo8):
    joint_pos, joint_vel, quat = np.zeros((4000, 8)), np.zeros((4000, 8)), np.tile([1.0, 0, 0, 0], (4000, 1))
    quiet = Randomizer(Randomization(), solo8, 1, 0.02, np.random.default_rng(0))
    assert all(a is b for a, b in zip(quiet.observation_noise(joint_pos, joint_vel, quat), (joint_pos, joint_vel, quat)))
    noisy = Randomizer(ROBUST.randomization, solo8, 1, 0.02, np.random.default_rng(0))  # the noise is per row, whatever the copies
    pos, vel, q = noisy.observation_noise(joint_pos, joint_vel, quat)
    assert pos.std() == pytest.approx(0.01, rel=0.05) and vel.std() == pytest.approx(0.2, rel=0.05)
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0) and not np.array_equal(q, quat)


def _rollout(sim, reference, task: TaskConfig, seed: int = 0, steps: int = 15, factors=None):
    env = ImitationEnv(sim, reference, task, 3, seed=seed, factors=factors)
    infos = [env.step(np.zeros((3, env.num_actions)))[3] for _ in range(steps)]
    return env, np.stack([info.state for info in infos])


def test_nominal_factors_step_exactly_as_no_randomisation(trot):
    """Every factor drawn at its nominal value, on per-copy models: the same physics, bit for bit."""
    sim, reference = _reference(trot, "solo8")
    quiet = TASK.model_copy(update={"reference_state_init": False})
    nominal = with_overrides(quiet, {"randomization": {name: [factor.nominal] * 2 for name, factor in FACTORS.items()}})
    env, states = _rollout(sim, reference, nominal)
    assert env.randomizer.models is not None and env.randomizer.latency
    assert np.array_equal(states, _rollout(sim, reference, quiet)[1])


def test_randomised_episodes_reproduce_from_the_seed_and_leave_the_reset_frames(trot):
    sim, reference = _reference(trot, "solo8")
    first, states = _rollout(sim, reference, ROBUST, seed=3)
    again, states_again = _rollout(sim, reference, ROBUST, seed=3)
    other, states_other = _rollout(sim, reference, ROBUST, seed=4)
    assert np.array_equal(states, states_again) and not np.array_equal(states, states_other)
    assert all(np.array_equal(first.randomizer.values[name], again.randomizer.values[name]) for name in FACTORS)
    for name, (low, high) in ROBUST.randomization.ranges.items():
        assert np.all((first.randomizer.values[name] >= low) & (first.randomizer.values[name] <= high))
        assert not np.array_equal(first.randomizer.values[name], other.randomizer.values[name])
    # randomisation draws from a stream of its own: the reset frames are those of the task without it
    assert np.array_equal(ImitationEnv(sim, reference, ROBUST, 3, seed=3).index, ImitationEnv(sim, reference, TASK, 3, seed=3).index)


def test_fixed_factors_hold_across_episodes_and_change_the_physics(trot):
    sim, reference = _reference(trot, "solo8")
    quiet = TASK.model_copy(update={"reference_state_init": False, "terminations": TASK.terminations.off()})
    short = _cut(reference, 12)
    factors = nominal_factors(3) | {"payload_fraction": np.array([0.0, 0.3, 0.0]), "latency_ms": np.array([0.0, 0.0, 30.0])}
    env, states = _rollout(sim, short, quiet, steps=15, factors=factors)  # past the end: the copies restart
    assert np.array_equal(env.randomizer.values["payload_fraction"], factors["payload_fraction"])
    base_z = states[:, :, 1 + 2]
    assert base_z[:10, 1].mean() < base_z[:10, 0].mean()  # the loaded copy sits lower
    assert np.array_equal(states[0, 2], states[0, 0])  # the first step of an episode: the latency copy acts on its own targets
    assert not np.array_equal(states[5, 2], states[5, 0])


def test_the_critic_sees_each_copys_factors_scaled_to_their_ranges(solo8):
    envs = 64
    randomizer = Randomizer(ROBUST.randomization, solo8, envs, 0.02, np.random.default_rng(0))
    randomizer.draw(np.arange(envs))
    features = randomizer.critic_features()
    ranges = ROBUST.randomization.ranges
    assert features.shape == (envs, len(ranges) + 3)  # one column per ranged factor, then the centre of mass offset
    for column, (name, (low, high)) in enumerate(ranges.items()):
        assert np.allclose(low + features[:, column] * (high - low), randomizer.values[name])
    assert features[:, : len(ranges)].min() >= 0 and features[:, : len(ranges)].max() <= 1
    assert np.allclose(features[:, len(ranges):] * ROBUST.randomization.com_offset_m, randomizer.com_offset)
    hidden = ROBUST.randomization.model_copy(update={"critic_sees_factors": False})
    assert Randomizer(hidden, solo8, envs, 0.02, np.random.default_rng(0)).critic_features().shape == (envs, 0)
    assert Randomizer(Randomization(), solo8, envs, 0.02, np.random.default_rng(0)).critic_features().shape == (envs, 0)


def test_only_the_critics_observation_grows_with_the_factors(trot):
    sim, reference = _reference(trot, "solo8")
    actor, privileged = ImitationEnv(sim, reference, TASK, 3, seed=3).observations()
    robust_actor, robust_privileged = ImitationEnv(sim, reference, ROBUST, 3, seed=3).observations()
    assert robust_actor.shape == actor.shape
    extra = robust_privileged.shape[1] - privileged.shape[1]
    assert extra == len(ROBUST.randomization.ranges) + 3


@pytest.mark.parametrize("share", [0.0, 0.5, 1.0])
def test_the_nominal_share_of_episodes_plays_the_nominal_model(solo8, share):
    envs = 400
    config = ROBUST.randomization.model_copy(update={"nominal_share": share})
    randomizer = Randomizer(config, solo8, envs, 0.02, np.random.default_rng(0))
    randomizer.draw(np.arange(envs))
    nominal = np.all([randomizer.values[name] == factor.nominal for name, factor in FACTORS.items()], axis=0)
    nominal &= (randomizer.com_offset == 0).all(axis=1)
    assert nominal.mean() == pytest.approx(share, abs=0.08)
    pushed = randomizer.values["push_mps"] > 0
    assert not (pushed & nominal).any() and (pushed | nominal).all()  # a nominal episode is never pushed


def test_the_curriculum_widens_the_draws_from_nominal_to_the_ranges(solo8):
    envs, steps = 200, 1000
    config = ROBUST.randomization.model_copy(update={"curriculum_steps": steps})
    randomizer = Randomizer(config, solo8, envs, 0.02, np.random.default_rng(0))
    full = Randomizer(ROBUST.randomization, solo8, envs, 0.02, np.random.default_rng(0))
    assert randomizer.spread == 0.0 and full.spread == 1.0
    randomizer.draw(np.arange(envs))  # before any step: every copy nominal
    assert all(np.all(randomizer.values[name] == factor.nominal) for name, factor in FACTORS.items())
    assert not randomizer.com_offset.any()
    for taken, spread in ((250, 0.25), (500, 0.5), (4000, 1.0)):
        randomizer.widen(taken)
        randomizer.rng, full.rng = np.random.default_rng(1), np.random.default_rng(1)  # the same draws, widened or not
        randomizer.draw(np.arange(envs))
        full.draw(np.arange(envs))
        assert randomizer.spread == spread
        for name, (low, high) in config.ranges.items():
            nominal = FACTORS[name].nominal
            assert np.allclose(randomizer.values[name], nominal + spread * (full.values[name] - nominal))
            assert np.all(np.abs(randomizer.values[name] - nominal) <= spread * max(high - nominal, nominal - low) + 1e-12)
        assert np.allclose(randomizer.com_offset, spread * full.com_offset)
    fixed = _fixed(solo8, friction=0.5)
    fixed.widen(0)  # an evaluation sweep's factors are what it set, whatever the task's curriculum
    assert fixed.spread == 1.0 and fixed.values["friction"][0] == 0.5


def test_training_widens_the_curriculum_by_policy_steps_across_a_resume(solo8_motion, tmp_path):
    import json

    from robomimic_xfer.train.runner import TrainRequest, train

    store, motion_id = solo8_motion
    keys = {"randomization.curriculum_steps": 128, "ppo.envs": 4, "ppo.steps_per_env": 8, "ppo.mini_batches": 1, "ppo.save_interval": 1}
    run = tmp_path / "run"
    train(TrainRequest("solo8", [motion_id], with_overrides(ROBUST, keys | {"ppo.iterations": 3}, "test"), run, record=False), store)
    train(TrainRequest("solo8", [motion_id], with_overrides(ROBUST, keys | {"ppo.iterations": 2}, "test"), run, resume=run, record=False), store)
    spreads = [json.loads(line)["randomization/spread"] for line in (run / "metrics.jsonl").read_text().splitlines()]
    assert spreads == [0.0, 0.25, 0.5, 0.75, 1.0]  # 32 policy steps an iteration, as each began; a resume goes on
