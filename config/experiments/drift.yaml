# The drift check (make drift-check, CI; hybrid_sa.campaigns.publish drift): these published trials
# are rerun on the in-process engine and each trials.csv row is compared with its row in
# docs/results/<suite>/trials.csv, every column but the provenance id, exactly (lockstep trials are
# deterministic; the rows hold floats at a fixed precision). Chosen to cross sims, architectures,
# protocols, inputs and CA modes: every architecture, sims 1-4 and both ablations of both protocols,
# held and re-aimed and periodic users, a generated passage world with its known time-out (gen20 box0),
# a mirror, a switching user, a held-out passage world, the volumetric CA with the arm check and the planar one beside it,
# an obstacle appearing on the static map and a sliding one on the live map.
suites:
  thesis:
    - sim1-sim1_central-sc-box0-e-2
    - sim1-sim1_central-direct-box1-e+1
    - sim1-sim1_side-hybrid-box0-e+0
    - sim2-sim1_central-hybrid-box1-e-1
    - sim2-sim1_side-direct-box0-e+2
    - sim3-sim3-hybrid-box0-e+2
    - sim4-sim4-direct-box1-e-2
    - sim4_ca_vsc-sim4-hybrid-box0-e+1
  physical:
    - sim1-sim1_central-hybrid-box0-e-1
    - sim2-sim1_central-sc-box1-e+0
    - sim3-sim3-direct-box1-e+1
    - sim3-sim3-hybrid-box1-e-2
    - sim4-sim4-hybrid-box0-e+0
    - sim3_ca_vsc-sim3-hybrid-box1-e+2
  volumetric:
    - z_volumetric-cube_top-hybrid_goal-box1-e+0
    - z_volumetric-forearm_post-direct-box0-e-1
    - z_planar-sim3-hybrid-box1-e+2
  passages:
    - generated-gen05-hybrid_goal-box1-e+1
    - generated-gen20-hybrid_goal-box0-e+1
    - mirrors-sim4_mirror-direct-box0-e-1
    - thesis_worlds_ghost-sim3-hybrid_goal-box1-e+0
    - switch_to_box1-sim1_central-hybrid_goal-box0-e+0
  held_out:
    - held_out-held07-hybrid_goal-box1-e-1
  dynamic:
    - dyn_static-dyn_appear-hybrid-box0-e+0
    - dyn_live-dyn_slide10-hybrid_goal-box0-e+0
