"""What each job of a campaign asks of the machine: scheduling priority, cluster runtime and memory.

Thin over :mod:`analysis.campaign.cost` (the work of a job in sphere-steps): the
Snakemake rules call these with the expanded :class:`analysis.campaign.expand.Campaign`.
"""

from __future__ import annotations

import math

from analysis.campaign import cost
from analysis.campaign.expand import Campaign
from analysis.core.grading import generated_sphere_count


def _rank(items: dict[str, dict], work) -> dict[str, int]:
    """Rank (0 = cheapest) of every item by ``work``; ties keep their order."""
    order = sorted(items, key=lambda key: work(items[key]))
    return {key: rank for rank, key in enumerate(order)}


class Resources:
    """Priorities and cluster requests of a campaign's beds and runs."""

    def __init__(self, campaign: Campaign) -> None:
        self.campaign = campaign
        self._run_ranks = _rank(campaign.runs, cost.run_sphere_steps)
        # Settling time scales as sqrt(depth/g).
        self._bed_ranks = _rank(campaign.beds, lambda b: 1.0 / math.sqrt(b["gravity"]))

    def run_priority(self, run_id: str) -> int:
        """A run's rank by work: longest first keeps every core busy to the end."""
        return self._run_ranks[run_id]

    def bed_priority(self, bed_id: str) -> int:
        """A bed's rank by settling time."""
        return self._bed_ranks[bed_id]

    def _runtime_minutes(self, sphere_steps: float, attempt: int) -> int:
        config = self.campaign.config
        cluster = config["cluster"]
        return cost.runtime_minutes(
            sphere_steps,
            threads=config["simulation"]["threads"],
            attempt=attempt,
            rate=cluster["sphere_steps_per_second"],
            margin=cluster["runtime_margin"],
        )

    def run_runtime_minutes(self, run_id: str, attempt: int) -> int:
        """Wall-time request of a run on a cluster (see :mod:`analysis.campaign.cost`)."""
        return self._runtime_minutes(cost.run_sphere_steps(self.campaign.runs[run_id]), attempt)

    def run_memory_mb(self, run_id: str, attempt: int) -> int:
        """Memory request of a run."""
        return cost.memory_mb(cost.run_spheres(self.campaign.runs[run_id]), attempt=attempt)

    def bed_runtime_minutes(self, bed_id: str, attempt: int) -> int:
        """Wall-time request of a bed's settling on a cluster."""
        return self._runtime_minutes(cost.bed_sphere_steps(self.campaign.beds[bed_id]), attempt)

    def bed_memory_mb(self, bed_id: str, attempt: int) -> int:
        """Memory request of a bed's settling."""
        bed = self.campaign.beds[bed_id]
        return cost.memory_mb(generated_sphere_count(bed["bed"], bed["material"]["clumps"]), attempt=attempt)
