"""The passages suite's report (hybrid_sa.campaigns.passages_report) on a small hand-made results folder."""

import json

from hybrid_sa.campaigns.passages_report import held_out, report
from hybrid_sa.protocol.world import world_stem

HEADER = (
    "sim,world,arch,input,goal,error_index,success,time_s,collisions,direction_changes,final_distance_m,"
    "sc_profile,status,reason,trial_id\n"
)
ROWS = [  # sim, world, arch, goal, error, success, time, collisions
    ("thesis_worlds", "sim3", "direct", "box0", 0, 1, 4.0, 0),
    ("thesis_worlds", "sim3", "hybrid", "box0", 0, 1, 6.0, 0),
    ("thesis_worlds", "sim3", "hybrid_goal", "box0", 0, 1, 5.0, 0),
    ("thesis_worlds", "sim3", "direct", "box0", 2, 0, 20.0, 0),
    ("thesis_worlds", "sim3", "hybrid", "box0", 2, 0, 20.0, 0),
    ("thesis_worlds", "sim3", "hybrid_goal", "box0", 2, 1, 6.0, 0),
    ("thesis_worlds_ghost", "sim3", "direct", "box0", 0, 1, 3.0, 1),
    ("thesis_worlds_ghost", "sim3", "hybrid", "box0", 0, 1, 3.5, 0),
    ("thesis_worlds_ghost", "sim3", "hybrid_goal", "box0", 0, 0, 20.0, 0),
    ("generated", "gen00", "hybrid_goal", "box1", 0, 1, 7.0, 2),
    ("generated", "/home/user/seed7/gen03.yaml", "hybrid_goal", "box0", 0, 1, 8.0, 0),  # made after the freeze
]


def test_families_protocols_the_goal_and_the_failures(tmp_path):
    (tmp_path / "series").mkdir()
    with open(tmp_path / "trials.csv", "w") as f:
        f.write(HEADER)
        for sim, world, arch, goal, e, s, t, c in ROWS:
            f.write(
                "%s,%s,%s,sim_periodic,%s,%d,%d,%.1f,%d,0,0.1,not_attracted,ok,%s,%s-%s-%s-%s-e%+d\n"
                % (
                    sim,
                    world,
                    arch,
                    goal,
                    e,
                    s,
                    t,
                    c,
                    "success" if s else "timeout",
                    sim,
                    world_stem(world),
                    arch,
                    goal,
                    e,
                )
            )
    for trial_id, by in (
        ("thesis_worlds_ghost-sim3-direct-box0-e+0", {"arm/wall_left": 1}),
        ("generated-gen00-hybrid_goal-box1-e+0", {"gripper/wall": 1, "arm/box1": 1}),
    ):
        (tmp_path / "series" / (trial_id + ".json")).write_text(json.dumps({"collisions_by": by}))
    with open(tmp_path / "series" / "thesis_worlds_ghost-sim3-hybrid_goal-box0-e+0.csv", "w") as f:
        f.write("t,x,y,z,v_in_x,v_in_y,v_ca_x,v_ca_y,w_ca\n")  # stopped in front of sim3's wall (x 0.63)
        f.write("".join("%.3f,0.5,0.05,0.12,0.1,0.0,0.0,0.0,1.0\n" % (i / 60.0) for i in range(200)))
    text = report(str(tmp_path))
    design, held = text.split("## Per protocol, world family and architecture: held-out worlds")
    assert "Design worlds: every world of this suite as shipped" in design
    assert "| physical | generated | hybrid_goal | 1 | 1/1 | 0 | 7.00 | 2 | 1 | 0.0 |" in design
    assert "| physical | generated | hybrid_goal | 1 | 1/1 | 0 | 8.00 | 0 | ? | 0.0 |" in held  # not mixed in
    assert "| physical | generated | 1 | 0 | ? | 0 | yes |" in held
    assert "| physical | sim1-sim4 | hybrid_goal | 2 | 2/2 | 0 | 5.50 | 0 | ? | 0.0 |" in text  # no breakdown
    assert "| thesis | sim1-sim4 | direct | 1 | 1/1 | 0 | 3.00 | 1 | 0 | 0.0 |" in text  # the forearm's
    assert "| physical | sim1-sim4 | 2 | 0 | ? | 0 | yes |" in text  # no collision, no time-out
    assert "| physical | generated | 1 | 2 | 1 | 0 | no |" in text  # collisions, one of the gripper
    assert "| physical | sim3 | 5.50 | 12.00 | 13.00 | yes |" in text  # against the best of direct and hybrid
    assert "| thesis | sim3 | 20.00 | 3.00 | 3.50 | no (+17.00 s) |" in text
    assert (
        "| thesis_worlds_ghost-sim3-hybrid_goal-box0-e+0 | timeout | stopped in front | 0.492 | 1.00 | 1.00 |" in text
    )


def test_design_worlds_are_the_shipped_suite_worlds_by_name(tmp_path):
    assert not held_out({"world": "sim4_mirror"}) and not held_out({"world": "gen23"})
    assert held_out({"world": "gen24"}) and held_out({"world": "/home/user/seed7/gen00.yaml"})
    (tmp_path / "series").mkdir()
    (tmp_path / "trials.csv").write_text(
        HEADER + "thesis_worlds,sim3,hybrid,sim_periodic,box0,0,1,6.0,0,0,0.1,"
        "not_attracted,ok,success,thesis_worlds-sim3-hybrid-box0-e+0\n"
    )
    assert "No rows of held-out worlds in this run." in report(str(tmp_path))
