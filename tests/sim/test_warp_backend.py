"""The MuJoCo Warp backend against the C engine, on Warp's CPU device: same states and actions, same physics,
contacts and reward terms within stated tolerances; and its errors.

Tolerances (MuJoCo Warp computes in float32, the C engine in float64):
- one policy step (20 physics steps) from the same states: joint angles and foot positions within 1e-5, contacts equal;
- the environment stepped freely for several policy steps: joint angles within 0.01 rad, every reward term within
  0.01, foot contacts and non-foot contacts equal.
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

pytest.importorskip("mujoco_warp")

from robomimic_xfer.errors import XferError  # noqa: E402
from robomimic_xfer.robots import load_sim_model  # noqa: E402
from robomimic_xfer.sim.backends import BACKENDS, Simulation, check_backend, make_batch  # noqa: E402
from robomimic_xfer.sim.batch import BatchSim  # noqa: E402
from robomimic_xfer.sim.env import ImitationEnv  # noqa: E402
from robomimic_xfer.sim.reference import load_reference  # noqa: E402
from robomimic_xfer.sim.task import load_task  # noqa: E402
from tests.conftest import solo8_motion  # noqa: F401,E402

COPIES = 3
STEP_TOLERANCE = 1e-5
JOINT_TOLERANCE_RAD = 0.01
REWARD_TOLERANCE = 0.01


@pytest.fixture(scope="module")
def solo8_reference(solo8_motion):  # noqa: F811
    store, motion_id = solo8_motion
    return load_sim_model("solo8"), load_reference(store, "solo8", motion_id)


def _task(backend: str):
    """The default task without terminations (a copy ending in one backend and not the other would restart it)."""
    task = load_task()
    return task.model_copy(update={"terminations": task.terminations.off(), "backend": backend,
                                   "device": "cpu" if backend == "warp" else None})


def test_one_policy_step_from_the_same_states_matches_the_c_engine(solo8_reference):
    sim, reference = solo8_reference
    cpu, warp = BatchSim(sim, 1), make_batch(sim, COPIES, 1, "warp", "cpu")
    rng = np.random.default_rng(0)
    states = np.stack([cpu.settled_state(reference.joint_pos[0], 0.5)] * COPIES)
    for frame in range(3):
        targets = reference.joint_pos[frame] + rng.normal(0, 0.1, (COPIES, 20, sim.morphology.dof))  # a target per physics step
        ctrl = np.stack([[sim.pd_ctrl(target) for target in copy] for copy in targets])
        expected, got = cpu.step(states, ctrl, 20), warp.step(states, ctrl, 20)
        np.testing.assert_allclose(got[..., cpu.qpos], expected[..., cpu.qpos], atol=STEP_TOLERANCE)
        (feet, nonfoot, feet_pos), (warp_feet, warp_nonfoot, warp_feet_pos) = cpu.ground_contacts(expected[:, -1]), warp.ground_contacts(expected[:, -1])
        np.testing.assert_array_equal(warp_feet, feet)
        np.testing.assert_array_equal(warp_nonfoot, nonfoot)
        np.testing.assert_allclose(warp_feet_pos, feet_pos, atol=STEP_TOLERANCE)
        states = expected[:, -1]
    assert feet.any(), "the copies stand: their feet touch the floor"
    cpu.close()
    warp.close()


def _run(sim, reference, backend: str, actions: np.ndarray, factors: dict | None = None) -> list:
    """Each step's ``StepInfo`` and joint angles."""
    env = ImitationEnv(sim, reference, _task(backend), COPIES, seed=4, factors=factors)
    infos = []
    for step_actions in actions:
        info = env.step(step_actions)[3]
        infos.append((info, info.state[:, env.batch.qpos][:, sim.qpos_index]))
    env.batch.close()
    return infos


def _disagreement(cpu_infos: list, warp_infos: list) -> list[str]:
    """What differs beyond the stated tolerances, step by step (empty: the backends agree)."""
    problems = []
    for step, ((cpu, cpu_joints), (warp, warp_joints)) in enumerate(zip(cpu_infos, warp_infos)):
        joints = np.abs(cpu_joints - warp_joints).max()
        if joints > JOINT_TOLERANCE_RAD:
            problems.append(f"step {step}: joint angles differ by {joints:.3g} rad")
        problems += [f"step {step}: {name} differs by {np.abs(cpu.terms[name] - warp.terms[name]).max():.3g}"
                     for name in cpu.terms if np.abs(cpu.terms[name] - warp.terms[name]).max() > REWARD_TOLERANCE]
        if not (np.array_equal(cpu.contacts, warp.contacts) and np.array_equal(cpu.nonfoot, warp.nonfoot)):
            problems.append(f"step {step}: contacts differ")
    return problems


