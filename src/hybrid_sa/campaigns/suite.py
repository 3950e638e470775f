"""Suites and their trials: config/experiments/<name>.yaml expanded into Trial records, and --only.
A suite that names no file, a trial argument its launch does not declare, an --only key or value that
matches no trial: SuiteError, before anything runs."""

import glob
import os
from dataclasses import dataclass

from hybrid_sa.protocol.arguments import (
    DEFAULT_LAUNCH,
    launch_arguments,
    launch_file,
    nearest,
    unknown_launch_arguments,
)
from hybrid_sa.protocol.params import config_path, load_yaml
from hybrid_sa.protocol.world import world_stem

ARCH_ORDER = ("none", "sc", "direct", "hybrid", "hybrid_goal")  # hybrid_goal: issue 18 (hybrid_sa.control.goal_aware)


class SuiteError(ValueError):
    """A suite or a selection that must not run; the message names the problem and what is valid."""


@dataclass(frozen=True)
class Trial:
    """One trial of a suite: what sim.launch is given."""

    sim: str
    world: str
    arch: str
    input: str
    goal: str
    error_index: int
    sc_profile: str
    launch_extra: tuple = ()  # ((name, value), ...): the suite's / experiment's launch_args

    @property
    def trial_id(self):
        """File-safe unique name, e.g. sim1-sim1_central-hybrid-box0-e+1 (a world given as a path: its stem)."""
        return "%s-%s-%s-%s-e%+d" % (self.sim, world_stem(self.world), self.arch, self.goal, self.error_index)

    def launch_args(self):
        """sim.launch arguments of this trial."""
        return [
            "arch:=" + self.arch,
            "world:=" + self.world,
            "input:=" + self.input,
            "goal:=" + self.goal,
            "error:=%d" % self.error_index,
            "sc_profile:=" + self.sc_profile,
        ] + ["%s:=%s" % kv for kv in self.launch_extra]


def suite_path(name):
    """config/experiments/<name>.yaml, or name itself when it is a path to a YAML file."""
    return name if name.endswith((".yaml", ".yml")) else config_path("experiments", name + ".yaml")


def config_names(key="experiments"):
    """Names under config/experiments/ of the YAML files with `key` (experiments: suites; parameters: sweeps)."""
    paths = sorted(glob.glob(config_path("experiments", "*.yaml")))
    return [os.path.splitext(os.path.basename(p))[0] for p in paths if key in (load_yaml(p) or {})]


def load_suite(name):
    """A suite as a dict with its `name` (the file stem unless set) and its expanded `trials`; SuiteError
    for no such suite, a file that is no suite, or a launch argument the suite's launch does not declare."""
    path = suite_path(name)
    if not os.path.exists(path):
        if path != name:
            raise SuiteError(
                "no suite %r (%s); suites: %s, or a YAML path"
                % (name, nearest(name, config_names()), ", ".join(config_names()))
            )
        raise SuiteError("no suite file %s" % path)
    suite = load_yaml(path)
    if not isinstance(suite, dict) or "experiments" not in suite:
        raise SuiteError(
            "%s is not a suite (no `experiments`)%s"
            % (
                path,
                "; it is a sweep spec: run_experiments sweep %s" % name
                if isinstance(suite, dict) and "parameters" in suite
                else "",
            )
        )
    suite.setdefault("name", os.path.splitext(os.path.basename(path))[0])
    suite["path"] = os.path.abspath(path)
    try:
        suite["trials"] = expand_trials(suite)
    except (KeyError, TypeError, AttributeError) as e:  # a missing or misshapen entry: say which
        raise SuiteError(
            "suite %s: an experiment lacks or misshapes %s (each: sim, input, worlds {world: "
            "[architectures]}; optional goals, errors, sc_profile, launch_args)" % (suite["name"], e)
        ) from None
    launch = tuple(suite.get("launch") or DEFAULT_LAUNCH)
    own = launch_file(launch)
    if own and os.path.exists(own):  # another package's launch: checked by the runner's --launch check
        problem = launch_problem(suite["trials"], launch_arguments(own), " ".join(launch))
        if problem:
            raise SuiteError("suite %s: %s" % (suite["name"], problem))
    return suite


