# What chapter 3 of the thesis found (3.4-3.5) and the values it does not give; the report of
# run_experiments (hybrid_sa.findings) compares every suite's trials with the first and tabulates
# the second with the values the configuration holds at report time.
#
# findings: one row each. `measure` names how the run is measured (hybrid_sa.findings.MEASURES),
# the other keys are its arguments; `reproduced` is decided by the rule each measure documents.
findings:
  - finding: SC Only collides with the obstacle (sim1, sim2)
    thesis: the only architecture with collisions
    measure: only_sc_collides
    sims: [sim1, sim2]
  - finding: SC Only collides in sim3 and sim4
    thesis: many collisions ("the lack of knowledge of the obstacles ... resulting in many collisions")
    measure: only_sc_collides
    sims: [sim3, sim4]
  - finding: Mean time over all simulated trials
    thesis: SC Only fastest, Hybrid close to it, SC to CA slowest
    measure: time_order
    order: [sc, hybrid, direct]
  - finding: "sim1: SC to CA conflicts"
    thesis: time limit reached, dominating the mean
    measure: timeouts
    sim: sim1
    arch: direct
    at_least: 10                # of its 20 trials: "dominating the mean"
  - finding: "sim2 central: SC to CA"
    thesis: 3 time-outs (gripper not low enough)
    measure: failures
    sim: sim2
    world: sim1_central
    arch: direct
    count: 3
  - finding: sim3 failures, SC to CA
    thesis: 9 of 10
    measure: failures
    sim: sim3
    arch: direct
    count: 9
  - finding: sim3 failures, Hybrid
    thesis: 0 of 10 (goals reached in time)
    measure: failures
    sim: sim3
    arch: hybrid
    count: 0
  - finding: sim4 failures, SC to CA
    thesis: 8 of 10
    measure: failures
    sim: sim4
    arch: direct
    count: 8
  - finding: sim4 failures, Hybrid
    thesis: 3 of 10
    measure: failures
    sim: sim4
    arch: hybrid
    count: 3
  - finding: sim3 and sim4 share SC Only's data
    thesis: '"the results are not affected by obstacles giving the same output"'
    measure: same_paths
    sims: [sim3, sim4]
    arch: sc
  - finding: Normalised times, SC Only vs SC to CA
    thesis: p < 0.05
    measure: p_value
    pair: [sc, direct]
    significant: true
  - finding: Normalised times, SC to CA vs Hybrid
    thesis: p < 0.05
    measure: p_value
    pair: [direct, hybrid]
    significant: true
  - finding: Normalised times, SC Only vs Hybrid
    thesis: similar averages
    measure: p_value
    pair: [sc, hybrid]
    significant: false

# What the thesis states per sim and architecture (the report's side-by-side table).
headline:
  sim1: {sc: "collides; fast (Fig. 3.6)", direct: "time limit reached, dominating the mean", hybrid: "goal reached in most, no collision"}
  sim2: {sc: "collides; fastest (Fig. 3.10)", direct: "central: 3 time-outs of 10", hybrid: "no collision, faster than SC to CA"}
  sim3: {sc: "best times, collisions", direct: "1/10", hybrid: "10/10, similar to SC Only"}
  sim4: {sc: "the same data as sim3", direct: "2/10", hybrid: "7/10"}

# A count of failures out of 10 "reproduces" when it is within this many trials of the thesis's:
# the binomial spread of a count of 10 (sd <= 1.6) rounded up.
failure_tolerance: 2

