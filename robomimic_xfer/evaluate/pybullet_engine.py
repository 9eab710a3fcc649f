"""Sim-to-sim evaluation: ``record_rollouts`` played in PyBullet instead of MuJoCo (``xfer eval --engine pybullet``).

The policies train in MuJoCo; playing the same reference (and the same policy) in a second physics engine shows how
much of a result is the simulator's. Everything but the physics is kept as MuJoCo's evaluation has it:

- the robot: the URDF MuJoCo reads (``sim.morphology.urdf_for``: a robot described by an MJCF is refused),
  patched the same way (collision geometry only, ``package://`` meshes resolved to absolute paths, inertias that are
  not positive definite made so, every link kept as a link) and written to a temporary file; inertias from the file
  (``URDF_USE_INERTIA_FROM_FILE``), the joint limits of the robot YAML (``morphology.joints``), a floor plane at
  z = 0, gravity -9.81, the MuJoCo model's timestep (1 kHz). Self-collision is on exactly where MuJoCo's is: the
  link pairs MuJoCo's contact filter drops (the same weld body, a parent and its child, contype/conaffinity,
  explicit excludes) are dropped in PyBullet too;
- friction and damping as MuJoCo's: each link's sliding friction set so that PyBullet's product of the two bodies'
  coefficients equals MuJoCo's maximum of the two geoms' (1.0 for Solo8, not the URDF's Bullet-specific
  ``<contact>`` values); no torsional or rolling friction (MuJoCo's condim 3); no restitution (MuJoCo's contacts
  do not bounce; the Solo URDF asks Bullet for 0.5); no link velocity damping (PyBullet's default 0.04); the joint
  damping of the MuJoCo model (0);
- the actuators: PyBullet's default velocity motors disabled (``VELOCITY_CONTROL``, force 0) and, every physics
  step, ``TORQUE_CONTROL`` torques from the PD law of the MuJoCo actuators,
  ``u = g kp (q_target - q) + g kd (qdot_target - qdot)`` clipped to each joint's torque limit (g the gain scale).
  MuJoCo's ``implicitfast`` integrator treats the ``kd`` term implicitly; here it is explicit (semi-implicit Euler);
- the start: the MuJoCo placement (``SimModel.standing_state``: upright, lowest foot 2 mm above the floor, the
  reference's first pose, PD aimed at the ``holding_setpoint``), then held under the PD for ``task.control.hold_s``
  in PyBullet, as ``BatchSim.settled_state`` does in MuJoCo; then each joint angle perturbed by the seed's draw;
- every policy step: the actor observation (``actor_observation`` and the ``ObservationHistory``, as
  ``ImitationEnv.observations()[0]``), the PD targets (``pd_targets``, as ``ImitationEnv.targets``),
  ``round(1 / (fps dt))`` physics steps, then the floor
  contacts at the final state, classified by ``SimModel.classify_contacts`` (each PyBullet link stands for a geom of
  the MuJoCo body of the same name), and the reward terms of ``rewards.py`` with the environment's arguments.

What differs, and is not matched: the contact model (Bullet's rigid contacts, penetration removed by ERP/split
impulses, against MuJoCo's soft contacts, solref 0.02, which let a standing Solo8 sink about 0.7 mm into the floor),
the solver (Bullet's sequential impulses, left at PyBullet's defaults: 50 iterations and its own friction
treatment, against MuJoCo's Newton solver and pyramidal friction cone), the integrator (see above), and mesh
collision (both collide the convex hulls of the meshes, with different algorithms and contact points: MuJoCo's
contacts are counted where the hulls overlap, PyBullet's where their distance is at most ``CONTACT_DISTANCE_M``).
"""

from __future__ import annotations

import tempfile
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..canonical import LEGS
from ..errors import XferError
from ..quaternion import quat_rotate_inverse
from ..robots.mjcf import SimModel
from ..robots.urdf_patch import cleaned_urdf
from ..robots.statics import holding_setpoint
from ..sim.history import ObservationHistory
from ..sim.reference import Reference
from ..sim.rewards import reward_terms, total_reward
from ..sim.task import TaskConfig
from .protocol import EvalProtocol
from .recording import Policy, Rollouts

