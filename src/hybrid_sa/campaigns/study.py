"""The human study of thesis 3.6 (ROS-free): protocol, plan, trials and the participant's folder.

`run_experiments study <participant> [--part 1|2|3]` runs the parts of config/study.yaml for one
participant: 3.6.1 (myo1, planar, ended by the user's fist: none / sc / direct / hybrid) and 3.6.2
(myo2 and myo3, full 3D, success within 3 cm: none / direct / hybrid), each goal trials_per_goal
times per architecture. Each trial is one sim.launch with input:=myo in its own ROS master
(hybrid_sa.campaigns.run_trials), so it is the same graph and the same trial supervisor as every
human trial; a participant id with the simulated prefix (sim-P01) runs with the simulated operator
(hybrid_sa.inputs.sim_operator, sim.launch operator:=<profile>), a recording can be replayed as a trial
(--replay, deliverable 4: sim.launch myo_replay:=<file>).

Order (counterbalanced, decided here): a part is a block per architecture (a person settles into
one controller before the next), the blocks in the order of one row of a balanced Latin square
(Williams design: each architecture follows each other equally often; 2n rows for an odd n), the
row given by the participant's number and the study seed; within a block the goals x repetitions
are shuffled by the participant's seed (crc32 of study seed and id). The whole plan is written to
plan.csv before the first trial and used as written from then on.

Folder results/study/<participant>/ (never overwritten): study.json (format version, participant,
seed, who operates, the study configuration as it was), plan.csv, trials.csv (the suites' columns
plus participant, part, repetition, order, source; a row is added per trial and none is ever
replaced), series/ and logs/ (per attempt: a trial that failed to run is retried under a new name,
<id>-a2, ...), recordings/ (the sessions replayed as trials, copied), provenance/, figures/ and
report.md (regenerated from the data).
Pause and resume: the study continues with the first planned trial without a finished row, at the
next launch of the same command; answering p at the prompt pauses cleanly.
"""

import csv
import json
import os
import re
import shutil
import zlib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from hybrid_sa.campaigns import analysis
from hybrid_sa.campaigns import runner as ex_runner
from hybrid_sa.campaigns.campaign import OK, CampaignError, ResultsFolder, interrupted, refused, write_rows
from hybrid_sa.campaigns.results import COLUMNS, RESULTS_DIR, launch_files, ok_rows
from hybrid_sa.campaigns.runner import DEFAULT_LAUNCH, run_trials
from hybrid_sa.inputs.imu_recording import read_recording, recording_path
from hybrid_sa.protocol import provenance as prov
from hybrid_sa.protocol.arguments import Parser
from hybrid_sa.protocol.param_schema import ParameterError, validate
from hybrid_sa.protocol.params import config_path, load_yaml
from hybrid_sa.protocol.world import world_path

STUDY_COLUMNS = COLUMNS + ("participant", "part", "repetition", "order", "source")
PLAN_COLUMNS = ("order", "part", "world", "arch", "goal", "repetition", "trial_id")
PROG = "run_experiments study"
SC_PROFILE = "not_attracted"  # sim.launch's profile for a human (input myo)


class StudyError(CampaignError, ValueError):
    """Input the study cannot take as it is; the message says what and how to proceed. Nothing was written."""


@dataclass(frozen=True)
class StudyTrial:
    """One planned trial of a participant (what sim.launch is given, and the labels of its row)."""

    participant: str
    part: int
    world: str
    arch: str
    goal: str
    repetition: int
    order: int
    planar: bool
    end_at_radius: bool
    operator: str = ""  # a profile: the simulated operator; "" a person (or a replay)
    operator_seed: int = 0
    replay: str = ""  # a recording replayed as the participant's input
    attempt: int = 1
    input: str = "myo"
    error_index: int = 0
    sc_profile: str = SC_PROFILE

    @property
    def sim(self):
        return "part%d" % self.part

    @property
    def base_id(self):
        return "%s-p%d-%02d-%s-%s-r%d" % (
            self.participant,
            self.part,
            self.order,
            self.arch,
            self.goal,
            self.repetition,
        )

    @property
    def trial_id(self):
        return self.base_id + ("" if self.attempt == 1 else "-a%d" % self.attempt)

    @property
    def source(self):
        if self.replay:
            return "replay:" + self.replay
        return "operator:%s seed %d" % (self.operator, self.operator_seed) if self.operator else "human"

    def launch_args(self):
        args = [
            "arch:=" + self.arch,
            "world:=" + self.world,
            "input:=myo",
            "goal:=" + self.goal,
            "sc_profile:=" + self.sc_profile,
            "planar:=%s" % str(self.planar).lower(),
            "end_at_radius:=%s" % str(self.end_at_radius).lower(),
        ]
        if self.replay:
            return args + ["myo_replay:=" + self.replay]
        if self.operator:
            return args + ["operator:=" + self.operator, "operator_seed:=%d" % self.operator_seed]
        return args


