"""The planar vs volumetric table (hybrid_sa.campaigns.volumetric_report) on a small hand-made results folder."""

import json

from hybrid_sa.campaigns.volumetric_report import table

HEADER = "sim,world,arch,input,goal,error_index,success,time_s,collisions,direction_changes,final_distance_m,status,trial_id\n"


def write_trial(d, trial_id, xs, by):
    # box1 of sim1_central: target (0.95, -0.25, 0.12) with pick_offset 0.05
    with open(d / "series" / (trial_id + ".csv"), "w") as f:
        f.write("t,x,y,z\n" + "".join("%.3f,%.3f,-0.25,0.12\n" % (i / 60.0, x) for i, x in enumerate(xs)))
    with open(d / "series" / (trial_id + ".json"), "w") as f:
        json.dump({"collisions_by": by}, f)


def test_success_within_3cm_and_contacts_by_kind(tmp_path):
    (tmp_path / "series").mkdir()
    with open(tmp_path / "trials.csv", "w") as f:
        f.write(HEADER)
        f.write("z_volumetric,sim1_central,direct,sim_periodic,box1,0,0,20,3,0,0.025,ok,a\n")
        f.write("z_volumetric,sim1_central,direct,sim_periodic,box1,1,0,20,0,0,0.2,ok,b\n")
        f.write("z_planar,sim1_central,direct,sim_periodic,box1,0,0,20,0,0,0.2,error,c\n")
    write_trial(tmp_path, "a", [0.5, 0.9, 0.925], {"arm/prism0": 2, "gripper/box1": 1})
    write_trial(tmp_path, "b", [0.5, 0.6], {})
    lines = table(str(tmp_path)).splitlines()
    assert len(lines) == 3  # the error row is left out
    assert lines[2] == "| sim1_central | direct | volumetric | 2 | 0 | 1 | 0.03 | 0 | 2 | 1 |"
