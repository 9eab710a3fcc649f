"""Tables that describe a robot (``xfer robots show``) and what ``xfer robots check`` found."""

from __future__ import annotations

from collections import Counter

from rich.table import Table

from .collision_parts import WARNING, is_warning
from .mjcf import SimModel
from .urdf import CONVERTED, DROPPED
from .morphology import Morphology
from .stand import StandReport

MAX_HEIGHT_ERROR = 0.10  # the check fails when the robot settles further than this from its standing height


def summary_table(morphology: Morphology) -> Table:
    config = morphology.spec.config
    table = Table(title=f"robot {morphology.robot}: {config.description}", show_header=False)
    table.add_column("key")
    table.add_column("value", overflow="fold")
    rows = [
        ("YAML", str(morphology.spec.path)),
        (morphology.model_file.kind, str(morphology.model_file.path)),
        ("base link", morphology.base_link),
        ("DoF", str(morphology.dof)),
        ("total mass", f"{morphology.total_mass:.3f} kg"),
        ("standing base height", f"{morphology.standing_base_height:.3f} m"),
        ("foot radius", f"{morphology.foot_radius:.3f} m"),
        ("PD gains", f"kp {config.pd.kp:g}, kd {config.pd.kd:g} ({config.pd.source})"),
    ]
    if config.locked_joints:
        locked = ", ".join(f"{name} {angle:+.3f}" for name, angle in config.locked_joints.joints.items())
        rows.insert(4, ("locked joints", f"{locked} ({config.locked_joints.source})"))
    for key, value in rows:
        table.add_row(key, value)
    return table


def joints_table(morphology: Morphology) -> Table:
    table = Table(title="joints (canonical order)")
    for column in ("canonical", "joint", "world axis", "limits (rad)", "torque (Nm)", "standing (rad)"):
        table.add_column(column)
    for joint in morphology.joints:
        axis = ", ".join(f"{value:+.2f}" for value in joint.axis_world)
        table.add_row(
            joint.canonical, joint.name, f"({axis})", f"[{joint.lower:+.3f}, {joint.upper:+.3f}]",
            f"{joint.torque_limit:g}", f"{joint.standing:+.3f}",
        )
    return table


def legs_table(morphology: Morphology) -> Table:
    table = Table(title="legs")
    for column in ("leg", "joints, base to foot", "foot frame", "hip offset (m)", "thigh (m)", "shank (m)", "knee"):
        table.add_column(column)
    for leg in morphology.legs.values():
        table.add_row(
            leg.leg, " -> ".join(leg.joints), leg.foot_frame, f"{leg.hip_offset:.3f}", f"{leg.thigh:.3f}",
            f"{leg.shank:.3f}", "forward" if leg.knee_direction > 0 else "backward",
        )
    return table


def check_problems(report: StandReport) -> list[str]:
    """What makes a standing check fail, or an empty list."""
    problems = []
    if report.fell:
        problems.append(f"fell: base down to {report.min_height:.3f} m")
    if report.nonfoot_contact_fraction > 0:
        problems.append(f"a non-foot part touched the floor {100 * report.nonfoot_contact_fraction:.1f} % of the time")
    if report.height_error > MAX_HEIGHT_ERROR:
        problems.append(f"settled {100 * report.height_error:.1f} % from the standing height (at most {100 * MAX_HEIGHT_ERROR:.0f} %)")
    return problems


def check_table(sim: SimModel, report: StandReport) -> Table:
    table = Table(title=f"check {sim.morphology.robot}: MuJoCo model and {report.seconds:g} s standing under PD", show_header=False)
    table.add_column("what")
    table.add_column("found", overflow="fold")
    table.add_row(sim.morphology.model_file.kind, str(sim.morphology.model_file.path))
    mass = float(sim.model.body_subtreemass[1])
    table.add_row("mass (MuJoCo / Pinocchio)", f"{mass:.3f} / {sim.morphology.total_mass:.3f} kg")
    table.add_row("bodies, geoms, actuators", f"{sim.model.nbody}, {sim.model.ngeom}, {sim.model.nu} "
                                              f"({len(sim.fused_links)} links fixed to their parents fused into them)")
    table.add_row(
        "foot / sole geoms per leg",
        ", ".join(f"{leg} {len(sim.foot_geoms[leg])} / {len(sim.sole_geoms[leg])}" for leg in sim.foot_geoms),
    )
    for note in sim.notes:
        if not note.startswith((CONVERTED, DROPPED)):  # those are in the per-link table (``collision_table``)
            table.add_row("[yellow]warning[/yellow]" if is_warning(note) else "patched", note.removeprefix(WARNING))
    table.add_row("base height", f"{report.final_height:.3f} m at the end (standing {report.nominal_height:.3f} m, lowest {report.min_height:.3f} m)")
    table.add_row("non-foot floor contact", f"{100 * report.nonfoot_contact_fraction:.1f} % of steps")
    table.add_row("all four feet down (last 0.5 s)", f"{100 * report.feet_down_fraction:.0f} % of steps")
    problems = check_problems(report)
    table.add_row("verdict", "stands" if not problems else "FAILS: " + "; ".join(problems))
    return table


def geom_kind(geom_type: int) -> str:
    """A MuJoCo geom type as a word: ``box``, ``mesh``, ``sphere``..."""
    import mujoco

    return mujoco.mjtGeom(int(geom_type)).name.removeprefix("mjGEOM_").lower()


def collision_table(sim: SimModel) -> Table:
    """Each link's collision geometry in the MuJoCo model, and what was done to its meshes (converted, dropped)."""
    import mujoco

    model = sim.model
    table = Table(title=f"collision geometry of {sim.morphology.robot}, per link")
    for column in ("link", "geoms", "meshes"):
        table.add_column(column, overflow="fold")
    for body in range(1, model.nbody):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body)
        links = [name] + [link for link, into in sim.fused_links.items() if into == name]
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == body and (model.geom_contype[g] or model.geom_conaffinity[g])]
        done = [note.split(": ", 1)[1] for note in sim.notes for link in links if note.startswith(CONVERTED) and f" of link {link}: " in note]
        dropped = [note for note in sim.notes for link in links if note.startswith(DROPPED) and f" of link {link} " in note]
        if not geoms and not done and not dropped:
            continue
        counts = Counter(geom_kind(model.geom_type[g]) for g in geoms)
        fused = f" (with {', '.join(links[1:])} fixed to it)" if len(links) > 1 else ""
        table.add_row(name + fused, ", ".join(f"{n} {kind}" for kind, n in counts.items()) or "[yellow]none[/yellow]",
                      "; ".join(done + dropped) or "as written")
    return table