# --- configuration and participants ------------------------------------------------------------
def load_study_config(path=None):
    """config/study.yaml (or path), checked against the schema; StudyError naming the key otherwise."""
    path = path or config_path("study.yaml")
    try:
        cfg = validate("study", load_yaml(path))
    except (OSError, ParameterError) as e:
        raise StudyError("study configuration %s: %s" % (path, e)) from None
    cfg["parts"] = {int(k): v for k, v in cfg["parts"].items()}
    cfg["path"] = os.path.abspath(path)
    return cfg


def check_participant(participant, cfg):
    """The id when it matches the study's pattern (it names a folder: nothing else gets in)."""
    if not re.fullmatch(cfg["participant_pattern"], participant or ""):
        raise StudyError(
            "participant id %r does not match %s (e.g. P01, or %sP01 for a simulated participant)"
            % (participant, cfg["participant_pattern"], cfg["simulated_prefix"])
        )
    return participant


def check_parts(parts, cfg):
    """The parts asked for (all of the study's when none), each one the study has."""
    known = sorted(cfg["parts"])
    for p in parts or []:
        if p not in cfg["parts"]:
            raise StudyError(
                "part %r does not exist; the study has parts %s (%s)"
                % (
                    p,
                    ", ".join(map(str, known)),
                    ", ".join("%d: %s %s" % (k, cfg["parts"][k]["section"], cfg["parts"][k]["world"]) for k in known),
                )
            )
    return sorted(set(parts)) if parts else known


def participant_number(participant):
    return int(re.findall(r"\d+", participant)[-1])


def simulated(participant, cfg):
    return participant.startswith(cfg["simulated_prefix"])


def participant_seed(study_seed, participant):
    return zlib.crc32(("%d:%s" % (study_seed, participant)).encode()) & 0x7FFFFFFF


def operator_profile(participant, cfg):
    """The simulated participant's profile: the study's list, by the participant's number."""
    profiles = cfg["operator_profiles"]
    return profiles[(participant_number(participant) - 1) % len(profiles)]


def williams_rows(n):
    """Rows of a balanced Latin square over range(n) (Williams 1949): first row 0, 1, n-1, 2, n-2, ...,
    the others shifted; for an odd n also every row reversed (each item then follows each other equally often)."""
    first, lo, hi = [0], 1, n - 1
    while len(first) < n:
        first.append(lo)
        lo += 1
        if len(first) < n:
            first.append(hi)
            hi -= 1
    rows = [[(a + i) % n for a in first] for i in range(n)]
    return rows + [r[::-1] for r in rows] if n % 2 else rows


# --- the plan ----------------------------------------------------------------------------------
def make_plan(participant, cfg, seed, operator=""):
    """Every trial of every part of the study for this participant, in the order it runs them."""
    plan, order = [], 0
    for part in sorted(cfg["parts"]):
        spec = cfg["parts"][part]
        rows = williams_rows(len(spec["archs"]))
        row = rows[(participant_number(participant) - 1 + cfg["seed"]) % len(rows)]
        rng = np.random.default_rng([seed, part])
        for arch in (spec["archs"][i] for i in row):
            block = [(g, r) for g in spec["goals"] for r in range(1, cfg["trials_per_goal"] + 1)]
            for k in rng.permutation(len(block)):
                goal, rep = block[k]
                order += 1
                plan.append(
                    StudyTrial(
                        participant,
                        part,
                        spec["world"],
                        arch,
                        goal,
                        rep,
                        order,
                        spec["planar"],
                        spec["end_at_radius"],
                        operator,
                        participant_seed(seed, "%d" % order) if operator else 0,
                    )
                )
    return plan


