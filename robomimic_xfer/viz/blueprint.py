"""The default layout of a recording: the robots side by side above, curves in tabs below."""

from __future__ import annotations

from ..canonical import LEGS


def default_blueprint(training_only: bool = False):
    """3D view of every robot (collision geometry hidden: the visual meshes are drawn), and tabs of time series:
    joint angles per leg (reference against simulated), reward terms, tracking, training curves, the metrics."""
    import rerun.blueprint as rrb

    training = rrb.TimeSeriesView(name="training", origin="/training")
    if training_only:
        return rrb.Blueprint(rrb.Grid(training), collapse_panels=False)
    scene = rrb.Spatial3DView(name="source | reference | simulated", origin="/",
                              contents=["+ /**", "- /*/*/collision_geometries/**", "- /curves/**", "- /training/**", "- /metrics"])
    joints = rrb.Grid(*(rrb.TimeSeriesView(name=f"{leg} joints (rad)", origin=f"/curves/joints/{leg}") for leg in LEGS), name="joints")
    curves = rrb.Tabs(
        joints,
        rrb.TimeSeriesView(name="reward terms", origin="/curves/reward"),
        rrb.TimeSeriesView(name="tracking", origin="/curves/tracking"),
        training,
        rrb.TextDocumentView(name="metrics", origin="/metrics"),
    )
    return rrb.Blueprint(rrb.Vertical(scene, curves, row_shares=[3, 2]), collapse_panels=True)
