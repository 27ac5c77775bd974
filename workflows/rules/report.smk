# Scaling-law predictions against measurements, then the HTML report.


rule errors:
    input:
        summary=f"{RESULTS}/summary.nc",
    output:
        netcdf=f"{RESULTS}/errors.nc",
        csv=f"{RESULTS}/errors.csv",
    params:
        options=report_options,
    log:
        f"{RESULTS}/logs/errors.log",
    script:
        "../scripts/errors.py"


rule report:
    input:
        summary=f"{RESULTS}/summary.nc",
        timeseries=f"{RESULTS}/timeseries.nc",
        errors=f"{RESULTS}/errors.nc",
    output:
        html=f"{RESULTS}/report/index.html",
        runs_html=f"{RESULTS}/report/runs.html",
        figures=REPORT_FIGURES,
        run_figures=expand(f"{RESULTS}/report/figures/runs/{{run_id}}.png", run_id=RUN_IDS),
    params:
        options=report_options,
    log:
        f"{RESULTS}/logs/report.log",
    script:
        "../scripts/report.py"


rule fields_report:
    input:
        fields=f"{RESULTS}/fields.nc",
        summary=f"{RESULTS}/summary.nc",
    output:
        html=f"{RESULTS}/report/fields.html",
    params:
        options=report_options,
    log:
        f"{RESULTS}/logs/fields_report.log",
    script:
        "../scripts/fields_report.py"