def launch_problem(trials, declared, launch):
    """The arguments the trials are given (Trial.launch_args: the suite's launch_args too) that the launch
    does not declare (roslaunch would ignore them: the trial would run the launch's default), or None."""
    names = sorted({a.split(":=")[0] for t in trials for a in t.launch_args()})
    return unknown_launch_arguments(names, declared, launch)


def launch_extra(suite, exp):
    """The experiment's launch_args over the suite's, as sorted (name, value) pairs (booleans lower case)."""
    args = dict(suite.get("launch_args") or {}, **(exp.get("launch_args") or {}))
    return tuple(sorted((k, str(v).lower() if isinstance(v, bool) else str(v)) for k, v in args.items()))


def ablations(suite):
    """{sim: the sim it is an ablation of} for the suite's experiments with ablation_of."""
    return {exp["sim"]: exp["ablation_of"] for exp in suite.get("experiments", []) if exp.get("ablation_of")}


def expand_trials(suite):
    """The suite's trials in a fixed order: sims, worlds, architectures, goals, error indices."""
    trials = []
    for exp in suite["experiments"]:
        goals = exp.get("goals", suite.get("goals", ["box0", "box1"]))
        errors = exp.get("errors", suite.get("errors", [-2, -1, 0, 1, 2]))
        extra = launch_extra(suite, exp)
        for world, archs in exp["worlds"].items():
            for arch in archs:
                if arch not in ARCH_ORDER:
                    raise SuiteError(
                        "suite %s, %s/%s: unknown architecture %r (one of %s)"
                        % (suite.get("name"), exp["sim"], world, arch, ", ".join(ARCH_ORDER))
                    )
                for goal in goals:
                    for i in errors:
                        trials.append(
                            Trial(
                                exp["sim"],
                                world,
                                arch,
                                exp["input"],
                                goal,
                                int(i),
                                exp.get("sc_profile", "not_attracted"),
                                extra,
                            )
                        )
    ids = [t.trial_id for t in trials]
    if len(set(ids)) != len(ids):
        raise SuiteError("suite %s lists a trial twice" % suite.get("name"))
    return trials


def parse_only(specs):
    """--only key=v1,v2 ... -> {key: {v1, v2}}; keys are Trial fields or trial_id (a substring)."""
    fields = set(Trial.__dataclass_fields__) | {"trial_id"}
    out = {}
    for spec in specs or []:
        key, sep, values = spec.partition("=")
        if not sep:
            raise SuiteError(
                "--only %r: expected key=value[,value] with key one of %s" % (spec, ", ".join(sorted(fields)))
            )
        if key not in fields:
            raise SuiteError("--only %r: no key %r (%s)" % (spec, key, nearest(key, fields)))
        out.setdefault(key, set()).update(values.split(","))
    return out


def only_problems(trials, only):
    """--only values that match no trial (a misspelling would select nothing, or less than meant), with
    the nearest values the trials have."""
    out = []
    for key, values in sorted(only.items()):
        have = {str(getattr(t, key)) for t in trials}
        for v in sorted(values):
            if key == "trial_id":
                if not any(v in h for h in have):
                    out.append("trial_id=%s: no trial id contains %r (--list shows them)" % (v, v))
            elif v not in have:
                out.append("%s=%s matches no trial (%s)" % (key, v, nearest(v, have)))
    return out


def select(trials, only):
    """Trials matching every --only key (any of its values; trial_id matches by substring)."""

    def keep(t):
        for key, values in only.items():
            if key == "trial_id":
                if not any(v in t.trial_id for v in values):
                    return False
            elif str(getattr(t, key)) not in values:
                return False
        return True

    return [t for t in trials if keep(t)]