def write_plan(path, plan):
    write_rows(
        path,
        PLAN_COLUMNS,
        [
            {
                "order": t.order,
                "part": t.part,
                "world": t.world,
                "arch": t.arch,
                "goal": t.goal,
                "repetition": t.repetition,
                "trial_id": t.base_id,
            }
            for t in plan
        ],
    )


# --- the folder --------------------------------------------------------------------------------
def study_dir(participant, out_root=RESULTS_DIR):
    return os.path.join(out_root, "study", participant)


def read_meta(folder):
    """study.json of a folder, StudyError when it is unreadable or of another format version."""
    path = os.path.join(folder, "study.json")
    try:
        with open(path) as f:
            meta = json.load(f)
        missing = [k for k in ("version", "participant", "seed", "operator", "config") if k not in meta]
        if missing:
            raise ValueError("study.json lacks %s" % ", ".join(missing))
    except (OSError, ValueError, TypeError) as e:
        raise StudyError(
            "%s is not a study folder this runner can read (%s): nothing was changed; move it "
            "away or use another participant id" % (folder, e)
        ) from None
    return meta


def open_study(participant, cfg, out_root=RESULTS_DIR):
    """(folder, meta, plan): the participant's study, created with its plan on first use; StudyError for
    a folder of another format version or whose study.json says another participant."""
    folder = study_dir(participant, out_root)
    if os.path.exists(os.path.join(folder, "study.json")):
        meta = read_meta(folder)
        if meta["version"] != cfg["version"]:
            raise StudyError(
                "%s was written by study format version %r; this runner writes version %d. Nothing "
                "was changed: analyse it with the version that wrote it, or move it away to start "
                "over" % (folder, meta["version"], cfg["version"])
            )
        if meta["participant"] != participant:
            raise StudyError(
                "%s belongs to participant %r, not %r: nothing was changed" % (folder, meta["participant"], participant)
            )
        meta["config"]["parts"] = {int(k): v for k, v in meta["config"]["parts"].items()}
        return folder, meta, make_plan(participant, meta["config"], meta["seed"], meta["operator"])
    if os.path.exists(folder) and os.listdir(folder):
        raise StudyError("%s exists without a study.json (not a study folder): nothing was changed" % folder)
    seed = participant_seed(cfg["seed"], participant)
    operator = operator_profile(participant, cfg) if simulated(participant, cfg) else ""
    config = {k: v for k, v in cfg.items() if k != "path"}  # the plan and prompts follow it from now on
    meta = {
        "version": cfg["version"],
        "participant": participant,
        "seed": seed,
        "operator": operator,
        "config": config,
        "config_file": cfg["path"],
    }
    os.makedirs(folder, exist_ok=True)
    plan = make_plan(participant, cfg, seed, operator)
    write_plan(os.path.join(folder, "plan.csv"), plan)
    tmp = os.path.join(folder, "study.json.tmp")
    with open(tmp, "w") as f:
        json.dump(meta, f, indent=1, sort_keys=True)
    os.replace(tmp, os.path.join(folder, "study.json"))
    return folder, meta, plan


def read_rows(folder):
    path = os.path.join(folder, "trials.csv")
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames and tuple(reader.fieldnames) != STUDY_COLUMNS:
            raise StudyError(
                "%s has the columns %s, not this version's %s: nothing was changed"
                % (path, ",".join(reader.fieldnames), ",".join(STUDY_COLUMNS))
            )
        return list(reader)


def study_rows(folder):
    """The finished rows of a study folder, numbers converted, part as an int, collisions split by what was
    touched (analysis.with_collision_split: None where a trial's JSON has no collisions_by)."""
    rows = [dict(r, part=int(r["part"]), repetition=int(r["repetition"])) for r in ok_rows(read_rows(folder))]
    return analysis.with_collision_split(rows, folder)