# Values the thesis does not give. `config`: file under config/ and dotted key (read at report
# time), or `value` for a world's geometry; `source`: where ours comes from.
unstated:
  - name: user's base speed v_o (eq. 3.5-3.6) [m/s]
    config: sim_input.yaml speed
    source: chosen to cover the ~0.56 m from the start to a cube in ~6 s of the 20 s limit
  - name: success radius ("a certain threshold", 3.4) [m]
    config: trial.yaml success_radius
    source: ours, 2 cm, a fraction of the 7 cm cube the fingers must close around
  - name: target height above the cube's top face ("pick pose on top of them", 3.1) [m]
    config: trial.yaml pick_offset
    source: ours, the height the autonomous pick descends from (grasp centre at the cube's centre)
  - name: gripper start height, thesis suite ("just above the table", 3.1) [m]
    config: experiments/thesis.yaml launch_args.start_z
    source: finger tips (2 cm below the grasp centre) 2 cm above the table; the workspace's floor
  - name: gripper start height, physical suite [m]
    config: worlds/sim1_central.yaml robot.gripper_start
    source: the targets' height (z 0.12), every world alike
  - name: 'passage width, sim3 and sim4 (Fig. 3.13: "just big enough") [m]'
    value: 0.20
    source: one rule for both worlds, 2 x the CA's inscribed radius + 3 cm a side (worlds/sim3.yaml, sim4.yaml)
  - name: obstacle height; cube side; distances on the table [m]
    value: "0.25; 0.07; cubes 0.95 m out, 0.25 m to either side; start 0.40 m out"
    source: Fig. 3.4's layout; the obstacle taller than the cubes (3.4); UR10 reach
  - name: SC profile of sim3 and sim4 (the thesis names it only for sim1, sim2)
    value: not_attracted (both suites)
    source: not attracted, as sim2, whose user sim3/sim4 refine (3.5)
  - name: sim1's input rate (thesis 10 Hz)
    value: 60 Hz (the control tick)
    source: the held command answers every 60 Hz tick; the same command sequence as 10 Hz
  - name: SC cost, always attracted (linear, delta, constant)
    config: sc.yaml profiles.always_attracted.linear, profiles.always_attracted.delta, profiles.always_attracted.constant
    source: Javdani et al. [18], reference implementation's defaults
  - name: SC cost, not attracted (linear, delta, constant)
    config: sc.yaml profiles.not_attracted.linear, profiles.not_attracted.delta, profiles.not_attracted.constant
    source: ours, "a lower alpha than the original" (2.2)
  - name: SC gains m_far, m_close (not attracted; always attracted 1, 1)
    config: sc.yaml profiles.not_attracted.m_far, profiles.not_attracted.m_close
    source: ours, m_far < m_close as 2.2 requires
  - name: robot cost multiplier (assistance = -grad Q / this)
    config: sc.yaml robot_cost_multiplier
    source: Javdani et al. [18], reference implementation
  - name: SC apply_time, max_prob, near_distance
    config: sc.yaml apply_time, max_prob, near_distance
    source: Javdani et al. [18] (apply_time, max_prob); near_distance ours (no jitter at the target)
  - name: CA inscribed radius, inflation radius [m], cost scaling factor [1/m]
    config: ca.yaml inscribed_radius, inflation_radius, cost_scaling_factor
    source: gripper radius 0.055 + 1.5 cm for 1 cm cells; costmap_2d's default scaling factor
  - name: CA sampling (v_min, v_max [m/s], samples, t_max [s], t_samples)
    config: ca.yaml v_min, v_max, samples, t_max, t_samples
    source: ours, covering the commands' speeds (<= 0.2 m/s) in 0.02 m/s steps, 1 s look-ahead
  - name: CA weights c_scale, u_scale (eq. 2.28)
    config: ca.yaml c_scale, u_scale
    source: tuned on sim1's obstacle so that a user heading at it is turned aside and no one stops
  - name: costmap resolution [m]
    config: octomap.yaml resolution
    source: the package's design (1-2 cm)
  - name: blend sigmoid k, alpha_thresh [rad], h (eq. 2.30)
    config: blend.yaml k, alpha_thresh, h
    source: ours, w_ca ~1 above 45 deg, 0.5 at 22.5 deg
  - name: blend angle of a CA stop [rad]
    config: blend.yaml stop_angle
    source: ours, a CA stop is full intervention (eq. 2.29 is undefined for a zero v_ca)
