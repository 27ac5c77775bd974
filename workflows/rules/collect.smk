# The run table, then every run's summary and series gathered into netCDF datasets.


rule run_table:
    output:
        f"{RESULTS}/campaign/runs.csv",
    params:
        rows=run_table_rows,
    log:
        f"{RESULTS}/logs/run_table.log",
    script:
        "../scripts/run_table.py"


rule collect:
    input:
        table=f"{RESULTS}/campaign/runs.csv",
        summaries=expand(f"{RESULTS}/runs/{{run_id}}/summary.json", run_id=RUN_IDS),
        series=expand(f"{RESULTS}/runs/{{run_id}}/timeseries.csv", run_id=RUN_IDS),
        beds=expand(f"{RESULTS}/beds/{{bed_id}}/bed.json", bed_id=BED_IDS),
    output:
        summary=f"{RESULTS}/summary.nc",
        timeseries=f"{RESULTS}/timeseries.nc",
    params:
        provenance=campaign_provenance,
    log:
        f"{RESULTS}/logs/collect.log",
    script:
        "../scripts/collect.py"


rule collect_fields:
    input:
        table=f"{RESULTS}/campaign/runs.csv",
        summaries=expand(f"{RESULTS}/runs/{{run_id}}/summary.json", run_id=RUN_IDS),
        fields=expand(f"{RESULTS}/runs/{{run_id}}/fields.npz", run_id=RUN_IDS),
    output:
        f"{RESULTS}/fields.nc",
    params:
        specs=run_field_specs,
        provenance=campaign_provenance,
    log:
        f"{RESULTS}/logs/collect_fields.log",
    script:
        "../scripts/collect_fields.py"
