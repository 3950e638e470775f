"""Campaigns (ROS-free): the experiment runner of chapter 3 and what is built on it: suites, trials, trials.csv, analysis, figures, report.

A suite (config/experiments/<name>.yaml) lists simulations (sim1..sim4 in the thesis), each with an
input schedule, an SC profile and, per world, its architectures; every combination runs for each
goal and error index. A trial is one `roslaunch hybrid_sa sim.launch ...` in its own ROS master
(`roslaunch -p PORT`); workers run them in parallel. Results go under results/<suite>/:
trials.csv (one row a trial, in suite order, so the same suite gives the same file), series/
(per-trial time series and results from the trial supervisor), logs/, bags/ (optional),
figures/ and report.md. Analysis and figures read only trials.csv and series/.

Provenance (hybrid_sa.protocol.provenance): a run has one record (code, config files, launch, versions) in
provenance/<id>.json; each row's `provenance` column names it, and the trial's series JSON (and a
recorded bag's <stem>.provenance.json) holds it whole. A rerun resumes only where the finished rows
have the run's provenance, otherwise it stops before running anything and names what changed;
--fresh moves the old results to results/<suite>.<date>/, --allow-mixed resumes anyway, noted in
provenance/mixed.json. report.md states the provenance in its header; with rows of several, every
table and figure says which it mixes. A trials.csv without the column (an older version) is refused.

Statistics: times are min-max normalised per (sim, world, goal) across architectures (thesis 3.5,
Fig. 3.18); two architectures are compared on the trials both ran (same sim, world, goal, error)
with the Wilcoxon signed-rank test (scipy.stats.wilcoxon, two-sided): the trials are paired, and
times cut at the 20 s limit are far from normal.

Modules: campaign (the base of every campaign: results folder, --fresh/--allow-mixed, provenance check, rows
CSV, exit codes), suite (suites, Trial, --only), results (trials.csv, its provenance), runner (roslaunch per
batch, ports, run_suite), analysis (statistics), figures, report (report.md, analyse), run_experiments (the
command line); built on them: sweep, sensitivity, calibration, study, engine_check, publish and the suites'
own reports (passages_report, volumetric_report, dynamic_report).
The thesis's findings and the values it does not give are data: config/experiments/
thesis_findings.yaml (hybrid_sa.campaigns.findings).
"""