def test_warp_environment_matches_the_cpu_environment(solo8_reference):
    sim, reference = solo8_reference
    _assert_backends_agree(sim, reference)


def test_warp_environment_matches_the_cpu_environment_on_anymal(solo8_motion):  # noqa: F811
    """ANYmal (B): 12 joints, cylinders and meshes (its base and thighs overlap in the standing pose: excluded)."""
    from robomimic_xfer.retarget.pipeline import retarget_many

    store, motion_id = solo8_motion
    (motion,) = retarget_many(store, "anymal", "ik", [store.row(motion_id)["parent_id"]])
    _assert_backends_agree(load_sim_model("anymal"), load_reference(store, "anymal", motion.motion_id))


def _assert_backends_agree(sim, reference) -> None:
    actions = np.random.default_rng(1).normal(0, 0.3, (6, COPIES, sim.morphology.dof))
    cpu = _run(sim, reference, "mujoco", actions)
    assert _disagreement(cpu, _run(sim, reference, "warp", actions)) == []
    assert any(info.contacts.any() for info, _ in cpu) and len({info.terms["joints"].round(3).tobytes() for info, _ in cpu}) > 1
    # the comparison is sharp enough to see a correction of 0.05 rad on one step
    nudged = actions.copy()
    nudged[2] += np.arctanh(0.1)
    assert _disagreement(cpu, _run(sim, reference, "warp", nudged))


def test_per_copy_models_match_the_c_engines(solo8_reference):
    """Domain randomisation's model factors, one world per copy: slippery and loaded, weak, stiff and late."""
    sim, reference = solo8_reference
    factors = {"friction": [0.4, 1.0, 1.0], "payload_fraction": [0.3, 0.0, 0.0], "motor_strength": [1.0, 0.8, 1.0],
               "pd_gains": [1.0, 1.0, 1.2], "latency_ms": [0.0, 0.0, 30.0]}
    actions = np.random.default_rng(2).normal(0, 0.3, (5, COPIES, sim.morphology.dof))
    cpu = _run(sim, reference, "mujoco", actions, factors)
    assert _disagreement(cpu, _run(sim, reference, "warp", actions, factors)) == []
    assert _disagreement(cpu, _run(sim, reference, "mujoco", actions)), "the factors change the physics"


def test_backend_errors_name_what_is_missing(monkeypatch):
    with pytest.raises(XferError, match="unknown backend 'jax'.*mujoco, warp"):
        check_backend("jax")
    with pytest.raises(XferError, match="runs on the CPU"):
        check_backend("mujoco", "cuda:0")
    with pytest.raises(XferError, match="not a Warp device"):
        check_backend("warp", "cuda:7")
    assert check_backend("warp", "cpu") == "cpu" and check_backend("mujoco") is None
    import warp as wp

    if wp.get_cuda_device_count() == 0:
        with pytest.raises(XferError, match="no CUDA device.*--device cpu"):
            check_backend("warp")
    monkeypatch.setitem(sys.modules, "mujoco_warp", None)  # as if the extra were not installed
    with pytest.raises(XferError, match=r"needs mujoco_warp.*pip install 'robomimic-xfer\[gpu\]'"):
        check_backend("warp", "cpu")


def test_a_simulation_applies_to_a_task_and_tasks_validate_backends():
    task = Simulation("warp", "cpu").applied_to(load_task())
    assert (task.backend, task.device) == ("warp", "cpu")
    assert set(BACKENDS) == {"mujoco", "warp"}
    with pytest.raises(ValueError, match="backend"):
        load_task().model_validate(load_task().model_dump() | {"backend": "jax"})


def test_training_runs_on_the_warp_backend(solo8_motion, tmp_path):  # noqa: F811
    from robomimic_xfer.run_dir import RunDir
    from robomimic_xfer.train.runner import TrainRequest, train
    from tests.conftest import tiny_task

    store, motion_id = solo8_motion
    task = Simulation("warp", "cpu").applied_to(tiny_task())
    task = task.model_copy(update={"ppo": task.ppo.model_copy(update={"iterations": 1, "envs": 2, "steps_per_env": 4})})
    policy = train(TrainRequest("solo8", [motion_id], task, tmp_path / "run", record=False), store)
    config = RunDir(tmp_path / "run").read_config()
    assert policy.is_file() and (config["task"]["backend"], config["task"]["device"]) == ("warp", "cpu")
    assert RunDir(tmp_path / "run").metrics()[0]["env_steps"] == 8
