"""Provenance of results (ROS-free): which code, configuration and software produced a result.

A provenance record is a JSON dict:
- `code`: the git `commit`; `dirty` (tracked files changed, or untracked files git does not ignore);
  `changes` {path: sha256 of its content, "deleted"} of those files and `diff_sha256`, the sha256
  of `changes` (the same dirty tree gives the same hash; content hashes rather than `git diff`
  bytes so that untracked files count and each changed file can be named). Without git, or when the
  package is not the root of its git tree (a tarball, possibly unpacked inside another repository),
  commit and dirty are "unknown" and `source` {path: sha256} of every file under CODE_PATHS
  identifies the code instead (so a tarball run still never resumes across a code change).
- `files`: {path: sha256} of every configuration file the results may depend on (relative to the
  package root inside it, absolute outside; "missing" for one that does not exist).
- `launch`: what was launched, with which arguments.
- `versions`: ROS, rospy, PyBullet, octomap-python, apriltag, numpy, scipy, example-robot-data (the
  UR10 model), Python, the OS; "unknown" where one cannot be found.
- `id`: the first 12 hex digits of the sha256 of the canonical JSON of those four; two results
  have the same provenance exactly when their ids agree.
- `context`: when and by whom it was collected; not part of the id (it does not shape results).
"""

import datetime
import functools
import glob
import hashlib
import importlib.metadata
import json
import os
import platform
import shutil
import subprocess
from collections import Counter

from hybrid_sa.protocol.params import CONFIG_DIR

UNKNOWN = "unknown"
PACKAGE_ROOT = os.path.dirname(os.path.realpath(CONFIG_DIR))
CODE_PATHS = (
    "src",
    "scripts",
    "launch",
    "config",
    "msg",
    "srv",
    "test",
    "CMakeLists.txt",
    "package.xml",
    "setup.py",
    "requirements.txt",
    "requirements-sweep.txt",
    "Makefile",
)
ID_KEYS = ("code", "files", "launch", "versions")
ID_LENGTH = 12
SECTIONS = ("files", "code", "launch", "versions")  # the order differences are listed in


