"""Perception before the first tick (issue 30): a trial whose perception failed did not run.

The simulator publishes the first camera frames with the arm parked and ticks only once every
node's readiness topic has published (ur_control.yaml wait_for: the goal detector's goals, the OctoMap's
projected map, the CA's costmap, the SC's belief) and the tick answerers are connected. Sim time
stands still meanwhile, so the limit in sim time is zero: no tick, no sim time, no trial before
perception is in. The limit in wall time is ur_control.yaml's wait_timeout (60 s: from the supervisor's
start to the first tick, first frame, map and goals included, took 2.9 s wall measured, arch none in
sim1_central on two shared cores; twenty times that leaves room for parallel launches on a loaded
machine without waiting long for one that will never see its goals). Past it, the trial did not
run: its reason names what is missing, the supervisor writes it as the trial's outcome (never a
time-out or a failure of an architecture: experiments.results counts only finished reasons), run_sim
exits non-zero and the runner writes an error row and retries it once.
"""

DID_NOT_RUN = "did not run"  # the start of every such reason (trial outcome, trials.csv `reason`)

# What a missing readiness topic means (sim.launch's wait_for); others are named as they are.
MEANING = {
    "/goals": "no goal detected (the goal detector's log names the tags it missed, or it never had the "
    "camera's transform)",
    "/octomap/projected_map": "the map was not built (no cloud, or no camera transform)",
    "/ca/costmap": "the CA has no costmap (no map, or not every goal's clear square)",
    "/sc/belief": "the SC has no belief (no goals)",
}


def not_run_reason(missing, wall_limit):
    """The outcome of a trial that never got its perception: DID_NOT_RUN, the limits, what is missing."""
    return "%s: perception not ready within %.0f s wall (0 s sim: no tick before it): %s" % (
        DID_NOT_RUN,
        wall_limit,
        "; ".join("%s: %s" % (m, MEANING[m]) if m in MEANING else m for m in missing),
    )