def report_all(study_root, cfg):
    """results/study/trials.csv (every participant's rows) and report.md over all of them."""
    from hybrid_sa.campaigns import study_report

    folders = [
        os.path.join(study_root, name)
        for name in (sorted(os.listdir(study_root)) if os.path.isdir(study_root) else [])
        if os.path.isfile(os.path.join(study_root, name, "study.json"))
    ]
    every = []
    for folder in folders:
        read_meta(folder)
        every += read_rows(folder)
    os.makedirs(study_root, exist_ok=True)
    write_rows(os.path.join(study_root, "trials.csv"), STUDY_COLUMNS, every)
    return study_report.report_all(study_root, cfg, [(f, study_rows(f)) for f in folders])


def append_row(folder, row):
    """Adds one row to trials.csv (written whole to a temporary file, then moved: never truncated)."""
    write_rows(os.path.join(folder, "trials.csv"), STUDY_COLUMNS, read_rows(folder) + [row])
    return read_rows(folder)


def fresh_attempt(trial, folder, rows):
    """The trial under the first name no row and no file of the folder uses yet (a retry never replaces)."""
    used = {r["trial_id"] for r in rows}
    attempt = trial.attempt
    while True:
        t = StudyTrial(**dict(trial.__dict__, attempt=attempt))
        stem = os.path.join(folder, "series", t.trial_id)
        if t.trial_id not in used and not any(os.path.exists(stem + ext) for ext in (".json", ".csv", "-2.json")):
            return t
        attempt += 1


def pending(plan, rows, parts):
    done = {re.sub(r"-a\d+$", "", r["trial_id"]) for r in rows if r.get("status") == "ok"}
    return [t for t in plan if t.part in parts and t.base_id not in done]


def study_provenance(cfg, plan, launch):
    worlds = sorted({t.world for t in plan})
    files = (
        prov.node_config_files()
        + [world_path(w) for w in worlds]
        + [cfg["path"]]
        + launch_files(launch)
        + sorted(config_path("operators", f) for f in os.listdir(config_path("operators")))
    )
    return prov.make_record(
        prov.code_state(),
        prov.file_hashes(files),
        {"command": ["roslaunch"] + list(launch), "per_trial": "StudyTrial.launch_args"},
        by="run_experiments study",
    )


# --- running -----------------------------------------------------------------------------------
def describe(trial, k, n, cfg):
    spec = cfg["parts"][trial.part]
    return "trial %d of %d: part %d (thesis %s, world %s%s), architecture %s, goal %s (%s), repetition %d" % (
        k,
        n,
        trial.part,
        spec["section"],
        trial.world,
        ", planar" if trial.planar else "",
        trial.arch,
        trial.goal,
        {"box0": "the left cube", "box1": "the right cube"}.get(trial.goal, trial.goal),
        trial.repetition,
    )


def row_of(trial, row, record_id):
    """The runner's row of a trial with the study's columns."""
    return dict(
        row,
        participant=trial.participant,
        part=trial.part,
        repetition=trial.repetition,
        order=trial.order,
        source=trial.source,
        provenance=record_id,
    )


