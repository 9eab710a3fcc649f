"""Tables of processing and retargeting quality for the command line."""

from __future__ import annotations

from rich.table import Table

from ..motion import Motion


def process_table(motions: list[Motion]) -> Table:
    table = Table(title="processed: open-loop replay on the source robot (assisted by the gyro where it fell)")
    table.add_column("motion", no_wrap=True)
    for column in ("recorded fwd (m/s)", "simulated fwd (m/s)", "correlation", "roll / pitch / yaw-rate corr. (gyro)",
                   "yaw rate rec. / sim. (rad/s)", "non-foot contact", "foot slide (m/s)", "assist (torque / weight x height)", "flags"):
        table.add_column(column)
    nan = float("nan")
    for motion in motions:
        q = motion.quality
        table.add_row(
            motion.motion_id, f"{q.get('recorded_forward_mps', nan):+.3f}", f"{q.get('simulated_forward_mps', nan):+.3f}",
            f"{q.get('forward_correlation', nan):.2f}",
            " / ".join(f"{q.get(f'{axis}_rate_correlation', nan):+.2f}" for axis in ("roll", "pitch", "yaw")),
            f"{q.get('recorded_yaw_rate', nan):+.3f} / {q.get('simulated_yaw_rate', nan):+.3f}",
            f"{100 * q['nonfoot_contact_fraction']:.1f} %", f"{q['foot_slide_mps']:.3f}",
            f"{q['assist_torque_ratio']:.2f} (open loop: {', '.join(q['open_loop_flags'])})" if q.get("assisted") else "-",
            ", ".join(q["flags"]) or "-",
        )
    return table


def retarget_table(motions: list[Motion]) -> Table:
    table = Table(
        title="retargeted: reference checks | the reference played open loop on the target (OL)",
        caption="limits: joint-limit violations; depth: feet below the floor (m); slide: feet sliding in contact (m/s); "
        "IK: largest foot error (m); lateral: sideways foot offset dropped (m)",
    )
    table.add_column("motion", no_wrap=True)
    for column in ("DoF", "limits", "depth", "slide", "IK", "lateral", "OL non-foot", "OL contact match", "OL fwd m/s", "OL fell"):
        table.add_column(column, justify="right")
    for motion in motions:
        q = motion.quality
        table.add_row(
            motion.motion_id, str(len(motion.canonical_joints)), str(q["joint_limit_violations"]), f"{q['foot_depth_max_m']:.3f}",
            f"{q['foot_slide_mps']:.3f}", f"{q['ik_residual_max_m']:.1e}" if "ik_residual_max_m" in q else "-",
            f"{q['lateral_dropped_mean_m']:.3f}" if "lateral_dropped_mean_m" in q else "-",
            f"{100 * q['open_loop_nonfoot_contact_fraction']:.1f} %", f"{100 * q['open_loop_contact_match']:.1f} %",
            f"{q['open_loop_forward_mps']:+.3f}", "yes" if q["open_loop_fell"] else "no",
        )
    return table