# --- hashing ---------------------------------------------------------------------------------------
def sha256_file(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _content_hash(path):
    """sha256 of a file; a symlink by its target, a directory (a nested repository) by its name only."""
    if os.path.islink(path):
        return "symlink:" + os.readlink(path)
    if os.path.isdir(path):
        return "directory"
    return sha256_file(path) if os.path.exists(path) else "deleted"


def _sha256_json(obj):
    return hashlib.sha256(json.dumps(obj, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def _relative(path, root):
    real, root = os.path.realpath(path), os.path.realpath(root)
    rel = os.path.relpath(real, root)
    return real if rel.startswith("..") else rel


def file_hashes(paths, root=PACKAGE_ROOT):
    """{path relative to root (absolute outside it): sha256, or "missing"}."""
    return {_relative(p, root): sha256_file(p) if os.path.isfile(p) else "missing" for p in paths}


def node_config_files(config_dir=CONFIG_DIR):
    """Every node YAML (config/*.yaml) and the robot's files (config/robot/).

    Which nodes a launch starts depends on its arguments, and a node falls back on its YAML's
    defaults, so all of them count: a change to one no trial read only ever refuses a resume, it
    never lets results of two configurations mix."""
    robot = [p for p in glob.glob(os.path.join(config_dir, "robot", "**"), recursive=True) if os.path.isfile(p)]
    return sorted(glob.glob(os.path.join(config_dir, "*.yaml"))) + sorted(robot)


# --- code ----------------------------------------------------------------------------------------
def _git(root, *args):
    """stdout (bytes) of `git -C root ...`, None when git is missing or fails. No optional locks: a
    status taken while trials run must never block the user's own git commands."""
    try:
        out = subprocess.run(["git", "--no-optional-locks", "-C", root] + list(args), capture_output=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return None
    return out.stdout if out.returncode == 0 else None


def code_state(root=PACKAGE_ROOT):
    """The `code` part of a record (see the module docstring)."""
    top = _git(root, "rev-parse", "--show-toplevel")
    commit = _git(root, "rev-parse", "HEAD")
    status = _git(root, "status", "--porcelain", "-z", "--untracked-files=all", "--no-renames")
    if (
        top is None
        or commit is None
        or status is None
        or os.path.realpath(top.decode().strip()) != os.path.realpath(root)
    ):
        return {"commit": UNKNOWN, "dirty": UNKNOWN, "source": source_hashes(root)}
    changes = {}
    for entry in status.decode(errors="surrogateescape").split("\0"):
        if entry:
            path = entry[3:].rstrip("/")  # "XY path"
            changes[path] = _content_hash(os.path.join(root, path))
    return {
        "commit": commit.decode().strip(),
        "dirty": bool(changes),
        "diff_sha256": _sha256_json(changes) if changes else "",
        "changes": changes,
    }


def source_hashes(root=PACKAGE_ROOT):
    """{path: sha256} of every file under CODE_PATHS (no caches)."""
    out = {}
    for part in CODE_PATHS:
        top = os.path.join(root, part)
        found = [top] if os.path.isfile(top) else glob.glob(os.path.join(top, "**"), recursive=True)
        for p in found:
            if os.path.isfile(p) and "__pycache__" not in p.split(os.sep) and not p.endswith(".pyc"):
                out[os.path.relpath(p, root)] = sha256_file(p)
    return out


# --- versions --------------------------------------------------------------------------------------
def _distribution(*names):
    for name in names:
        try:
            return importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            continue
    return None


def _command(*cmd):
    try:
        out = subprocess.run(list(cmd), capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return None
    if out.returncode != 0:
        return None
    return out.stdout.strip() or None


@functools.lru_cache(maxsize=1)
def versions():
    """Versions of what shapes results (one process, one environment: collected once)."""
    try:
        with open("/etc/debian_version") as f:
            os_name = "Debian " + f.read().strip()
    except OSError:
        os_name = platform.platform()
    found = {
        "ros": _command("rosversion", "-d"),
        "rospy": _distribution("rospy"),
        "pybullet": _distribution("pybullet", "pybullet-arm64"),
        "octomap-python": _distribution("octomap-python"),
        # Debian's binding has no Python metadata: its package version
        "apriltag": _distribution("apriltag", "pupil-apriltags")
        or _command("dpkg-query", "-W", "-f=${Version}", "python3-apriltag"),
        "numpy": _distribution("numpy"),
        "scipy": _distribution("scipy"),
        "example-robot-data": _distribution("example-robot-data"),
        "python": platform.python_version(),
        "os": os_name,
    }
    return {k: v or UNKNOWN for k, v in found.items()}


# --- records ---------------------------------------------------------------------------------------
def record_id(record):
    return _sha256_json({k: record[k] for k in ID_KEYS})[:ID_LENGTH]


def make_record(code, files, launch, **context):
    """A record of this environment's versions with its id; context (not in the id) gets `created`."""
    record = {"code": code, "files": files, "launch": launch, "versions": versions()}
    record["id"] = record_id(record)
    record["context"] = dict(context, created=datetime.datetime.now().astimezone().isoformat(timespec="seconds"))
    return record


def trial_provenance(record_path="", world=None, launch=""):
    """The trial supervisor's record: the one in record_path (the runner's, for every trial of its
    run), else collected here: code, the node YAMLs and the world, `launch` (its arguments)."""
    if record_path:
        try:
            return load_record(record_path)
        except (OSError, ValueError, KeyError) as e:
            raise ValueError("provenance: cannot read the record %r: %s" % (record_path, e)) from None
    from hybrid_sa.protocol.world import world_path

    files = node_config_files() + ([world_path(world)] if world else [])
    return make_record(code_state(), file_hashes(files), {"args": launch}, by="trial_supervisor")


def load_record(path):
    with open(path) as f:
        record = json.load(f)
    if not isinstance(record, dict):
        raise ValueError("not a record")
    if record.get("id") != record_id(record):
        raise ValueError("its id %r does not match its content" % record.get("id"))
    return record


def _write_json(path, obj):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=1, sort_keys=True)
    os.replace(tmp, path)  # never a half-written file


def save_record(directory, record):
    """<directory>/<id>.json (kept as first written: its context says when the provenance first ran)."""
    os.makedirs(directory, exist_ok=True)
    path = os.path.join(directory, record["id"] + ".json")
    if not os.path.exists(path):
        _write_json(path, record)
    return path


def load_records(directory):
    """{id: record} of <directory>/*.json (files that are not a valid record are skipped)."""
    out = {}
    for path in glob.glob(os.path.join(directory, "*.json")):
        try:
            record = load_record(path)
        except (OSError, ValueError, KeyError):
            continue
        out[record["id"]] = record
    return out


def stamp_json(path, record):
    """Put the record into a result JSON file (a trial's series/<name>.json) under "provenance"."""
    with open(path) as f:
        data = json.load(f)
    data["provenance"] = record
    _write_json(path, data)


def bag_sidecar(bag_path):
    """<stem>.provenance.json next to <stem>.bag."""
    stem = bag_path[:-4] if bag_path.endswith(".bag") else bag_path
    return stem + ".provenance.json"


def write_bag_sidecar(bag_path, record):
    path = bag_sidecar(bag_path)
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    _write_json(path, record)
    return path


# --- comparing -----------------------------------------------------------------------------------
def _flat(record):
    """{(section, key): value} of a record's id-relevant parts, nested dicts one level deeper."""
    out = {}
    for section in SECTIONS:
        for key, value in (record.get(section) or {}).items():
            if isinstance(value, dict):
                out.update({(section + "." + key, k): v for k, v in value.items()})
            else:
                out[(section, key)] = value
    return out


def differences(old, new):
    """What differs from record old to record new, one readable line each ([]: the same provenance)."""
    a, b = _flat(old), _flat(new)
    keys = [k for k in set(a) | set(b) if a.get(k) != b.get(k)]
    keys.sort(key=lambda k: (SECTIONS.index(k[0].split(".")[0]), k))
    named = {k for s, k in keys if s == "files"}
    lines = []
    for section, key in keys:
        before, after = a.get((section, key)), b.get((section, key))
        if section == "code.changes":
            if key not in named:  # a changed config file is named once
                lines.append(
                    "uncommitted change to %s: %s"
                    % (key, "new" if before is None else "gone (committed or reverted)" if after is None else "differs")
                )
        elif section in ("files", "code.source"):
            state = "added" if before in (None, "missing") else "removed" if after in (None, "missing") else "changed"
            lines.append("%s%s: %s" % ("source file " if section == "code.source" else "", key, state))
        elif (section, key) in (("code", "dirty"), ("code", "diff_sha256")):
            continue  # the changed files say it
        else:
            label = "launch " + key if section == "launch" else key
            lines.append("%s: %s -> %s" % (label, _short(before), _short(after)))
    return lines


def _short(value):
    if isinstance(value, str) and len(value) == 40 and all(c in "0123456789abcdef" for c in value):
        return value[:10]  # a commit
    return "(none)" if value is None else value if isinstance(value, str) else json.dumps(value)


def foreign(rows, current_id):
    """Counter {provenance id: rows} of finished rows (status ok) whose provenance is not current_id."""
    return Counter(
        r.get("provenance") or UNKNOWN for r in rows if r.get("status") == "ok" and r.get("provenance") != current_id
    )


def conflict_lines(counts, records, current, limit=20):
    """Per foreign provenance: how many rows, then what changed since (which files, which commit)."""
    lines = []
    for pid, n in counts.most_common():
        old = records.get(pid)
        lines.append("%d row(s) of provenance %s%s" % (n, pid, "" if old else " (its record is missing)"))
        changed = differences(old, current) if old else []
        if len(changed) > limit:
            changed = changed[:limit] + ["... and %d more" % (len(changed) - limit)]
        lines += ["  " + d for d in changed]
    return lines


def summary(record):
    """One line: commit and state, files hashed, versions."""
    code = record["code"]
    if code["commit"] == UNKNOWN:
        state = "no git (%d source files hashed)" % len(code.get("source", {}))
    else:
        state = "commit %s, %s" % (
            code["commit"][:10],
            "dirty: %d uncommitted file(s), diff %s" % (len(code["changes"]), code["diff_sha256"][:12])
            if code["dirty"]
            else "clean",
        )
    v = record["versions"]
    return (
        "%s; %d config files hashed; ROS %s (rospy %s), PyBullet %s, octomap-python %s, apriltag %s, numpy %s, "
        "scipy %s, example-robot-data %s, Python %s, %s"
        % (
            state,
            len(record["files"]),
            v["ros"],
            v["rospy"],
            v["pybullet"],
            v["octomap-python"],
            v["apriltag"],
            v["numpy"],
            v["scipy"],
            v["example-robot-data"],
            v["python"],
            v["os"],
        )
    )


def archive(directory):
    """Move directory to <directory>.<YYYYmmdd-HHMMSS> (the time of its trials.csv's last write, else of the
    directory; -2, -3 ... if taken) and return the new path."""
    csv_path = os.path.join(directory, "trials.csv")
    stamp = os.path.getmtime(csv_path if os.path.exists(csv_path) else directory)
    base = "%s.%s" % (directory.rstrip(os.sep), datetime.datetime.fromtimestamp(stamp).strftime("%Y%m%d-%H%M%S"))
    target, n = base, 1
    while os.path.exists(target):
        n += 1
        target = "%s-%d" % (base, n)
    shutil.move(directory, target)
    return target


def note_mixed(directory, current_id, counts):
    """Append to <directory>/mixed.json that rows of current_id were added next to counts {id: rows}."""
    notes = mixed_notes(directory)
    notes.append(
        {
            "time": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
            "added": current_id,
            "next_to": dict(counts),
        }
    )
    os.makedirs(directory, exist_ok=True)
    _write_json(os.path.join(directory, "mixed.json"), notes)


def mixed_notes(directory):
    """The --allow-mixed decisions recorded in <directory>/mixed.json ([] when none)."""
    try:
        with open(os.path.join(directory, "mixed.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return []
