"""``python -m workflows.describe name|check|runs|cost CONFIG``: a campaign or study config, before it runs.

``name`` prints the campaign name (its results go to ``results/<name>/``),
``check`` validates and expands it and prints how many beds and runs it has (and a note
where it falls outside a range a convergence study found converged),
``runs`` lists its run ids, ``cost`` what it would cost (the cost model's upper
bounds, :mod:`analysis.campaign.cost`): the same config reading and expansion as the
workflow's, so the two always agree. A study config (one naming a ``study``,
:mod:`analysis.studies.config`) is described rung by rung, its cost with the study's total.
"""

from __future__ import annotations

import sys

from analysis.campaign import cost
from analysis.campaign.config import ConfigError, read_config_file
from analysis.campaign.converged_ranges import convergence_notes
from analysis.campaign.expand import Campaign, load
from analysis.studies.config import Study, is_study, load_study

COMMANDS = ("name", "check", "runs", "cost")


def core_hours(campaign: Campaign) -> float:
    """Upper bound of a campaign's core-hours (beds and runs) at its cluster throughput."""
    rate = campaign.config["cluster"]["sphere_steps_per_second"]
    work = sum(cost.run_sphere_steps(run) for run in campaign.runs.values())
    work += sum(cost.bed_sphere_steps(bed) for bed in campaign.beds.values())
    return work / rate / 3600


def cost_lines(campaign: Campaign) -> list[str]:
    """Spheres, sphere-steps and core-hours of a campaign's beds and runs, at its cluster throughput."""
    rate = campaign.config["cluster"]["sphere_steps_per_second"]
    runs = [cost.run_sphere_steps(run) for run in campaign.runs.values()]
    beds = [cost.bed_sphere_steps(bed) for bed in campaign.beds.values()]
    spheres = max(cost.run_spheres(run) for run in campaign.runs.values())
    return [
        f"runs        {len(runs)}, up to {spheres:.3g} spheres, {sum(runs):.3g} sphere-steps at most",
        f"beds        {len(beds)}, {sum(beds):.3g} sphere-steps at most",
        f"core-hours  {core_hours(campaign):.3g} at most, at {rate:.3g} sphere-steps/s a core "
        "(cluster.sphere_steps_per_second)",
    ]


def study_lines(command: str, study: Study) -> list[str]:
    """``describe``'s answer for a study: the question asked of each rung, then the study's."""
    if command == "name":
        return [study.name]
    if command == "runs":
        return [f"{rung.name}/{run_id}" for rung in study.rungs for run_id in rung.campaign.runs]
    lines = []
    for rung in study.rungs:
        campaign = rung.campaign
        if command == "check":
            lines.append(f"{rung.name}: {len(campaign.beds)} beds, {len(campaign.runs)} runs")
        else:
            lines += [f"{rung.name}:", *(f"  {line}" for line in cost_lines(campaign))]
    if command == "cost":
        lines.append(f"study core-hours  {sum(core_hours(r.campaign) for r in study.rungs):.3g} at most")
    return lines


def main(argv: list[str] | None = None) -> int:
    """Print what was asked of the config; exit 2 naming the key on a bad one."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2 or argv[0] not in COMMANDS:
        print(f"usage: python -m workflows.describe {'|'.join(COMMANDS)} CONFIG", file=sys.stderr)
        return 2
    try:
        if is_study(read_config_file(argv[1])):
            print("\n".join(study_lines(argv[0], load_study(argv[1]))))
            return 0
        campaign = load(argv[1])
    except ConfigError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if argv[0] == "name":
        print(campaign.name)
    elif argv[0] == "check":
        print(f"{argv[1]}: campaign {campaign.name}: {len(campaign.beds)} beds, {len(campaign.runs)} runs")
        for note in convergence_notes(campaign.config, campaign.sets):
            print(f"note: {note}")
    elif argv[0] == "cost":
        print("\n".join(cost_lines(campaign)))
    else:
        for run_id in campaign.runs:
            print(run_id)
    return 0


if __name__ == "__main__":
    sys.exit(main())