def run_study(
    participant,
    parts=None,
    cfg=None,
    out_root=RESULTS_DIR,
    launch=DEFAULT_LAUNCH,
    ask=input,
    allow_mixed=False,
    say=print,
    runner=run_trials,
):
    """Runs the participant's pending trials of `parts`, a prompt before each (ask(text) -> answer: "p"
    pauses; a simulated participant is not asked). Returns (folder, rows, paused)."""
    cfg = cfg or load_study_config()
    check_participant(participant, cfg)
    parts = check_parts(parts, cfg)
    folder, meta, plan = open_study(participant, cfg, out_root)
    rows = read_rows(folder)
    todo = pending(plan, rows, parts)
    current = study_provenance(cfg, plan, launch)
    record = ResultsFolder(folder, "trials.csv", PROG, options=("allow_mixed",)).open(current, rows, allow_mixed)
    say(
        "study %s: %s, seed %d; %d of the %d trials of part(s) %s to run"
        % (
            participant,
            "simulated operator %s" % meta["operator"] if meta["operator"] else "a person at the MYO",
            meta["seed"],
            len(todo),
            len([t for t in plan if t.part in parts]),
            ", ".join(map(str, parts)),
        )
    )
    done_before = len([t for t in plan if t.part in parts]) - len(todo)
    for k, trial in enumerate(todo, done_before + 1):
        text = "study %s: next %s." % (participant, describe(trial, k, done_before + len(todo), meta["config"]))
        if meta["operator"]:
            say(text + " (simulated operator: starting)")
        elif (
            _answer(ask, text + "\n  Enter: start (then double-tap on the MYO if it waits for one); p: pause > ") == "p"
        ):
            say("study %s: paused before trial %d; the same command continues here" % (participant, k))
            return folder, rows, True
        trial = fresh_attempt(trial, folder, rows)
        rows = run_one(trial, folder, record, current["id"], launch, meta["config"]["wall_timeout"], say, runner)
    return folder, rows, False


def _answer(ask, prompt):
    """The first letter of the answer, lower case; "p" (pause) when there is no terminal to answer."""
    try:
        return (ask(prompt).strip().lower() + " ")[0]
    except EOFError:
        return "p"


def run_one(trial, folder, record_path, record_id, launch, wall_timeout, say=print, runner=run_trials):
    """Runs one trial and adds its row; returns all rows. The launch runs in a worker thread, so Ctrl-C
    here stops it (its own process group) before the interrupt goes on."""
    ex_runner.allow_launches()
    pool = ThreadPoolExecutor(max_workers=1)
    job = pool.submit(
        runner, [trial], folder, launch, wall_timeout, False, ["provenance:=" + os.path.abspath(record_path)]
    )
    try:
        ((row, _timing),) = job.result()
    except KeyboardInterrupt:
        ex_runner.stop_launches()
        raise
    finally:
        pool.shutdown(wait=True)
    row = row_of(trial, row, record_id)
    if row["status"] != "ok" and row["reason"] == "user_pick":
        row["status"] = "ok"  # a human trial ends with the user's pick: that is a finished trial
    series = os.path.join(folder, "series", trial.trial_id + ".json")
    if os.path.exists(series):
        prov.stamp_json(series, prov.load_record(record_path))
    say(
        "study %s: %s %s: %s%s"
        % (
            trial.participant,
            trial.trial_id,
            row["status"],
            row["reason"],
            ", %s s, %s direction changes" % (row["time_s"], row["direction_changes"]) if row["status"] == "ok" else "",
        )
    )
    return append_row(folder, row)


def check_recording(path):
    """The recording's file (a path, or a name under config/recordings/) once it reads as a whole;
    StudyError for a missing, corrupt or truncated file, or one with no orientation sample."""
    resolved = recording_path(path)
    try:
        samples = read_recording(resolved)
    except (OSError, ValueError, UnicodeDecodeError) as e:
        raise StudyError("recording %s cannot be replayed: %s; nothing was run" % (path, e)) from None
    if not any(s.q is not None for s in samples):
        raise StudyError("recording %s has no orientation sample (empty or truncated?); nothing was run" % path)
    return resolved


