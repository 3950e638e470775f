"""The two engines side by side (issue 28): ticks per second per worker against the compute floor, the
in-process reset between trials, and the `thesis` suite's wall time with --jobs 2 on each engine.

The floor is measured in the same run: one in-process trial with its core calls timed (the simulator's
tick, SharedControl.step, the CA's sampler, the blend's eq. 2.29-2.32, the simulated user's command); the
floor per tick is the sum of their medians. The engines' rows then time the same trial without the
timers: in-process (every tick's stages, messages and checks) and on the graph (the supervisor's ticking
wall time over its ticks). Targets are ratios (machines differ), the figures are per tick in ms; the
target column says what was reached. HYBRID_SA_BENCH_SUITE=0 leaves the suite rows out (they take
about 10 minutes).
"""

import functools
import os
import statistics
import tempfile
import time

from hybrid_sa.campaigns import runner
from hybrid_sa.campaigns.suite import Trial, load_suite

TRIAL = [
    "arch:=hybrid",
    "world:=sim3",
    "input:=sim_periodic",
    "goal:=box1",
    "error:=1",
    "obstacles:=ghost",
    "ca_planar:=true",
    "start_z:=0.04",
]  # thesis sim3, Hybrid: every stage of the chain works
RESET_TRIALS = "box0:-1 box1:0 box0:1 box1:2"
measured = {}


def _timed(samples, fn):
    @functools.wraps(fn)
    def timed(*args, **kwargs):
        start = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            samples.append(time.perf_counter() - start)

    return timed


def _trials(out, extra=()):
    from hybrid_sa.ros import inproc

    trials = inproc.Trials(TRIAL + ["results:=" + out] + list(extra))
    if trials.perceive():
        raise RuntimeError("perception failed in the benchmark's world")
    trials.sim.begin(True)
    return trials


def floor():
    """The floor's stages of one trial, timed at each call: {stage: [s]}."""
    from hybrid_sa.ros import blend

    stages = {k: [] for k in ("simulator tick", "SC", "CA", "blend", "user")}
    with tempfile.TemporaryDirectory() as out:
        trials = _trials(out)
        sim = trials.sim.sim
        sim.tick = _timed(stages["simulator tick"], sim.tick)
        trials.user.user.step = _timed(stages["user"], trials.user.user.step)
        saved = {n: getattr(blend, n) for n in ("intervention_angle", "ca_weight", "blend")}
        blend_samples = []
        for name, fn in saved.items():
            setattr(blend, name, _timed(blend_samples, fn))
        trials.ca.sampler.evaluate = _timed(stages["CA"], trials.ca.sampler.evaluate)
        trials.sc.shared.step = _timed(stages["SC"], trials.sc.shared.step)  # one SharedControl per trial
        try:
            while not trials.tick():
                pass
        finally:
            for name, fn in saved.items():
                setattr(blend, name, fn)
            trials.close()
        stages["blend"] = [sum(blend_samples[i : i + 3]) for i in range(0, len(blend_samples) - 2, 3)]
    measured["floor"] = {k: statistics.median(v) for k, v in stages.items() if v}
    return [sum(measured["floor"].values())]


def inproc_ticks():
    """Per-tick wall times of the same trial in-process."""
    with tempfile.TemporaryDirectory() as out:
        trials = _trials(out)
        samples = []
        try:
            ended = False
            while not ended:
                start = time.perf_counter()
                ended = trials.tick()
                samples.append(time.perf_counter() - start)
        finally:
            trials.close()
    measured["inproc"] = len(samples) / sum(samples)
    return samples


def resets():
    """The in-process reset between trials of one launch (world reloaded, users and belief reset)."""
    with tempfile.TemporaryDirectory() as out:
        trials = _trials(out, ["trials:=" + RESET_TRIALS])
        samples = []
        try:
            for _ in range(len(RESET_TRIALS.split()) - 1):
                while not trials.tick():
                    pass
                trials.supervisor.finish(None)
                start = time.perf_counter()
                trials.next_trial()
                samples.append(time.perf_counter() - start)
        finally:
            trials.close()
    return samples


def graph_ticks():
    """The same trial through sim.launch: the supervisor's ticking wall time per tick (one sample)."""
    trial = Trial(
        "sim3",
        "sim3",
        "hybrid",
        "sim_periodic",
        "box1",
        1,
        "not_attracted",
        (("ca_planar", "true"), ("obstacles", "ghost"), ("start_z", "0.04")),
    )
    with tempfile.TemporaryDirectory() as out:
        ((row, timing),) = runner.run_trials([trial], out, wall_timeout=120)
    if row["status"] != "ok":
        raise RuntimeError("the graph's trial did not run: %s" % row["reason"])
    measured["graph"] = (timing["ticks"] - 1) / timing["ticking_wall_s"]
    return [timing["ticking_wall_s"] / (timing["ticks"] - 1)]


def suite_wall(engine):
    def run():
        with tempfile.TemporaryDirectory() as out:
            start = time.monotonic()
            rows, _ = runner.run_suite(load_suite("thesis"), out, jobs=2, progress=False, engine=engine)
            wall = time.monotonic() - start
        if any(r["status"] != "ok" for r in rows):
            raise RuntimeError(
                "thesis on %s: %d trial(s) did not run" % (engine, sum(r["status"] != "ok" for r in rows))
            )
        measured["suite " + engine] = wall
        return [wall]

    return run


def _floor_target():
    f = measured.get("floor")
    if not f:
        return "sum of the stage medians"
    return "sum of the medians: " + ", ".join("%s %.3f" % (k, v * 1e3) for k, v in f.items()) + " ms"


def _inproc_target():
    floor_rate = 1.0 / sum(measured["floor"].values()) if measured.get("floor") else None
    rate, graph = measured.get("inproc"), measured.get("graph")
    if rate is None or floor_rate is None:
        return ">= 80 % of the floor's ticks/s, >= 4x the graph's"
    text = ">= 80 %% of the floor's ticks/s, >= 4x the graph's: %.0f ticks/s = %.0f %% of the floor's %.0f" % (
        rate,
        100 * rate / floor_rate,
        floor_rate,
    )
    return text + (", %.1fx the graph's %.0f" % (rate / graph, graph) if graph else "")


def _suite_target():
    g, i = measured.get("suite graph"), measured.get("suite inproc")
    text = "in-process >= 5x faster than the graph"
    return text + (": %.1fx (graph %.0f s, inproc %.0f s)" % (g / i, g, i) if g and i else "")


def benchmarks():
    yield ("engines: compute floor per tick (thesis sim3 Hybrid)", _floor_target, floor, 0)
    yield ("engines: in-process tick, one worker (same trial)", _inproc_target, inproc_ticks, 0)
    yield (
        "engines: graph tick, one worker (same trial, ticking wall / ticks)",
        lambda: "reference: %.0f ticks/s" % measured["graph"] if "graph" in measured else "reference",
        graph_ticks,
        0,
    )
    yield ("engines: in-process reset between trials (world reload)", "<= 100 ms", resets, 0)
    if os.environ.get("HYBRID_SA_BENCH_SUITE", "1") != "0":
        yield ("engines: thesis suite (180 trials), --jobs 2, graph", "reference", suite_wall("graph"), 0)
        yield ("engines: thesis suite (180 trials), --jobs 2, in-process", _suite_target, suite_wall("inproc"), 0)
