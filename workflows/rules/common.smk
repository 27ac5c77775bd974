# Helpers shared by every rule: config validation and expansion, input functions, constraints.
# The project's modules are imported as modules only: a bare name imported here becomes a
# Snakefile global and can shadow Snakemake's own (`Resources` does).
from snakemake.exceptions import WorkflowError

from analysis.campaign import expand as campaign_module
from analysis.campaign import config as config_module
from analysis.report import figures as figures_module
from analysis.campaign import resources as resources_module

# A campaign is its own config file plus the schema's defaults; the default campaign only
# when none is given. The file is read by the same reader as the tools', not Snakemake's
# (which would also merge `--config` overrides the tools never see), and put in `config`
# in place, so that the jobs' scripts are given it.
try:
    _file = config_module.campaign_file(
        workflow.overwrite_configfiles, overrides=workflow.config_settings.config
    )
    config.clear()
    config.update(config_module.read_config_file(_file))
    CAMPAIGN = campaign_module.expand(config_module.validate(config))
except config_module.ConfigError as error:
    raise WorkflowError(f"Invalid campaign config: {error}") from None

RESULTS = CAMPAIGN.results
RUN_IDS = list(CAMPAIGN.runs)
BED_IDS = list(CAMPAIGN.beds)
RESOURCES = resources_module.Resources(CAMPAIGN)
# Every figure in every configured format; one format of each (svg, else png, else pdf) is
# flagged for Snakemake's own report (`snakemake --report`, `make report-archive`), with its
# caption from workflows/report/.
def in_report(path, caption, category, **labels):
    """``path`` flagged for Snakemake's report, captioned by ``workflows/report/<caption>.rst``."""
    return report(path, caption=f"../report/{caption}.rst", category=category, labels=labels or None)


_FORMATS = CAMPAIGN.config["report"]["figure_formats"]
_SHOWN = next(fmt for fmt in ("svg", "png", "pdf") if fmt in _FORMATS)
REPORT_FIGURES = [
    in_report(path, name, "Scaling-law test") if fmt == _SHOWN else path
    for name in figures_module.CAMPAIGN_FIGURES
    for fmt in _FORMATS
    for path in [f"{RESULTS}/report/figures/{name}.{fmt}"]
]


# The id grammar of analysis.campaign.expand (set names are [A-Za-z0-9-]+), not the list of ids:
# an alternation of 10,000 ids made every wildcard substitution slow (dry runs took minutes).
wildcard_constraints:
    run_id=campaign_module.RUN_ID_PATTERN,
    bed_id=campaign_module.BED_ID_PATTERN,


def bed_spec(wildcards):
    return CAMPAIGN.beds[wildcards.bed_id]


def run_spec(wildcards):
    return CAMPAIGN.runs[wildcards.run_id]


def run_bed(wildcards):
    bed_id = CAMPAIGN.runs[wildcards.run_id]["bed_id"]
    return {
        "bed": f"{RESULTS}/beds/{bed_id}/bed.yade.gz",
        "meta": f"{RESULTS}/beds/{bed_id}/bed.json",
    }


def run_priority(wildcards):
    """Longest runs first (simulated time grows as sqrt(l/g)), so no core idles at the end."""
    return RESOURCES.run_priority(wildcards.run_id)


def bed_priority(wildcards):
    return RESOURCES.bed_priority(wildcards.bed_id)


def run_runtime(wildcards, attempt):
    return RESOURCES.run_runtime_minutes(wildcards.run_id, attempt)


def run_memory(wildcards, attempt):
    return RESOURCES.run_memory_mb(wildcards.run_id, attempt)


def bed_runtime(wildcards, attempt):
    return RESOURCES.bed_runtime_minutes(wildcards.bed_id, attempt)


def bed_memory(wildcards, attempt):
    return RESOURCES.bed_memory_mb(wildcards.bed_id, attempt)


def yade_threads(wildcards):
    return CAMPAIGN.config["simulation"]["threads"]


def run_table_rows(wildcards):
    return CAMPAIGN.run_rows()


def report_options(wildcards):
    return CAMPAIGN.config["report"]


def run_field_specs(wildcards):
    # What fields.nc needs of each run's parameters: its grid, gravity, grain density, the
    # vehicle's spin and radius (the flow's speed scale) and the bed's layers.
    return {
        run_id: {
            "fields": run["fields"],
            "gravity": run["gravity"],
            "material": {"grain": {"density": run["material"]["grain"]["density"]}},
            "vehicle": {k: v for k, v in run["vehicle"].items() if k in ("omega", "diameter", "r_outer")},
            "bed": run["bed"],
        }
        for run_id, run in CAMPAIGN.runs.items()
    }


def campaign_provenance(wildcards):
    return {
        "campaign": CAMPAIGN.name,
        "config_hash": config_module.config_hash(CAMPAIGN.config),
        "campaign_config": config_module.canonical_json(CAMPAIGN.config),
        "material": CAMPAIGN.config["material"]["name"],
        "material_source": CAMPAIGN.config["material"]["source"],
    }
