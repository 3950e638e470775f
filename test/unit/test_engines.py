"""The two engines: the equality check finds every kind of difference, the sample covers what it promises,
and an engine that cannot run a suite is refused before any trial (ROS-free parts and roslaunch's loader)."""

import csv
import json
import os
import shutil

import pytest

from hybrid_sa.campaigns import engine_check, runner
from hybrid_sa.campaigns.results import COLUMNS
from hybrid_sa.campaigns.suite import ARCH_ORDER, load_suite

TRIAL = "sim3-sim3-hybrid-box0-e+1"


def _results(folder, time_s="4.5167", series="t,x\n0,0.1\n", json_extra=None, wall=1.0):
    os.makedirs(os.path.join(folder, "series"))
    row = {c: "" for c in COLUMNS}
    row.update(trial_id=TRIAL, status="ok", reason="success", time_s=time_s, success="1", provenance=str(wall))
    with open(os.path.join(folder, "trials.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerow(row)
    with open(os.path.join(folder, "series", TRIAL + ".csv"), "w") as f:
        f.write(series)
    with open(os.path.join(folder, "series", TRIAL + ".json"), "w") as f:
        json.dump(
            dict(
                {"time_s": float(time_s), "wall": {"ticking_wall_s": wall}, "provenance": {"id": wall}},
                **(json_extra or {}),
            ),
            f,
        )
    return folder


def test_equal_results_differ_only_in_wall_clock_and_provenance(tmp_path):
    a = _results(str(tmp_path / "graph"), wall=5.5)
    b = _results(str(tmp_path / "inproc"), wall=0.9)
    assert engine_check.differences(a, b) == []


@pytest.mark.parametrize(
    "change, found",
    [
        ({"time_s": "4.5333"}, "column time_s"),
        ({"series": "t,x\n0,0.10000000000000002\n"}, "series CSV line 2 differs (columns x)"),
        ({"json_extra": {"collisions_by": {"arm/prism0": 1}}}, "series JSON collisions_by"),
    ],
)
def test_a_difference_in_a_row_a_series_or_a_result_is_named(tmp_path, change, found):
    a = _results(str(tmp_path / "graph"))
    b = _results(str(tmp_path / "inproc"), **change)
    out = engine_check.differences(a, b)
    assert out and all(trial == TRIAL for trial, _ in out)
    assert any(found in what for _, what in out), out


def test_a_missing_series_or_row_is_a_difference(tmp_path):
    a = _results(str(tmp_path / "graph"))
    b = _results(str(tmp_path / "inproc"))
    os.remove(os.path.join(b, "series", TRIAL + ".csv"))
    assert engine_check.differences(a, b) == [(TRIAL, "series CSV missing on the inproc engine")]
    shutil.rmtree(b)
    _results(b)
    with open(os.path.join(b, "trials.csv"), "w") as f:
        f.write(",".join(COLUMNS) + "\n")
    assert engine_check.differences(a, b) == [(TRIAL, "row only on the graph engine")]


def test_the_equality_sample_covers_every_architecture_sims_1_to_4_both_protocols_passages_volumetric_and_live():
    trials = load_suite("engine_sample")["trials"]
    assert len(trials) >= 12
    assert {t.arch for t in trials} == set(ARCH_ORDER)
    extras = [dict(t.launch_extra) for t in trials]
    thesis = [t for t, e in zip(trials, extras) if e.get("obstacles") == "ghost"]
    physical = [t for t, e in zip(trials, extras) if not e]
    for protocol in (thesis, physical):
        assert {"sim1_central", "sim3", "sim4"} <= {t.world for t in protocol}
    assert {t.input for t in thesis} == {"sim_once", "sim_tick", "sim_periodic"}
    assert any(t.world.startswith("gen") for t in trials)
    assert any(e.get("ca_mode") == "volumetric" for e in extras)
    assert any(e.get("map") == "live" and t.world.startswith("dyn_") for t, e in zip(trials, extras))
    assert any(len(group) > 1 for group in runner.batches(trials, 10))  # a world reset between trials


def test_an_unknown_engine_a_custom_launch_or_bags_are_refused_before_any_trial():
    trials = load_suite("smoke")["trials"][:1]
    assert "unknown engine 'fast'; engines: graph, inproc" in runner.engine_problem("fast", trials)
    assert runner.engine_problem("graph", trials, ("my_pkg", "my.launch"), record=True) is None
    assert "custom launch (my_pkg my.launch)" in runner.engine_problem("inproc", trials, ("my_pkg", "my.launch"))
    assert "use --engine graph with --bags" in runner.engine_problem("inproc", trials, record=True)


@pytest.mark.parametrize(
    "args, why",
    [
        (["input:=keyboard"], "runs simulated users only; this launch also runs keyboard_teleop"),
        (["input:=myo", "myo_replay:=steady_reach"], "also runs imu_replay, myo_control"),
        (["input:=myo", "operator:=steady"], "also runs myo_control, sim_operator"),
        (["lockstep:=false"], "lockstep trials only (lockstep:=false is free-run timing, for a person)"),
    ],
)
def test_what_the_in_process_engine_cannot_run_is_named(args, why):
    from hybrid_sa.ros import inproc

    with pytest.raises(inproc.EngineUnsupported, match=r".*" + why.replace("(", r"\(").replace(")", r"\)")):
        inproc.check_supported(args)


def test_a_bad_launch_argument_is_refused_by_roslaunchs_own_check():
    from hybrid_sa.ros import inproc

    with pytest.raises(ValueError, match="arch:=hybrd: valid none, sc, direct, hybrid, hybrid_goal"):
        inproc.check_supported(["arch:=hybrd"])


def test_the_launch_graph_is_what_sim_launch_starts():
    from hybrid_sa.ros import inproc

    graph = inproc.LaunchGraph(["arch:=direct", "world:=sim3", "ca_planar:=true", "obstacles:=ghost"])
    assert set(graph.nodes) == {"ur_control", "octomap", "goal_detector", "sim_input", "sc", "ca", "trial_supervisor"}
    assert graph.topic("ur_control", "ur/cmd_vel") == "/ca/cmd_vel"
    assert graph.topic("ca", "user/cmd_vel") == "/sc/cmd_vel"  # direct: the CA is fed v_sc (Fig. 3.2)
    assert graph.topic("sc", "user/cmd_vel") == "/user/cmd_vel"
    ca, sim = graph.params("ca"), graph.params("ur_control")
    assert ca.planar is True and sim.obstacles == "ghost" and sim.world == "sim3"
    assert graph.params("sc").wait_for_weights is False  # no blend in direct


def test_the_published_verdict_and_its_page(tmp_path):
    a = _results(str(tmp_path / "graph"))
    b = _results(str(tmp_path / "inproc"), time_s="4.5333")
    record = engine_check.verdict("thesis", a, b, {"graph": 500.0, "inproc": 90.0}, 2)
    assert record["trials"] == record["ok"] == 1 and len(record["differences"]) == 2
    os.makedirs(tmp_path / "docs")
    (tmp_path / "docs" / "engines.md").write_text(
        "# engines\n\n<!-- generated by `make docs` from the engines' "
        "comparisons; do not edit -->\n<!-- end of generated block -->\n"
    )
    engine_check.publish(record, str(tmp_path))
    page = (tmp_path / "docs" / "engines.md").read_text()
    assert "| thesis | 1 | 1 | 2 | 500 | 90 | 2 |" in page
    assert "- %s: column time_s: graph '4.5167', inproc '4.5333'" % TRIAL in page


def test_a_trial_whose_perception_failed_does_not_run_in_process(tmp_path):
    """The hidden tag (issue 30's variant, refused by the world check before a suite runs) given to the
    engine directly: no goal at the first frame, no trial, the reason named."""
    from world_variants import variant

    from hybrid_sa.ros import inproc

    world = variant("hidden", str(tmp_path))
    results, problem, _wall = inproc.run_launch(["arch:=hybrid", "world:=" + world, "results:=" + str(tmp_path)])
    assert results == []
    assert problem.startswith("did not run: perception failed at the first frame: /goals: no goal detected")
    assert not os.path.exists(tmp_path / "series" / "hybrid_hidden_sim_tick_box0_0.json")


def test_the_deciding_ticks_late_contact_on_the_graph_is_named_not_failed(tmp_path):
    a = _results(str(tmp_path / "graph"), series="t,x,in_contact\n0,0.1,0.0\n0.017,0.1,0.0\n")
    b = _results(str(tmp_path / "inproc"), series="t,x,in_contact\n0,0.1,0.0\n0.017,0.1,1.0\n")
    races = []
    assert engine_check.differences(a, b, races) == [] and races == [TRIAL]
    # the other way round, an earlier row, or another column as well: a difference
    for g, i in (("0.017,0.1,1.0", "0.017,0.1,0.0"), ("0.017,0.2,0.0", "0.017,0.1,1.0")):
        shutil.rmtree(a)
        shutil.rmtree(b)
        _results(a, series="t,x,in_contact\n0,0.1,0.0\n%s\n" % g)
        _results(b, series="t,x,in_contact\n0,0.1,0.0\n%s\n" % i)
        assert engine_check.differences(a, b, []) != []
    shutil.rmtree(a)
    shutil.rmtree(b)
    _results(a, series="t,x,in_contact\n0,0.1,0.0\n0.017,0.1,0.0\n")
    _results(b, series="t,x,in_contact\n0,0.1,1.0\n0.017,0.1,0.0\n")
    assert engine_check.differences(a, b, []) != []


def test_the_first_clouds_map_is_memoised_on_everything_it_reads():
    """perceived_map: the same cloud, pose and parameters give the stage's first output again without an
    insert; another cloud, pose or resolution is inserted."""
    import numpy as np
    import rospy

    from hybrid_sa.ros import inproc
    from hybrid_sa.ros.octomap import OctomapStage
    from hybrid_sa.ros.sensors import xyz_to_cloud

    params = inproc.LaunchGraph(["arch:=hybrid"]).params("octomap").replace(publish_markers=False)
    inserts = []

    def stage(**changed):
        s = OctomapStage(params.replace(**changed))
        process = s.process
        s.process = lambda *a: inserts.append(1) or process(*a)
        return s

    rng = np.random.default_rng(3)
    points = np.column_stack([rng.uniform(-0.2, 0.2, (400, 2)), rng.uniform(0.8, 1.2, 400)])
    cloud = xyz_to_cloud(points.astype(np.float32), rospy.Time(1), "camera")
    pose = (np.array([[0.0, 0, 1], [-1, 0, 0], [0, -1, 0]]), np.array([1.4, 0.0, 0.9]))
    inproc._maps.clear()
    first = inproc.perceived_map(stage(), cloud, pose)
    again = stage()
    assert inproc.perceived_map(again, cloud, pose) is first and again.have_map and len(inserts) == 1
    moved = (pose[0], pose[1] + [0.0, 0.01, 0.0])
    inproc.perceived_map(stage(), cloud, moved)
    inproc.perceived_map(stage(resolution=2 * params.resolution), cloud, pose)
    other = xyz_to_cloud((points + 0.01).astype(np.float32), rospy.Time(1), "camera")
    inproc.perceived_map(stage(), other, pose)
    assert len(inserts) == 4


def test_the_engine_check_runs_once_per_launch_configuration_however_the_trials_interleave(monkeypatch):
    """A sweep's points interleave the same configurations (a point's trials, then the next point's): each is
    checked once, not once per trial."""
    from hybrid_sa.campaigns.suite import Trial
    from hybrid_sa.ros import inproc

    checked = []
    monkeypatch.setattr(inproc, "check_supported", lambda args: checked.append(tuple(args)))
    cells = [Trial("sim3", "sim3", arch, "sim_periodic", "box0", 2, "not_attracted") for arch in ("sc", "hybrid")]
    assert runner.engine_problem("inproc", cells * 50) is None
    assert len(checked) == 2


def test_a_batch_in_a_world_given_by_path_is_named_by_the_worlds_stem(tmp_path):
    """The supervisor names a batch's trials <trial_name>-<goal>-e<error>: with a derived world's path in the
    name its files were looked for under that path (every multi-trial batch of a derived world failed)."""
    from hybrid_sa.campaigns.suite import Trial

    trials = [
        Trial("sim4", "/r/cal/worlds/sim4__w0.2162.yaml", "hybrid", "sim_periodic", g, e, "not_attracted")
        for g, e in (("box0", -1), ("box1", 1))
    ]
    args = runner.launch_arguments(trials, str(tmp_path))
    assert "trial_name:=sim4-sim4__w0.2162-hybrid" in args
    assert "%s-%s-e%+d" % ("sim4-sim4__w0.2162-hybrid", "box0", -1) == trials[0].trial_id