GRAVITY = -9.81
ENGINE = "the PyBullet engine (it loads a robot from its URDF)"
PYBULLET_MESH_FORMATS = (".stl", ".obj")  # collision meshes PyBullet reads (MuJoCo also reads .msh: dropped here)
CONTACT_DISTANCE_M = 0.0  # a PyBullet contact point counts where the surfaces touch or overlap: MuJoCo's geom margin 0
MASSLESS_LINK_KG = 1e-6  # links without <inertial>: massless in MuJoCo, 1 kg in PyBullet unless given this
MASSLESS_LINK_INERTIA = 1e-9  # kg m^2
SETTLE_FOOT_MARGIN_M = 0.002  # the settled start's lowest foot this far above the floor, as ``BatchSim.settled_state``


@dataclass(frozen=True)
class BulletState:
    """A PyBullet robot's state in MuJoCo's conventions (a free joint on the base link's URDF frame)."""

    base_pos: np.ndarray  # (3,) m, world, the base link's URDF frame (MuJoCo qpos[:3])
    base_quat: np.ndarray  # (4,) w x y z (MuJoCo qpos[3:7]; PyBullet's own order is x y z w)
    base_lin_vel: np.ndarray  # (3,) m/s, world, of the base frame's origin (MuJoCo qvel[:3])
    base_ang_vel: np.ndarray  # (3,) rad/s, base frame (MuJoCo qvel[3:6])
    joint_pos: np.ndarray  # (dof,) rad, canonical order
    joint_vel: np.ndarray  # (dof,) rad/s, canonical order

    @property
    def base_velocity(self) -> np.ndarray:
        """(6,): linear (base frame) and angular velocity, as ``ImitationEnv._base_velocity``."""
        return np.concatenate([quat_rotate_inverse(self.base_quat, self.base_lin_vel), self.base_ang_vel])


def _wxyz(quat_xyzw) -> np.ndarray:
    x, y, z, w = quat_xyzw
    return np.array([w, x, y, z], dtype=np.float64)


def _xyzw(quat_wxyz) -> list[float]:
    w, x, y, z = (float(value) for value in quat_wxyz)
    return [x, y, z, w]


def bullet_urdf(sim: SimModel) -> tuple[str, list[str]]:
    """The robot's URDF as PyBullet reads it, and a note for everything changed beyond dropping visuals: the patch
    of ``urdf_patch.patched_urdf`` without its MuJoCo extension, the robot YAML's joint limits (MuJoCo's joint ranges), and
    links without inertial data given a negligible one."""
    root, notes = cleaned_urdf(sim.morphology.urdf_for(ENGINE), PYBULLET_MESH_FORMATS)
    limits = {joint.name: joint for joint in sim.morphology.joints}
    for joint in root.iter("joint"):
        info = limits.get(joint.get("name"))
        if info is not None:  # the robot YAML's limits, as MuJoCo's joint ranges
            limit = joint.find("limit")
            limit = ET.SubElement(joint, "limit", effort=repr(info.torque_limit), velocity="1000") if limit is None else limit
            limit.set("lower", repr(float(info.lower)))
            limit.set("upper", repr(float(info.upper)))
    for link in root.iter("link"):
        if link.find("inertial") is None:
            inertial = ET.SubElement(link, "inertial")
            ET.SubElement(inertial, "mass", value=repr(MASSLESS_LINK_KG))
            ET.SubElement(inertial, "inertia", ixx=repr(MASSLESS_LINK_INERTIA), iyy=repr(MASSLESS_LINK_INERTIA),
                          izz=repr(MASSLESS_LINK_INERTIA), ixy="0", ixz="0", iyz="0")
            notes.append(f"link {link.get('name')} has no inertial data: {MASSLESS_LINK_KG} kg (massless in MuJoCo)")
    return ET.tostring(root, encoding="unicode"), notes


def mujoco_filters_bodies(model, body1: int, body2: int) -> bool:
    """Whether MuJoCo's collision filter drops every contact between two bodies: the same weld body, a weld parent
    and its child (unless ``filterparent`` is disabled), an explicit ``<exclude>``, or no geom pair whose
    contype/conaffinity match."""
    import mujoco

    weld1, weld2 = model.body_weldid[body1], model.body_weldid[body2]
    if weld1 == weld2:
        return True
    parent1, parent2 = model.body_weldid[model.body_parentid[weld1]], model.body_weldid[model.body_parentid[weld2]]
    filter_parent = not model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_FILTERPARENT
    if filter_parent and weld1 and weld2 and (weld1 == parent2 or weld2 == parent1):
        return True
    low, high = sorted((int(body1), int(body2)))
    if model.nexclude and ((low << 16) + high) in {int(signature) for signature in model.exclude_signature}:
        return True
    geoms1 = np.flatnonzero(model.geom_bodyid == body1)
    geoms2 = np.flatnonzero(model.geom_bodyid == body2)
    for a in geoms1:
        for b in geoms2:
            if (model.geom_contype[a] & model.geom_conaffinity[b]) or (model.geom_contype[b] & model.geom_conaffinity[a]):
                return False
    return True


