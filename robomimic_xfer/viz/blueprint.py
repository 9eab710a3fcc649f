"""The default layout of a recording: the robots side by side above, curves in tabs below."""

from __future__ import annotations

from ..canonical import LEGS

FOLLOW = "follow"  # the entity under the robots' mean forward position whose marker the 3D view's camera tracks


def default_blueprint(visual_roles: tuple[str, ...] = (), spacing: float = 0.75, training_only: bool = False, lanes: int = 1):
    """3D view of every robot (collision geometry hidden for the ``visual_roles``, whose visual meshes are drawn),
    and tabs of time series: joint angles per leg (reference against simulated), reward terms, tracking, training
    curves, the metrics. The camera looks at the robots (source, reference and ``lanes`` simulated ones, ``spacing``
    metres apart along y) from the front left, farther back the more lanes, and moves with them (it tracks
    ``/follow``, which the recording keeps under their mean forward position)."""
    import rerun.blueprint as rrb

    training = rrb.TimeSeriesView(name="training", origin="/training")
    if training_only:
        return rrb.Blueprint(rrb.Grid(training), collapse_panels=False)
    hidden = [f"- /{role}/*/collision_geometries/**" for role in visual_roles]
    reach = spacing * max(1.0, (lanes + 2) / 3)  # the view widens with the lanes
    eye = rrb.EyeControls3D(position=[1.2 * reach, -1.7 * reach, 0.7 * reach], look_target=[0.15 * reach, 0.0, 0.1 * reach],
                            tracking_entity=f"/{FOLLOW}/marker")
    scene = rrb.Spatial3DView(name="source | reference | simulated", origin="/", eye_controls=eye,
                              contents=["+ /**", *hidden, "- /curves/**", "- /training/**", "- /metrics"])
    joints = rrb.Grid(*(rrb.TimeSeriesView(name=f"{leg} joints (rad)", origin=f"/curves/joints/{leg}") for leg in LEGS), name="joints")
    curves = rrb.Tabs(
        joints,
        rrb.TimeSeriesView(name="reward terms", origin="/curves/reward"),
        rrb.TimeSeriesView(name="tracking", origin="/curves/tracking"),
        training,
        rrb.TextDocumentView(name="metrics", origin="/metrics"),
    )
    return rrb.Blueprint(rrb.Vertical(scene, curves, row_shares=[3, 2]), rrb.TimePanel(timeline="time", state="collapsed"), collapse_panels=True)
