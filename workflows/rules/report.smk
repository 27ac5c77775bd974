# Scaling-law predictions against measurements, then the HTML report.


rule errors:
    input:
        summary=f"{RESULTS}/summary.nc",
    output:
        netcdf=f"{RESULTS}/errors.nc",
        csv=in_report(f"{RESULTS}/errors.csv", "errors", "Scaling-law test"),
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
        html=in_report(f"{RESULTS}/report/index.html", "project_page", "Project pages"),
        runs_html=f"{RESULTS}/report/runs.html",
        figures=REPORT_FIGURES,
        run_figures=[
            in_report(f"{RESULTS}/report/figures/runs/{run_id}.png", "run_series", "Runs", run=run_id)
            for run_id in RUN_IDS
        ],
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
        html=in_report(f"{RESULTS}/report/fields.html", "fields_page", "Project pages"),
    params:
        options=report_options,
    log:
        f"{RESULTS}/logs/fields_report.log",
    script:
        "../scripts/fields_report.py"
