"""Replay fidelity: how closely each way of replaying the Go1 record moves like the recorded Go1, per motion.

The variants of docs/retarget.md ("Processing"), each on every motion of the bundled sample: a grid of PD gain
scales by velocity-target scales (PD velocity targets = scale x the recorded joint velocities), and iterative
learning control (ILC) at the robot's own gains and half the velocities, which corrects the PD targets over repeated replays until the simulated joints
follow the recorded angles (targets += gain x the next frame's joint error, per iteration). Reported per variant and
motion: joint error against the record (RMS, one frame ahead, as the PD targets lead), forward velocity (mean,
correlation with the onboard estimate) and pitch rate (correlation with the recorded gyro), falls, non-foot contact.
Deterministic: one run gives the table.

Usage: ``python benchmarks/replay_fidelity.py [--gains 1 2] [--velocity-scales 0 0.5 1] [--ilc-iterations 3] [--ilc-gain 0.5]``
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

from robomimic_xfer.canonical import field_columns
from robomimic_xfer.loaders.ingest import ingest
from robomimic_xfer.retarget.playback import Playback, play_open_loop
from robomimic_xfer.retarget.process import HOLD_S, VELOCITY_TARGET_SCALE
from robomimic_xfer.retarget.quality import replay_agreement
from robomimic_xfer.robots.mjcf import load_sim_model
from robomimic_xfer.store import MotionStore


def joint_error(playback: Playback, joint_pos: np.ndarray) -> np.ndarray:
    """(frames, dof): the recorded angles of the next frame minus the simulated ones at the end of this frame."""
    error = np.zeros_like(joint_pos)
    error[:-1] = joint_pos[1:] - playback.joint_pos[:-1]
    return error


def ilc_playback(sim, joint_pos, joint_vel, fps, iterations: int, gain: float) -> Playback:
    """The replay after ``iterations`` rounds of iterative learning control on the PD angle targets."""
    correction = np.zeros_like(joint_pos)
    playback = play_open_loop(sim, joint_pos, joint_vel, fps, HOLD_S)
    for _ in range(iterations):
        correction += gain * joint_error(playback, joint_pos)
        playback = play_open_loop(sim, joint_pos + correction, joint_vel, fps, HOLD_S)
    return playback


def variants(gains: list[float], velocity_scales: list[float], iterations: int, ilc_gain: float) -> dict:
    """name -> (gain scale, velocity target scale, ILC iterations): every gain with every velocity scale, and ILC at
    the robot's own gains with half the velocities."""
    grid = {f"gains x {g:g}, velocity targets x {v:g}": (g, v, 0) for g in gains for v in velocity_scales}
    ilc = f"gains x 1, velocity targets x {VELOCITY_TARGET_SCALE:g}, ILC {iterations} iterations (gain {ilc_gain:g})"
    return grid | ({ilc: (1.0, VELOCITY_TARGET_SCALE, iterations)} if iterations else {})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gains", type=float, nargs="+", default=[1.0, 2.0], help="PD gain scales (kp and kd)")
    parser.add_argument("--velocity-scales", type=float, nargs="+", default=[0.0, VELOCITY_TARGET_SCALE, 1.0],
                        help="PD velocity targets as this times the recorded joint velocities")
    parser.add_argument("--ilc-iterations", type=int, default=3, help="0: no ILC row")
    parser.add_argument("--ilc-gain", type=float, default=0.5)
    args = parser.parse_args()
    store = MotionStore(Path(tempfile.mkdtemp()) / "store")
    ingest(None, store)
    motions = [store.load(motion_id) for motion_id in store.catalog(stage="raw")["motion_id"]]
    go1 = load_sim_model("go1")
    joints = go1.morphology.canonical_joints
    print("| replay | motion | joint error (rad) | fwd sim / rec (m/s) | fwd corr. | pitch-rate corr. (gyro) | fell | non-foot (%) |")
    print("|---|---|---|---|---|---|---|---|")
    for name, (gains, velocity_scale, iterations) in variants(args.gains, args.velocity_scales, args.ilc_iterations, args.ilc_gain).items():
        sim = go1.with_gain_scale(gains)
        for motion in motions:
            joint_pos = motion.frames[field_columns("joint_pos", joints)].to_numpy()
            joint_vel = motion.frames[field_columns("joint_vel", joints)].to_numpy()
            playback = ilc_playback(sim, joint_pos, velocity_scale * joint_vel, motion.fps, iterations, args.ilc_gain)
            start = int(motion.fps)  # the first second, mostly the robot settling, is left out
            error = float(np.sqrt((joint_error(playback, joint_pos)[start:-1] ** 2).mean()))
            agreement = replay_agreement(motion.frames, playback, motion.fps)
            print(f"| {name} | {motion.label} | {error:.3f} | {agreement['simulated_forward_mps']:+.3f} / "
                  f"{agreement['recorded_forward_mps']:+.3f} | {agreement['forward_correlation']:.2f} | "
                  f"{agreement['pitch_rate_correlation']:.2f} | {'yes' if playback.fell else 'no'} | {100 * playback.nonfoot.mean():.1f} |",
                  flush=True)


if __name__ == "__main__":
    main()
