"""What a study adds to a run, outside the production path: observers of its driving phase
(``driving.py``); the tests' injected faults are ``faults.py``.

:class:`JoinWatchOnFixedBed`: a fixed bed's control for the treadmill's joins (the run
parameter ``join_control``, set by the bed-modes study). Runs inside YADE.
"""

from __future__ import annotations

from yade_scripts.driving import DrivingRun, Observer, Sample
from yade_scripts.treadmill.joins import JoinControl, watch_as_joins, watch_join


class JoinWatchOnFixedBed(Observer):
    """Watches a fixed bed's grains where a treadmill would release its tiles
    (``treadmill.joins.watch_as_joins``); its control is kept in the run's state. Without a
    control (every run but the study's) it watches nothing and its summary keys are empty."""

    def __init__(self, control: JoinControl | None) -> None:
        self.control = control

    def after_sample(self, run: DrivingRun, sample: Sample) -> str | None:
        if self.control is None:
            return None
        bed = run.params["bed"]
        watch_join(self.control.joins, gravity=run.gravity, depth=bed["depth"])
        watch_as_joins(self.control, sample.x, bed["length"])
        return None

    def conclude(self, run: DrivingRun, summary: dict) -> None:
        control = self.control
        summary.update(
            # The same largest ratios of its grains where a treadmill would release a tile,
            # and the vehicle's x then.
            join_control_kinetic_ratios=control.joins.kinetic_ratios if control else [],
            join_control_behind_kinetic_ratios=control.joins.behind_kinetic_ratios if control else [],
            join_control_x=control.at_x if control else [],
        )