class BulletRobot:
    """The robot of ``sim`` on a floor in a PyBullet client of its own (``pybullet.DIRECT``), under the MuJoCo model's
    PD law at ``gain_scale`` times the robot YAML's gains. Close it (or use it as a context manager)."""

    def __init__(self, sim: SimModel, gain_scale: float = 1.0):
        import mujoco
        import pybullet

        self.pb, self.sim = pybullet, sim
        morphology = sim.morphology
        morphology.urdf_for(ENGINE)  # an MJCF robot: said before PyBullet starts
        scaled = sim.with_gain_scale(gain_scale)
        self.kp, self.kd = scaled.kp, scaled.kd
        self.torque_limits = np.array([joint.torque_limit for joint in morphology.joints])
        self.dt = float(sim.model.opt.timestep)
        model = sim.model
        self.client = pybullet.connect(pybullet.DIRECT)
        try:
            xml, self.notes = bullet_urdf(sim)
            robot_bodies = [b for b in range(1, model.nbody) if np.any(model.geom_bodyid == b)]
            self_collision = any(not mujoco_filters_bodies(model, a, b) for i, a in enumerate(robot_bodies) for b in robot_bodies[i + 1 :])
            flags = pybullet.URDF_USE_INERTIA_FROM_FILE
            if self_collision:  # PyBullet drops a link's contacts with its parent, as MuJoCo does unless told not to
                flags |= pybullet.URDF_USE_SELF_COLLISION
                if model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_FILTERPARENT:
                    flags |= pybullet.URDF_USE_SELF_COLLISION_INCLUDE_PARENT
            with tempfile.TemporaryDirectory(prefix="xfer-pybullet-") as folder:
                path = Path(folder) / f"{morphology.robot}.urdf"
                path.write_text(xml)
                self.robot = pybullet.loadURDF(str(path), flags=flags, physicsClientId=self.client)
            pybullet.setGravity(0, 0, GRAVITY, physicsClientId=self.client)
            pybullet.setTimeStep(self.dt, physicsClientId=self.client)
            pybullet.setPhysicsEngineParameter(deterministicOverlappingPairs=1, physicsClientId=self.client)
            plane_shape = pybullet.createCollisionShape(pybullet.GEOM_PLANE, physicsClientId=self.client)
            self.plane = pybullet.createMultiBody(0, plane_shape, physicsClientId=self.client)
            self._index_links(mujoco)
            self._match_mujoco(mujoco, self_collision)
        except BaseException:
            pybullet.disconnect(self.client)
            raise

    def _index_links(self, mujoco) -> None:
        pb, model, morphology = self.pb, self.sim.model, self.sim.morphology
        link_of = {pb.getBodyInfo(self.robot, physicsClientId=self.client)[0].decode(): -1}
        joint_of = {}
        for index in range(pb.getNumJoints(self.robot, physicsClientId=self.client)):
            info = pb.getJointInfo(self.robot, index, physicsClientId=self.client)
            joint_of[info[1].decode()] = index
            link_of[info[12].decode()] = index
        self.link_of = link_of
        self.joints = [joint_of[joint.name] for joint in morphology.joints]
        self.foot_links = [link_of[morphology.legs[leg].foot_frame] for leg in LEGS]
        self.link_body = {}  # PyBullet link -> the MuJoCo body of the same name, or the one it was fused into
        self.link_geom = np.full(len(link_of) + 1, -1, dtype=np.int64)  # PyBullet link + 1 -> a geom of that body
        for name, link in link_of.items():
            body = self.sim.body_of_link(name)
            if body < 0:
                raise XferError(f"{morphology.model_file.path}: link {name!r} has no MuJoCo body")
            self.link_body[link] = body
            geoms = np.flatnonzero(model.geom_bodyid == body)
            has_shape = pb.getCollisionShapeData(self.robot, link, physicsClientId=self.client)
            if has_shape and not len(geoms):
                raise XferError(f"{morphology.model_file.path}: link {name!r} collides in PyBullet but has no MuJoCo geom")
            if len(geoms):
                self.link_geom[link + 1] = geoms[0]
        dynamics = self.pb.getDynamicsInfo(self.robot, -1, physicsClientId=self.client)
        self.base_inertial = (dynamics[3], dynamics[4])  # the base's inertial frame in its URDF frame

    def _match_mujoco(self, mujoco, self_collision: bool) -> None:
        """Friction, restitution, damping, joint limits and self-collision pairs as the MuJoCo model has them."""
        pb, model, client = self.pb, self.sim.model, self.client
        floor_friction = float(model.geom_friction[self.sim.floor_geom, 0])
        # the floor 1.0, so that each link's coefficient is the pair's: PyBullet multiplies the two
        pb.changeDynamics(self.plane, -1, lateralFriction=1.0, spinningFriction=0.0, rollingFriction=0.0, restitution=0.0,
                          physicsClientId=client)
        for link, body in self.link_body.items():
            geoms = np.flatnonzero(model.geom_bodyid == body)
            friction = max([floor_friction, *model.geom_friction[geoms, 0]])  # MuJoCo: the larger; PyBullet: the product
            pb.changeDynamics(self.robot, link, lateralFriction=friction, spinningFriction=0.0, rollingFriction=0.0,
                              restitution=0.0, linearDamping=0.0, angularDamping=0.0, physicsClientId=client)
        for joint, index in zip(self.sim.morphology.joints, self.joints):
            dof = model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint.name)]
            pb.changeDynamics(self.robot, index, jointDamping=float(model.dof_damping[dof]), physicsClientId=client)
        pb.setJointMotorControlArray(self.robot, self.joints, pb.VELOCITY_CONTROL, forces=[0.0] * len(self.joints),
                                     physicsClientId=client)
        if self_collision:
            links = sorted(self.link_body)
            for i, a in enumerate(links):
                for b in links[i + 1 :]:
                    if mujoco_filters_bodies(model, self.link_body[a], self.link_body[b]):
                        pb.setCollisionFilterPair(self.robot, self.robot, a, b, 0, physicsClientId=client)

    # --- state ---
    def set_state(self, base_pos, base_quat, joint_pos, joint_vel=None, base_lin_vel=None, base_ang_vel=None) -> None:
        """Put the robot in a state given in MuJoCo's conventions (see ``BulletState``); velocities default to 0."""
        pb, client = self.pb, self.client
        dof = len(self.joints)
        joint_vel = np.zeros(dof) if joint_vel is None else np.asarray(joint_vel, dtype=np.float64)
        lin = np.zeros(3) if base_lin_vel is None else np.asarray(base_lin_vel, dtype=np.float64)
        ang_local = np.zeros(3) if base_ang_vel is None else np.asarray(base_ang_vel, dtype=np.float64)
        frame_orn = _xyzw(base_quat)
        com_pos, com_orn = pb.multiplyTransforms(list(map(float, base_pos)), frame_orn, *self.base_inertial)
        pb.resetBasePositionAndOrientation(self.robot, com_pos, com_orn, physicsClientId=client)
        rotation = np.array(pb.getMatrixFromQuaternion(frame_orn)).reshape(3, 3)
        ang_world = rotation @ ang_local
        com_lin = lin + np.cross(ang_world, np.array(com_pos) - np.asarray(base_pos, dtype=np.float64))
        pb.resetBaseVelocity(self.robot, com_lin.tolist(), ang_world.tolist(), physicsClientId=client)
        for index, q, qd in zip(self.joints, joint_pos, joint_vel):
            pb.resetJointState(self.robot, index, float(q), float(qd), physicsClientId=client)

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        states = self.pb.getJointStates(self.robot, self.joints, physicsClientId=self.client)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def state(self) -> BulletState:
        pb, client = self.pb, self.client
        com_pos, com_orn = pb.getBasePositionAndOrientation(self.robot, physicsClientId=client)
        inverse = pb.invertTransform(*self.base_inertial)
        frame_pos, frame_orn = pb.multiplyTransforms(com_pos, com_orn, *inverse)
        com_lin, ang_world = (np.array(v) for v in pb.getBaseVelocity(self.robot, physicsClientId=client))
        lin = com_lin + np.cross(ang_world, np.array(frame_pos) - np.array(com_pos))
        quat = _wxyz(frame_orn)
        joint_pos, joint_vel = self.joint_state()
        return BulletState(np.array(frame_pos), quat, lin, quat_rotate_inverse(quat, ang_world), joint_pos, joint_vel)

    def feet_pos(self) -> np.ndarray:
        """(4, 3) world positions of the foot links' URDF frames (MuJoCo ``data.xpos`` of ``sim.foot_bodies``)."""
        states = self.pb.getLinkStates(self.robot, self.foot_links, computeForwardKinematics=True, physicsClientId=self.client)
        return np.array([s[4] for s in states])

    # --- physics ---
    def pd_torque(self, q_target: np.ndarray, qdot_target: np.ndarray, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """The MuJoCo actuators' force: kp (q_target - q) + kd (qdot_target - qdot), clipped to the torque limits."""
        torque = self.kp * (q_target - q) + self.kd * (qdot_target - qdot)
        return np.clip(torque, -self.torque_limits, self.torque_limits)

    def pd_steps(self, q_target: np.ndarray, qdot_target: np.ndarray, steps: int) -> tuple[np.ndarray, np.ndarray]:
        """Run ``steps`` physics steps under the PD; returns the torques applied (steps, dof) and the joint
        velocities they acted at (steps, dof)."""
        pb, client = self.pb, self.client
        torques, velocities = np.empty((steps, len(self.joints))), np.empty((steps, len(self.joints)))
        for step in range(steps):
            q, qdot = self.joint_state()
            torques[step] = self.pd_torque(q_target, qdot_target, q, qdot)
            velocities[step] = qdot
            pb.setJointMotorControlArray(self.robot, self.joints, pb.TORQUE_CONTROL, forces=torques[step].tolist(),
                                         physicsClientId=client)
            pb.stepSimulation(physicsClientId=client)
        return torques, velocities

    def settle(self, pose: np.ndarray, hold_s: float) -> None:
        """``BatchSim.settled_state`` in PyBullet: placed as ``SimModel.standing_state`` places the MuJoCo robot
        (upright, lowest foot ``SETTLE_FOOT_MARGIN_M`` above the floor, in ``pose``, at rest), then held for
        ``hold_s`` under the PD aimed at the pose's ``holding_setpoint`` (velocity target 0)."""
        import mujoco

        data = mujoco.MjData(self.sim.model)
        self.sim.standing_state(data, height_margin=SETTLE_FOOT_MARGIN_M, pose=pose)
        self.set_state(data.qpos[:3], data.qpos[3:7], data.qpos[self.sim.qpos_index])
        steps = int(round(hold_s / self.dt))
        self.pd_steps(holding_setpoint(self.sim.morphology, np.asarray(pose, dtype=np.float64)), np.zeros(len(self.joints)), steps)

    def floor_contacts(self) -> tuple[np.ndarray, np.ndarray]:
        """The floor contacts at the current state as MuJoCo geom pairs (n, 2) (the floor geom, the geom of the
        link's body) and points (n, 3), midway between the two surfaces like MuJoCo's ``contact.pos``. Collision
        detection runs first, so they are the contacts of this state (``stepSimulation`` reports those of the
        state before its step); a point counts where the surfaces are at most ``CONTACT_DISTANCE_M`` apart."""
        pb, client = self.pb, self.client
        pb.performCollisionDetection(physicsClientId=client)
        points = [c for c in pb.getContactPoints(self.robot, self.plane, physicsClientId=client) if c[8] <= CONTACT_DISTANCE_M]
        if not points:
            return np.empty((0, 2), dtype=np.int64), np.empty((0, 3))
        geoms = np.array([[self.sim.floor_geom, self.link_geom[c[3] + 1]] for c in points], dtype=np.int64)
        positions = np.array([(np.array(c[5]) + np.array(c[6])) / 2 for c in points])
        return geoms, positions

    def ground_contacts(self) -> tuple[np.ndarray, int]:
        """Which feet touch the floor (4,) bool and how many non-foot floor contacts there are, by the MuJoCo
        model's one rule (``SimModel.ground_contacts_of``)."""
        feet, others = self.sim.ground_contacts_of([self.floor_contacts()], self.feet_pos()[None])
        return feet[0], int(others[0])

    def close(self) -> None:
        if self.client is not None:
            self.pb.disconnect(self.client)
            self.client = None

    def __enter__(self) -> "BulletRobot":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def actor_observation(base_quat: np.ndarray, joint_pos: np.ndarray, joint_vel: np.ndarray, frame: int,
                      reference: Reference, reference_frames: int) -> np.ndarray:
    """(copies, width): ``ImitationEnv.observations()[0]`` of copies all tracking ``frame`` of one reference (its
    one motion, its episode ``reference.frames - 1`` steps long). Mirrors it term for term: base quaternion (w x y z),
    joint angles and velocities (canonical order), cos and sin of 2 pi frame / (T - 1), then the joint targets and
    the foot contacts of the ``reference_frames`` reference frames from ``frame`` on (the last frame repeats)."""
    copies = len(base_quat)
    phase = 2 * np.pi * frame / (reference.frames - 1)
    frames = np.minimum(frame + np.arange(reference_frames), reference.frames - 1)
    upcoming = np.concatenate([reference.joint_pos[frames].reshape(-1), reference.contacts[frames].reshape(-1)])
    return np.hstack([base_quat, joint_pos, joint_vel, np.full((copies, 1), np.cos(phase)), np.full((copies, 1), np.sin(phase)),
                      np.broadcast_to(upcoming, (copies, len(upcoming)))])


def corrections(actions: np.ndarray, task: TaskConfig, dof: int) -> np.ndarray:
    """``ImitationEnv._correction``: the bounded correction (rad, and rad/s) the action-difference term compares."""
    scales = np.full(actions.shape[-1], task.control.action_scale)
    scales[dof:] = task.control.velocity_scale
    return scales * np.tanh(actions)


def pd_targets(actions: np.ndarray, frame: int, reference: Reference, task: TaskConfig) -> tuple[np.ndarray, np.ndarray]:
    """``ImitationEnv.targets``: (joint targets, velocity targets) (copies, dof) of ``actions`` at ``frame``."""
    control, dof = task.control, reference.joint_pos.shape[1]
    joint_target = reference.joint_pos[frame] + control.action_scale * np.tanh(actions[:, :dof])
    velocity_target = np.broadcast_to(reference.joint_vel[frame], joint_target.shape).copy()
    if control.velocity_scale > 0:
        velocity_target += control.velocity_scale * np.tanh(actions[:, dof:])
    return joint_target, velocity_target


def record_rollouts_pybullet(sim: SimModel, reference: Reference, task: TaskConfig, protocol: EvalProtocol,
                             policy: Policy | None = None) -> Rollouts:
    """``record_rollouts`` in PyBullet: every (gain scale, seed) rollout of ``policy`` (None: open loop) on
    ``reference``, in that order, with the same fields, shapes and units, except ``states``: MuJoCo full-physics
    states have no PyBullet equivalent, so it is an (R, T, 0) array. Rewards are the five terms of ``rewards.py``
    and their weighted total; the PCA motion reward is left out (no ``pca`` term, even where the task enables it).
    Terminations are off and episodes start at the settled first pose, as in MuJoCo's evaluation. A policy of the
    ``canonical`` observation layout is refused: this engine builds the ``robot`` layout's observations only."""
    if policy is not None and task.observation.layout != "robot":
        raise XferError(f"the pybullet engine plays policies of observation.layout 'robot' only, not {task.observation.layout!r}: "
                        "evaluate this run with --engine mujoco")
    groups = [_record_group(sim, scale, reference, task, protocol, policy) for scale in protocol.gain_scales]
    fields = {key: np.concatenate([group[key] for group in groups]) for key in groups[0] if key != "rewards"}
    rewards = {key: np.concatenate([group["rewards"][key] for group in groups]) for key in groups[0]["rewards"]}
    return Rollouts(fps=reference.fps, physics_dt=float(sim.model.opt.timestep), rewards=rewards, **fields)


def _record_group(sim: SimModel, scale: float, reference: Reference, task: TaskConfig, protocol: EvalProtocol,
                  policy: Policy | None) -> dict:
    """The rollouts of one gain scale, one PyBullet client per seed stepped in lockstep (the policy sees every
    copy's observation at once, as in ``recording._record_group``)."""
    dof, copies = sim.morphology.dof, len(protocol.seeds)
    num_actions = dof * (2 if task.control.velocity_scale > 0 else 1)
    substeps = max(1, int(round(1.0 / (reference.fps * sim.model.opt.timestep))))
    steps_total = reference.frames - 1  # the environment's max_episode_length
    limits = np.array([joint.torque_limit for joint in sim.morphology.joints])
    sigmas = dict(task.rewards.sigmas, max_torque=task.rewards.torque_sigma_per_limit * float(limits.max()))
    robots: list[BulletRobot] = []
    steps: dict[str, list] = {}
    rewards: dict[str, list] = {}
    try:
        for seed in protocol.seeds:
            robot = BulletRobot(sim, scale)
            robots.append(robot)
            robot.settle(reference.joint_pos[0], task.control.hold_s)
            state = robot.state()
            noise = np.random.default_rng(seed).normal(0.0, protocol.joint_noise_rad, dof)
            robot.set_state(state.base_pos, state.base_quat, state.joint_pos + noise, state.joint_vel, state.base_lin_vel,
                            state.base_ang_vel)
        previous = np.zeros((copies, num_actions))
        history = ObservationHistory(copies, task.observation.history_steps, dof, num_actions)
        states = [robot.state() for robot in robots]
        for frame in range(steps_total):
            if policy is None:
                actions = np.zeros((copies, num_actions))
            else:
                joints = np.stack([s.joint_pos for s in states])
                observation = np.hstack([
                    actor_observation(np.stack([s.base_quat for s in states]), joints, np.stack([s.joint_vel for s in states]),
                                      frame, reference, task.observation.reference_frames),
                    history.observe(joints, np.full(copies, frame == 0)),
                ])
                actions = np.asarray(policy(observation), dtype=np.float64).reshape(copies, num_actions)
            joint_target, velocity_target = pd_targets(actions, frame, reference, task)
            correction = corrections(actions, task, dof)
            torque, torque_vel = zip(*(robot.pd_steps(joint_target[i], velocity_target[i], substeps) for i, robot in enumerate(robots)))
            torque, torque_vel = np.stack(torque), np.stack(torque_vel)
            states = [robot.state() for robot in robots]
            contacts = [robot.floor_contacts() for robot in robots]
            feet = np.stack([robot.feet_pos() for robot in robots])
            foot_contacts, nonfoot = sim.ground_contacts_of(contacts, feet)
            quat = np.stack([s.base_quat for s in states])
            joint_pos = np.stack([s.joint_pos for s in states])
            terms = reward_terms(
                quat=quat, quat_ref=np.broadcast_to(reference.base_quat[frame], quat.shape), joint_pos=joint_pos,
                joint_pos_ref=np.broadcast_to(reference.joint_pos[frame], joint_pos.shape), contacts=foot_contacts,
                contacts_ref=np.broadcast_to(reference.contacts[frame], foot_contacts.shape), action=correction,
                previous_action=previous, first_step=np.full(copies, frame == 0), max_torque=np.abs(torque).max(axis=(1, 2)),
                sigmas=sigmas, joint_error_kind=task.rewards.joint_error, foot_contact_kind=task.rewards.foot_contact_match,
            )
            previous = correction
            history.push(correction)
            for key, value in (
                ("joint_pos", joint_pos), ("joint_vel", np.stack([s.joint_vel for s in states])), ("joint_target", joint_target),
                ("base_pos", np.stack([s.base_pos for s in states])), ("base_quat", quat),
                ("base_vel", np.stack([s.base_velocity for s in states])), ("contacts", foot_contacts), ("nonfoot", nonfoot > 0),
                ("feet_pos", feet), ("torque", torque), ("torque_joint_vel", torque_vel),
            ):
                steps.setdefault(key, []).append(value)
            for name, value in {"reward": total_reward(terms, task.rewards.weights), **terms}.items():
                rewards.setdefault(name, []).append(value)
    finally:
        for robot in robots:
            robot.close()
    recorded = {key: np.stack(values, axis=1) for key, values in steps.items()}
    for key in ("torque", "torque_joint_vel"):  # (R, T, S, dof) -> (R, T * S, dof)
        recorded[key] = recorded[key].reshape(copies, -1, dof)
    recorded["states"] = np.zeros((copies, steps_total, 0))
    recorded["rewards"] = {name: np.stack(values, axis=1) for name, values in rewards.items()}
    return recorded
