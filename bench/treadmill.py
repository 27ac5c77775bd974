"""``make bench-treadmill``: what a treadmill bed costs per turn against a fixed bed, and that it stays flat.

Runs the default campaign's first two sets at its lowest speed on a treadmill
bed (windows of tiles, ``bed.mode: treadmill``) for ``--turns`` turns, in
``bench/out-treadmill/``, and prints: the window's sphere count (constant), the
DEM steps per second between successive tile moves (they must not fall with
distance), the run's peak memory, and the sphere-steps per turn of the
treadmill against those of the fixed bed a 2-turn window after a 1-turn
transient would need (its length from the distance this run drove per turn).
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import yaml

from analysis import clearance
from analysis.campaign import derive_sets, expand
from analysis.clumps import generated_sphere_count, mean_grain_size
from analysis.config import DEFAULT_CONFIG_PATH, load_config, validate
from analysis.series_io import read_series

ROOT = Path(__file__).resolve().parents[1]


def treadmill_config(base: dict, *, tile_grains: float, tiles: int, turns: float) -> dict:
    """The first two sets of ``base`` at its lowest speed on a treadmill of ``tiles`` tiles."""
    config = copy.deepcopy(base)
    grain = mean_grain_size(config["material"]["clumps"])
    tile = round(tile_grains * grain, 4)
    config.update(campaign="bench-treadmill", rpm=[min(config["rpm"])], seeds=1)
    config["vehicle"]["sets"] = config["vehicle"]["sets"][:2]  # a campaign has a scaled set too
    config["bed"].update(mode="treadmill", tile_length=tile, length=tiles * tile)
    config["simulation"].update(drive={"turns": turns}, steady_start={"turns": min(0.5, turns / 2)})
    config["simulation"]["early_stop"]["enabled"] = False
    return validate(config)


def main(argv: list[str] | None = None) -> int:
    """Run the treadmill benchmark and print its figures."""
    parser = argparse.ArgumentParser(prog="make bench-treadmill")
    parser.add_argument("--configfile", default=str(DEFAULT_CONFIG_PATH))
    parser.add_argument("--turns", type=float, default=1.0)
    parser.add_argument("--tile-grains", type=float, default=6.5, help="tile length in mean grain sizes")
    parser.add_argument("--tiles", type=int, default=7, help="window length in tiles (its clearances)")
    args = parser.parse_args(argv)
    config = treadmill_config(
        load_config(args.configfile), tile_grains=args.tile_grains, tiles=args.tiles, turns=args.turns
    )
    workdir = ROOT / "bench" / "out-treadmill"
    shutil.rmtree(workdir, ignore_errors=True)
    workdir.mkdir(parents=True)
    configfile = workdir / "treadmill.yaml"
    configfile.write_text(yaml.safe_dump(config, sort_keys=False))
    snakemake = Path(sys.executable).with_name("snakemake")
    started = time.time()
    subprocess.run(
        [str(snakemake), "-s", str(ROOT / "Snakefile"), "--directory", str(workdir)]
        + ["--configfile", str(configfile), "--cores", "2", "--quiet"],
        check=True,
    )
    wall = time.time() - started
    campaign = expand(config)
    run_id = next(iter(campaign.runs))  # the reference set's
    results = workdir / campaign.results
    summary = json.loads((results / "runs" / run_id / "summary.json").read_text())
    rss = float(pd.read_csv(results / "benchmarks" / "runs" / f"{run_id}.tsv", sep="\t")["max_rss"].max())
    moves = summary["treadmill_moves"]
    rates = [(b[0] - a[0]) / (b[1] - a[1]) for a, b in zip(moves[:-1], moves[1:], strict=True) if b[1] > a[1]]
    bed = config["bed"]
    series = read_series(results / "runs" / run_id / "timeseries.csv")
    turns = campaign.runs[run_id]["vehicle"]["omega"] * summary["drive_time"] / (2 * math.pi)
    per_turn = float(series["x"].iloc[-1] - series["x"].iloc[0]) / turns
    # The fixed bed with the same clearances: its drive between them after a 1-turn transient.
    footprint = derive_sets(config)[0]["footprint"]
    start = clearance.track({**bed, "mode": "fixed"}, footprint).start_x
    fixed_length = 3 * per_turn + 2 * start
    fixed_bed = {**bed, "mode": "fixed", "length": fixed_length}
    clumps = config["material"]["clumps"]
    fixed_spheres = generated_sphere_count(fixed_bed, clumps) / bed["overfill"]
    lines = [
        f"treadmill window              {args.tiles} tiles of {bed['tile_length']} m = "
        f"{bed['length']:.3g} m, {summary['spheres']} spheres throughout",
        f"drove                         {summary['treadmill_tiles_moved']} tiles moved in {turns:.2f} turns "
        f"({per_turn:.3f} m per turn), wall {wall:.0f} s",
        "DEM steps/s between moves     " + ", ".join(f"{r:.0f}" for r in rates),
        f"peak memory of the run        {rss:.0f} MB",
        f"fixed bed, 2-turn window      {fixed_length:.2f} m long after a 1-turn transient, about "
        f"{fixed_spheres:.0f} spheres",
        f"sphere-steps per turn         fixed / treadmill = {fixed_spheres / summary['spheres']:.1f} "
        "(walls mode; equal effective samples per turn assumed, to be checked against a fixed bed)",
    ]
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
