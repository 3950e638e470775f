# What chapter 3 of the thesis found (3.4-3.5) and the values it does not give; the report of
# run_experiments (hybrid_sa.campaigns.findings) compares every suite's trials with the first and tabulates
# the second with the values the configuration holds at report time.
#
# findings: one row each. `measure` names how the run is measured (hybrid_sa.campaigns.findings.MEASURES),
# the other keys are its arguments; the verdict (reproduced / not reproduced / holds by construction
# of the protocol / not run) is decided by the rule each measure documents and by `by_construction`.
#
# by_construction: the protocol makes the outcome inevitable whatever the trials do. `when`: the
# sim.launch arguments (a suite's launch_args, per sim) under which it is so; it applies where every
# sim the finding judges runs with all of them. `reason`: why. `part`: only that part of the finding
# is forced (the verdict stays the measured one, the why names the part). Suite `thesis` runs
# obstacles:=ghost ca_planar:=true start_z:=0.04; suite `physical` none of them (obstacles block,
# the CA passes z through, the gripper starts at the targets' height), so nothing here is forced there.
# start_z is matched as the thesis protocol's 0.04, not as a range: another start height is judged
# by its data. Each finding's comment says why it is, or is not, by construction.
findings:
  # Not by construction: that SC Only collides follows from the layout (the obstacle across the
  # straight line, the user aiming at the goal, 3.4: "impossible for the system to avoid collision"),
  # but "the only one" needs SC to CA and Hybrid to stay clear, which their CA must achieve. The
  # simulated user aims from the world file's goal positions and knows no obstacles (sim_input.yaml).
  - finding: SC Only collides with the obstacle (sim1, sim2)
    thesis: the only architecture with collisions
    measure: only_sc_collides
    sims: [sim1, sim2]
  # Not by construction: the same rule in the passage worlds.
  - finding: SC Only collides in sim3 and sim4
    thesis: many collisions ("the lack of knowledge of the obstacles ... resulting in many collisions")
    measure: only_sc_collides
    sims: [sim3, sim4]
  # Partly: under the thesis protocol every SC to CA trial times out (below), so its mean is the
  # 20 s limit and "SC to CA slowest" cannot fail; SC Only's lead and Hybrid's closeness are measured.
  # Tolerance of "close": Hybrid differs from SC Only only where the CA acts, within its inflation
  # radius (0.15 m, ca.yaml) of an obstacle; the simulated user at v_o (0.1 m/s, sim_input.yaml)
  # takes 3 s to cross that zone in and out (2 x 0.15 m). The shortest collision-free detours, around
  # sim1's prism and through sim3/sim4's passages, are 4-6 cm longer than SC Only's straight line
  # (< 1 s), so 3 s also leaves room for the avoidance's slowing. Fixed from the geometry, not from
  # the results.
  - finding: Mean time over all simulated trials
    thesis: SC Only fastest, Hybrid close to it, SC to CA slowest
    measure: time_order
    order: [sc, hybrid, direct]
    close: [sc, hybrid]
    within_s: 3.0
    by_construction:
      when: &planar_last {ca_planar: true, start_z: 0.04}
      part: SC to CA slowest
      reason: &z_never_raised >-
        the planar CA is last in SC to CA's chain (Fig. 3.2), so nothing raises the gripper from its
        0.04 m start to the targets 8 cm higher: every SC to CA trial times out at 20 s
  # By construction (thesis protocol): every SC to CA trial times out, so all 20 do.
  - finding: "sim1: SC to CA conflicts"
    thesis: time limit reached, dominating the mean
    measure: timeouts
    sim: sim1
    arch: direct
    at_least: 10                # of its 20 trials: "dominating the mean"
    by_construction: {when: *planar_last, reason: *z_never_raised}
  # By construction (thesis protocol), the other way: all 10 time out, never the thesis's 3.
  - finding: "sim2 central: SC to CA"
    thesis: 3 time-outs (gripper not low enough)
    measure: failures
    sim: sim2
    world: sim1_central
    arch: direct
    count: 3
    by_construction: {when: *planar_last, reason: *z_never_raised}
  # By construction (thesis protocol): 10 of 10 fail, within failure_tolerance of 9.
  - finding: sim3 failures, SC to CA
    thesis: 9 of 10
    measure: failures
    sim: sim3
    arch: direct
    count: 9
    by_construction: {when: *planar_last, reason: *z_never_raised}
  # Not by construction: Hybrid's z is w_sc * v_sc's z (eq. 2.32 with the planar CA), so it can
  # reach the targets; whether it does in time is measured.
  - finding: sim3 failures, Hybrid
    thesis: 0 of 10 (goals reached in time)
    measure: failures
    sim: sim3
    arch: hybrid
    count: 0
  # By construction (thesis protocol): 10 of 10 fail, within failure_tolerance of 8.
  - finding: sim4 failures, SC to CA
    thesis: 8 of 10
    measure: failures
    sim: sim4
    arch: direct
    count: 8
    by_construction: {when: *planar_last, reason: *z_never_raised}
  # Not by construction: as sim3's Hybrid.
  - finding: sim4 failures, Hybrid
    thesis: 3 of 10
    measure: failures
    sim: sim4
    arch: hybrid
    count: 3
  # By construction with ghost obstacles (the thesis too shared the data, 3.5): SC Only has no CA, the
  # SC and the simulated user know no obstacles, and a ghost obstacle exerts no force; the one input
  # the obstacles could reach, the camera's view of the tags (the goals), is unobstructed in both
  # worlds (the camera is beyond the cubes, the obstacles between the start and the cubes). With
  # blocking obstacles (suite physical) the arm is stopped by them: measured.
  - finding: sim3 and sim4 share SC Only's data
    thesis: '"the results are not affected by obstacles giving the same output"'
    measure: same_paths
    sims: [sim3, sim4]
    arch: sc
    by_construction:
      when: {obstacles: ghost}
      reason: >-
        with ghost obstacles nothing in SC Only's loop (user, SC, physics) acts on the obstacles, and
        the camera sees the tags unobstructed in both worlds
  # Partly: SC to CA's times are the 20 s limit, the slowest of each normalised group (Fig. 3.18):
  # its normalised time is 1 wherever another architecture is faster (0 where all time out); whether
  # the other's differs consistently is measured.
  - finding: Normalised times, SC Only vs SC to CA
    thesis: p < 0.05
    measure: p_value
    pair: [sc, direct]
    significant: true
    slower: direct              # Fig. 3.18: "the direct configuration is the slowest"
    by_construction: {when: *planar_last, part: "SC to CA at the time limit, the slowest of every group", reason: *z_never_raised}
  # Partly: as above, for Hybrid.
  - finding: Normalised times, SC to CA vs Hybrid
    thesis: p < 0.05
    measure: p_value
    pair: [direct, hybrid]
    significant: true
    slower: direct              # Fig. 3.18: "the direct configuration is the slowest"
    by_construction: {when: *planar_last, part: "SC to CA at the time limit, the slowest of every group", reason: *z_never_raised}
  # Not by construction: both architectures can reach the targets; measured.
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
# time), or `value` for a world's geometry; `source`: where ours comes from; `tuned`: whether it was
# tuned on trials and on which, or "no" and how it was chosen. Git history: every configured value
# below still has the value it was first committed with, except sim4's passages (noted).
unstated:
  - name: user's base speed v_o (eq. 3.5-3.6) [m/s]
    config: sim_input.yaml speed
    tuned: "no: chosen from the 20 s limit and the layout"
    source: chosen to cover the ~0.56 m from the start to a cube in ~6 s of the 20 s limit
  - name: success radius ("a certain threshold", 3.4) [m]
    config: trial_supervisor.yaml success_radius
    tuned: "no: chosen from the cube's size"
    source: ours, 2 cm, a fraction of the 7 cm cube the fingers must close around
  - name: target height above the cube's top face ("pick pose on top of them", 3.1) [m]
    config: trial_supervisor.yaml pick_offset
    tuned: "no: chosen from the autonomous pick"
    source: ours, the height the autonomous pick descends from (grasp centre at the cube's centre)
  - name: gripper start height, thesis suite ("just above the table", 3.1) [m]
    config: experiments/thesis.yaml launch_args.start_z
    tuned: "no: chosen from the thesis's text and the fingers' geometry; with the planar CA it makes every SC to CA trial fail (the findings' by_construction)"
    source: finger tips (2 cm below the grasp centre) 2 cm above the table; the workspace's floor
  - name: gripper start height, physical suite [m]
    config: worlds/sim1_central.yaml robot.gripper_start
    tuned: "no: chosen as the targets' height, so no architecture has to move z"
    source: the targets' height (z 0.12), every world alike
  - name: 'passage width, sim3 and sim4 (Fig. 3.13: "just big enough") [m]'
    value: 0.20
    tuned: "no: one rule from the CA's footprint; sim4's were once widened to 0.24 m after the Hybrid failed at 0.20 m (tuned on sim4's outcome), and reverted to the rule (issue 14)"
    source: one rule for both worlds, 2 x the CA's inscribed radius + 3 cm a side (worlds/sim3.yaml, sim4.yaml)
  - name: obstacle height; cube side; distances on the table [m]
    value: "0.25; 0.07; cubes 0.95 m out, 0.25 m to either side; start 0.40 m out"
    tuned: "no: chosen from Fig. 3.4 and the UR10's reach"
    source: Fig. 3.4's layout; the obstacle taller than the cubes (3.4); UR10 reach
  - name: SC profile of sim3 and sim4 (the thesis names it only for sim1, sim2)
    value: not_attracted (both suites)
    tuned: "no: chosen from the thesis's text"
    source: not attracted, as sim2, whose user sim3/sim4 refine (3.5)
  - name: sim1's input rate (thesis 10 Hz)
    value: 60 Hz (the control tick)
    tuned: "no: the same command sequence as the thesis's"
    source: the held command answers every 60 Hz tick; the same command sequence as 10 Hz
  - name: SC cost, always attracted (linear, delta, constant)
    config: sc.yaml profiles.always_attracted.linear, profiles.always_attracted.delta, profiles.always_attracted.constant
    tuned: "no: taken from [18]"
    source: Javdani et al. [18], reference implementation's defaults
  - name: SC cost, not attracted (linear, delta, constant)
    config: sc.yaml profiles.not_attracted.linear, profiles.not_attracted.delta, profiles.not_attracted.constant
    tuned: "no: set with the SC core, before the experiment runner existed; a lower slope than [18]'s as 2.2 asks"
    source: ours, "a lower alpha than the original" (2.2)
  - name: SC gains m_far, m_close (not attracted; always attracted 1, 1)
    config: sc.yaml profiles.not_attracted.m_far, profiles.not_attracted.m_close
    tuned: "no: set with the SC core, before the experiment runner existed; ordered as 2.2 asks"
    source: ours, m_far < m_close as 2.2 requires
  - name: robot cost multiplier (assistance = -grad Q / this)
    config: sc.yaml robot_cost_multiplier
    tuned: "no: taken from [18]"
    source: Javdani et al. [18], reference implementation
  - name: SC apply_time, max_prob, near_distance
    config: sc.yaml apply_time, max_prob, near_distance
    tuned: "no: apply_time, max_prob from [18]; near_distance chosen from the success radius (the same 2 cm)"
    source: Javdani et al. [18] (apply_time, max_prob); near_distance ours (no jitter at the target)
  - name: CA inscribed radius, inflation radius [m], cost scaling factor [1/m]
    config: ca.yaml inscribed_radius, inflation_radius, cost_scaling_factor
    tuned: "no: inscribed radius from the gripper's geometry, scaling factor costmap_2d's default; the inflation radius set with the CA core, before the CA node existed (no trial could run it)"
    source: gripper radius 0.055 + 1.5 cm for 1 cm cells; costmap_2d's default scaling factor
  - name: CA sampling (v_min, v_max [m/s], samples, t_max [s], t_samples)
    config: ca.yaml v_min, v_max, samples, t_max, t_samples
    tuned: "no: chosen from the commands' speeds"
    source: ours, covering the commands' speeds (<= 0.2 m/s) in 0.02 m/s steps, 1 s look-ahead
  - name: CA weights c_scale, u_scale (eq. 2.28)
    config: ca.yaml c_scale, u_scale
    tuned: "yes: on sim1's central obstacle (a world the findings judge), in the CA's unit tests (the sampler on a costmap of it, before the CA node existed): a command straight at it is turned aside and still progresses, one passing clear is left alone; not on trials, counts or times"
    source: ours (eq. 2.28 gives no weights)
  - name: costmap resolution [m]
    config: octomap.yaml resolution
    tuned: "no: chosen from the package's design"
    source: the package's design (1-2 cm)
  - name: blend sigmoid k, alpha_thresh [rad], h (eq. 2.30)
    config: blend.yaml k, alpha_thresh, h
    tuned: "no: chosen for the sigmoid's shape, set with the blend core before the blend node existed (no trial could run it)"
    source: ours, w_ca ~1 above 45 deg, 0.5 at 22.5 deg
  - name: blend angle of a CA stop [rad]
    config: blend.yaml stop_angle
    tuned: "no: eq. 2.29 is undefined there; a stop counts as full intervention"
    source: ours, a CA stop is full intervention (eq. 2.29 is undefined for a zero v_ca)