def run_replay(
    participant,
    recording,
    part,
    arch,
    goal,
    cfg=None,
    out_root=RESULTS_DIR,
    launch=DEFAULT_LAUNCH,
    say=print,
    runner=run_trials,
):
    """Replays a recorded MYO session as one trial of the participant's part (same row, same analysis)."""
    cfg = cfg or load_study_config()
    check_participant(participant, cfg)
    (part,) = check_parts([part], cfg)
    spec = cfg["parts"][part]
    if arch not in spec["archs"] or goal not in spec["goals"]:
        raise StudyError(
            "part %d runs architectures %s and goals %s, not %r / %r"
            % (part, ", ".join(spec["archs"]), ", ".join(spec["goals"]), arch, goal)
        )
    resolved = check_recording(recording)
    folder, meta, plan = open_study(participant, cfg, out_root)
    rows = read_rows(folder)
    reps = [
        int(r["repetition"])
        for r in rows
        if r["source"].startswith("replay:") and r["part"] == str(part) and r["arch"] == arch and r["goal"] == goal
    ]
    trial = StudyTrial(
        participant,
        part,
        spec["world"],
        arch,
        goal,
        max(reps, default=0) + 1,
        0,
        spec["planar"],
        spec["end_at_radius"],
        replay=os.path.abspath(resolved),
    )
    trial = fresh_attempt(trial, folder, rows)
    # The participant's folder keeps the session it replayed, under the trial's name.
    kept = os.path.join(folder, "recordings", trial.trial_id + ".csv")
    os.makedirs(os.path.dirname(kept), exist_ok=True)
    shutil.copyfile(resolved, kept)
    trial = StudyTrial(**dict(trial.__dict__, replay=kept))
    current = study_provenance(cfg, plan, launch)
    record = prov.save_record(os.path.join(folder, "provenance"), current)
    run_one(trial, folder, record, current["id"], launch, cfg["wall_timeout"], say, runner)
    return folder


# --- command line ------------------------------------------------------------------------------
def main(argv=None):
    from hybrid_sa.campaigns import study_report

    ap = Parser(
        prog="run_experiments study",
        description="The human study of thesis 3.6 for "
        "one participant (config/study.yaml): results/study/<participant>/.",
    )
    ap.add_argument("participant", nargs="?", help="P01 (a person at the MYO) or sim-P01 (the simulated operator)")
    ap.add_argument("--part", type=int, action="append", help="run only this part (1, 2 or 3; repeatable)")
    ap.add_argument("--config", default=None, help="a study YAML instead of config/study.yaml")
    ap.add_argument("--out", default=RESULTS_DIR, help="results root (default: the package's results/)")
    ap.add_argument(
        "--launch",
        nargs="+",
        default=list(DEFAULT_LAUNCH),
        metavar="ARG",
        help="what roslaunch runs per trial (e.g. a lab launch that includes sim.launch and the MYO driver)",
    )
    ap.add_argument(
        "--replay", metavar="CSV", help="replay this IMU recording as one trial (with --part, --arch, --goal)"
    )
    ap.add_argument("--arch", help="--replay: the architecture")
    ap.add_argument("--goal", help="--replay: the goal")
    ap.add_argument("--report-only", action="store_true", help="only the figures and report.md from the data")
    ap.add_argument("--all", action="store_true", help="the report over every participant in results/study/")
    ap.add_argument("--allow-mixed", action="store_true", help="continue although the code or configuration changed")
    args = ap.parse_args(argv)
    try:
        cfg = load_study_config(args.config)
        if args.all:
            print("run_experiments study: %s" % report_all(os.path.join(args.out, "study"), cfg))
            return 0
        if not args.participant:
            ap.error("a participant id is needed (or --all)")
        check_participant(args.participant, cfg)
        if (args.arch or args.goal) and not args.replay:
            raise StudyError("--arch and --goal choose the trial of a --replay; without one the part's plan does")
        if args.replay:
            if not (args.part and len(args.part) == 1 and args.arch and args.goal):
                raise StudyError("--replay needs one --part, --arch and --goal")
            folder = run_replay(
                args.participant, args.replay, args.part[0], args.arch, args.goal, cfg, args.out, tuple(args.launch)
            )
        elif args.report_only:
            folder = study_dir(args.participant, args.out)
            read_meta(folder)
        else:
            if shutil.which("roslaunch") is None:
                raise StudyError(
                    'roslaunch not on PATH (source the workspace: see docs/usage.md, "Using ROS directly")'
                )
            folder, _, paused = run_study(
                args.participant, args.part, cfg, args.out, tuple(args.launch), allow_mixed=args.allow_mixed
            )
        print(
            "run_experiments study: %s" % study_report.write_report(folder, cfg, read_meta(folder), study_rows(folder))
        )
    except CampaignError as e:
        return refused(PROG, e)
    except KeyboardInterrupt:
        return interrupted(PROG, "trials.csv")
    return OK
