"""Suites and their trials: config/experiments/<name>.yaml expanded into Trial records, and --only."""
import os
from dataclasses import dataclass

from hybrid_sa.findings import LABELS as ARCH_LABELS
from hybrid_sa.params import config_path, load_yaml
from hybrid_sa.world import world_stem

ARCH_ORDER = ("none", "sc", "direct", "hybrid", "hybrid_goal")   # hybrid_goal: issue 18 (hybrid_sa.goal_aware)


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
    launch_extra: tuple = ()   # ((name, value), ...): the suite's / experiment's launch_args

    @property
    def trial_id(self):
        """File-safe unique name, e.g. sim1-sim1_central-hybrid-box0-e+1 (a world given as a path: its stem)."""
        return "%s-%s-%s-%s-e%+d" % (self.sim, world_stem(self.world), self.arch, self.goal, self.error_index)

    def launch_args(self):
        """sim.launch arguments of this trial."""
        return ["arch:=" + self.arch, "world:=" + self.world, "input:=" + self.input, "goal:=" + self.goal,
                "error:=%d" % self.error_index, "sc_profile:=" + self.sc_profile] + [
                    "%s:=%s" % kv for kv in self.launch_extra]


def suite_path(name):
    """config/experiments/<name>.yaml, or name itself when it is a path to a YAML file."""
    return name if name.endswith((".yaml", ".yml")) else config_path("experiments", name + ".yaml")


def load_suite(name):
    """A suite as a dict with its `name` (the file stem unless set) and its expanded `trials`."""
    path = suite_path(name)
    suite = load_yaml(path)
    suite.setdefault("name", os.path.splitext(os.path.basename(path))[0])
    suite["path"] = os.path.abspath(path)
    suite["trials"] = expand_trials(suite)
    return suite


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
                    raise ValueError("suite %s, %s/%s: unknown architecture %r (one of %s)"
                                     % (suite.get("name"), exp["sim"], world, arch, ", ".join(ARCH_ORDER)))
                for goal in goals:
                    for i in errors:
                        trials.append(Trial(exp["sim"], world, arch, exp["input"], goal, int(i),
                                            exp.get("sc_profile", "not_attracted"), extra))
    ids = [t.trial_id for t in trials]
    if len(set(ids)) != len(ids):
        raise ValueError("suite %s lists a trial twice" % suite.get("name"))
    return trials


def parse_only(specs):
    """--only key=v1,v2 ... -> {key: {v1, v2}}; keys are Trial fields or trial_id (a substring)."""
    fields = set(Trial.__dataclass_fields__) | {"trial_id"}
    out = {}
    for spec in specs or []:
        key, sep, values = spec.partition("=")
        if not sep or key not in fields:
            raise ValueError("--only %r: expected key=value[,value] with key one of %s" % (spec, ", ".join(sorted(fields))))
        out.setdefault(key, set()).update(values.split(","))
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
