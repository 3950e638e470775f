<!-- The whole system on the simulated UR10 (thesis Fig. 2.4, 3.2): simulator + camera, perception,
     input, shared control, collision avoidance, blend and the trial supervisor. Headless by
     default; a simulated trial ends by itself (the supervisor is required) and the launch exits.
     The nodes do not know the architecture: `arch` only decides which run and what is remapped. -->
<launch>
  <arg name="arch" default="hybrid" doc="none | sc | direct (SC to CA) | hybrid | hybrid_goal (hybrid with a goal-aware CA, hybrid_sa.control.goal_aware)"/>
  <arg name="world" default="sim1_central" doc="a world under config/worlds/, or a path to a .yaml"/>
  <arg name="input" default="sim_tick" doc="sim_once | sim_tick | sim_periodic | myo | keyboard"/>
  <arg name="goal" default="box0" doc="the simulated user's goal: box0 | box1"/>
  <arg name="error" default="0" doc="i of eq. 3.4: the user's error is i * 7 degrees, -2..2"/>
  <arg name="switch_to" default="" doc="the simulated user re-aims at this goal halfway (box0 | box1; empty: no switch); success is judged on it"/>
  <arg name="sc_profile" default="$(eval 'always_attracted' if input == 'sim_once' else 'not_attracted')"
       doc="always_attracted | not_attracted (config/sc.yaml)"/>
  <arg name="operator" default="" doc="input:=myo: a simulated person drives the MYO control, this profile (config/operators/: steady, slow, erratic, or a .yaml path); empty: a real MYO or myo_replay"/>
  <arg name="operator_seed" default="0" doc="operator: the seed of its random draws (a non-negative integer)"/>
  <arg name="lockstep" default="$(eval input not in ('myo', 'keyboard') or operator != '')"
       doc="the simulator waits for each tick's command (off by default for a human: wall-clock rate)"/>
  <arg name="myo_imu" default="/myo_raw/myo_imu" doc="input:=myo: the MYO driver's sensor_msgs/Imu (ros_myo)"/>
  <arg name="myo_gesture" default="/myo_raw/myo_gest_str" doc="input:=myo: its std_msgs/String pose names"/>
  <arg name="myo_replay" default="" doc="input:=myo: replay this recording (name under config/recordings/ or a path) instead of a driver"/>
  <arg name="planar" default="false" doc="input:=myo: no z (the first MYO experiment, 3.6.1)"/>
  <arg name="end_at_radius" default="true" doc="input:=myo or keyboard: reaching the 3 cm ends the trial (3.6.2); false: only the user's pick does (3.6.1)"/>
  <arg name="record" default="false" doc="record one bag per trial into results/bags/"/>
  <arg name="status_file" default="" doc="the trial supervisor writes whether the trials ran here (scripts/run_sim)"/>
  <arg name="results" default="$(find hybrid_sa)/results" doc="where trial data and bags go"/>
  <arg name="trial_name" default="$(eval '_'.join([arch, world.split('/')[-1][:-5] if world.endswith('.yaml') else world, input, goal, str(error)]))"
       doc="the trial's file stem under results/series/ (a world given as a path: its file stem, hybrid_sa.protocol.world.world_stem)"/>
  <arg name="trials" default="" doc="several trials in one launch, 'goal:error ...' (run_experiments --batch); empty: one trial of goal and error"/>
  <arg name="obstacles" default="blocking" doc="blocking (physics) | ghost (the robot passes through, overlaps counted; thesis 3.5)"/>
  <arg name="ca_planar" default="false" doc="true: v_ca's z is zero (the thesis's planar CA); false: the CA passes its input's z"/>
  <arg name="user_z" default="false" doc="simulated input: the user also controls z, aiming at the grasp target in 3D (3.6.2)"/>
  <arg name="map" default="static" doc="static: the thesis's map, built once from the first cloud (2.3.1); live: a frame every few ticks, self-filtered, inserted, the CA on the newest map (config/maps/live.yaml)"/>
  <arg name="ca_mode" default="planar" doc="planar (the thesis's 2D CA) | volumetric (3D cost and arm check, config/ca.yaml)"/>
  <arg name="ca_input" default="$(eval 'v_sc' if arch == 'direct' else 'v_in')"
       doc="what the CA is fed: v_sc (direct, Fig. 3.2) or v_in (hybrid, Fig. 2.3); v_sc in hybrid is an ablation"/>
  <arg name="start_z" default="0.0" doc="[m] gripper start height; 0: the world's gripper_start (thesis protocol: 0.04)"/>
  <arg name="gui" default="false" doc="PyBullet GUI window"/>
  <arg name="rviz" default="false" doc="rviz with config/hybrid_sa.rviz"/>
  <arg name="params" default="" doc="a YAML file {node name: {parameter: value}} loaded after every node's config (run_experiments sweep: a point's values); empty: none"/>
  <arg name="provenance" default="" doc="a provenance record file for the trials' JSON and the bag's sidecar (run_experiments passes its own); empty: the supervisor collects one"/>

  <!-- The arguments are checked before anything starts: a bad one ends roslaunch (exit 1) with
       "Invalid <arg> tag: 'sim.launch: <arg>:=<value>: valid ...'". `worlds` lists config/worlds/
       (a unit test keeps it so); a world given as a path to a .yaml is checked as a file by the nodes, and
       every world as a scene by ur_control at its start (hybrid_sa.sim.world_check: exit 2, the field named). Then
       the address (address_check.launch: no ROS_HOSTNAME or ROS_IP, no launch). -->
  <arg name="worlds" value="sim1_central sim1_side sim3 sim4 myo1 myo2 myo3 wall_over forearm_post cube_top sim3_mirror sim4_mirror gen00 gen01 gen02 gen03 gen04 gen05 gen06 gen07 gen08 gen09 gen10 gen11 gen12 gen13 gen14 gen15 gen16 gen17 gen18 gen19 gen20 gen21 gen22 gen23 held00 held01 held02 held03 held04 held05 held06 held07 held08 held09 held10 held11 dyn_slide05 dyn_slide10 dyn_slide20 dyn_appear dyn_removed"/>
  <arg name="operators" value="erratic slow steady"/>
  <arg name="arg_problems" value="$(eval '; '.join(m for m, bad in [
    ('arch:=%s: valid none, sc, direct, hybrid, hybrid_goal' % arch, arch not in ('none', 'sc', 'direct', 'hybrid', 'hybrid_goal')),
    ('world:=%s: valid %s, or a path to a .yaml' % (world, worlds.replace(' ', ', ')),
     world not in worlds.split() and not str(world).endswith('.yaml')),
    ('input:=%s: valid sim_once, sim_tick, sim_periodic, myo, keyboard' % input,
     input not in ('sim_once', 'sim_tick', 'sim_periodic', 'myo', 'keyboard')),
    ('goal:=%s: valid box0, box1' % goal, goal not in ('box0', 'box1')),
    ('error:=%s: valid -2, -1, 0, 1, 2' % error, str(error) not in ('-2', '-1', '0', '1', '2')),
    ('switch_to:=%s: valid empty, box0, box1' % switch_to, switch_to not in ('', 'box0', 'box1')),
    ('sc_profile:=%s: valid always_attracted, not_attracted' % sc_profile,
     sc_profile not in ('always_attracted', 'not_attracted')),
    ('obstacles:=%s: valid blocking, ghost' % obstacles, obstacles not in ('blocking', 'ghost')),
    ('ca_input:=%s: valid v_in, v_sc' % ca_input, ca_input not in ('v_in', 'v_sc')),
    ('ca_mode:=%s: valid planar, volumetric' % ca_mode, ca_mode not in ('planar', 'volumetric')),
    ('map:=%s: valid static, live' % map, map not in ('static', 'live')),
    ('operator:=%s: valid %s, or a path to a .yaml; only with input:=myo and no myo_replay' % (operator, operators.replace(' ', ', ')),
     operator != '' and (input != 'myo' or myo_replay != '' or (operator not in operators.split() and not str(operator).endswith('.yaml')))),
    ('operator_seed:=%s: valid a non-negative integer' % operator_seed, not str(operator_seed).isdigit()),
    ('start_z:=%s: valid 0, or a height in [0.04, 0.8] m' % start_z,
     not (str(start_z).replace('.', '', 1).isdigit() and (float(start_z) == 0 or 0.04 &lt;= float(start_z) &lt;= 0.8))),
    ('params:=%s: valid a path to a .yaml file, or empty' % params,
     params != '' and not str(params).endswith('.yaml')),
    ('trials:=%s: valid entries goal:error, goal box0 or box1, error -2..2' % trials,
     not set(trials.split()) &lt;= set('%s:%d' % (g, i) for g in ('box0', 'box1') for i in range(-2, 3))),
    ] + [('%s:=%s: valid true, false' % (n, v), str(v).lower() not in ('true', 'false'))
         for n, v in (('lockstep', lockstep), ('planar', planar), ('user_z', user_z), ('end_at_radius', end_at_radius), ('record', record), ('ca_planar', ca_planar),
                      ('gui', gui), ('rviz', rviz))]
    if bad))"/>
  <arg name="args_checked" value="$(eval {}['sim.launch: ' + arg_problems] if arg_problems else 'ok')"/>
  <include file="$(find hybrid_sa)/launch/address_check.launch"><arg name="launch" value="sim.launch"/></include>

  <param name="use_sim_time" value="true"/>
  <param name="lockstep" value="$(arg lockstep)"/>

  <!-- Final stage of each architecture (Fig. 3.2) feeds the simulator. -->
  <arg name="ur_input" value="$(eval {'none': '/user/cmd_vel', 'sc': '/sc/cmd_vel', 'direct': '/ca/cmd_vel', 'hybrid': '/blend/cmd_vel', 'hybrid_goal': '/blend/cmd_vel'}[arch])"/>
  <!-- With `trials`, the first trial's goal and error come from its first entry. -->
  <arg name="first_goal" value="$(eval trials.split()[0].split(':')[0] if trials else goal)"/>
  <arg name="first_error" value="$(eval trials.split()[0].split(':')[1] if trials else error)"/>
  <!-- hybrid_goal is hybrid's graph (Fig. 2.3) with the CA's goal_aware mode (it reads sc/belief). -->
  <arg name="blended" value="$(eval arch in ('hybrid', 'hybrid_goal'))"/>
  <arg name="with_sc" value="$(eval arch in ('sc', 'direct', 'hybrid', 'hybrid_goal'))"/>
  <arg name="with_ca" value="$(eval arch in ('direct', 'hybrid', 'hybrid_goal'))"/>

  <!-- Simulator, RGB-D camera and time. It waits for the goals and the first map before the first tick. -->
  <node pkg="hybrid_sa" type="ur_control" name="ur_control" required="true">
    <rosparam file="$(find hybrid_sa)/config/ur_control.yaml" command="load"/>
    <param name="world" value="$(arg world)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="wait_for_trial" value="true"/>
    <param name="obstacles" value="$(arg obstacles)"/>
    <param name="start_z" value="$(arg start_z)"/>
    <rosparam param="wait_for" subst_value="true">$(eval '[/goals, /octomap/projected_map' + (', /ca/costmap' if arch in ('direct', 'hybrid', 'hybrid_goal') else '') + (', /sc/belief' if arch in ('sc', 'direct', 'hybrid', 'hybrid_goal') else '') + ']')</rosparam>
    <remap from="ur/cmd_vel" to="$(arg ur_input)"/>
  </node>

  <!-- Perception: camera cloud -> OctoMap -> projected map; camera image -> AprilTag goals. -->
  <node pkg="hybrid_sa" type="octomap" name="octomap">
    <rosparam file="$(find hybrid_sa)/config/octomap.yaml" command="load"/>
  </node>
  <node pkg="hybrid_sa" type="goal_detector" name="goal_detector">
    <rosparam file="$(find hybrid_sa)/config/goal_detector.yaml" command="load"/>
  </node>

  <!-- User input. -->
  <node if="$(eval input.startswith('sim_'))" pkg="hybrid_sa" type="sim_input" name="sim_input">
    <rosparam file="$(find hybrid_sa)/config/sim_input.yaml" command="load"/>
    <param name="mode" value="$(arg input)"/>
    <param name="world" value="$(arg world)"/>
    <param name="goal" value="$(arg first_goal)"/>
    <param name="error_index" value="$(arg first_error)"/>
    <param name="switch_to" value="$(arg switch_to)"/>
    <param name="z_control" value="$(arg user_z)"/>
  </node>

  <group if="$(eval input == 'myo')">
    <node pkg="hybrid_sa" type="myo_control" name="myo_control" output="screen">
      <rosparam file="$(find hybrid_sa)/config/myo_control.yaml" command="load"/>
      <param name="planar" value="$(arg planar)"/>
      <remap from="myo/imu" to="$(arg myo_imu)"/>
      <remap from="myo/gesture" to="$(arg myo_gesture)"/>
    </node>
    <node if="$(eval myo_replay != '')" pkg="hybrid_sa" type="imu_replay" name="imu_replay">
      <rosparam file="$(find hybrid_sa)/config/imu_replay.yaml" command="load"/>
      <param name="file" value="$(arg myo_replay)"/>
      <remap from="myo/imu" to="$(arg myo_imu)"/>
      <remap from="myo/gesture" to="$(arg myo_gesture)"/>
    </node>
    <!-- operator: a simulated person (hybrid_sa.inputs.sim_operator) watches the gripper and moves the "armband". -->
    <node if="$(eval operator != '')" pkg="hybrid_sa" type="sim_operator" name="sim_operator">
      <rosparam file="$(find hybrid_sa)/config/sim_operator.yaml" command="load"/>
      <param name="profile" value="$(arg operator)"/>
      <param name="seed" value="$(arg operator_seed)"/>
      <param name="world" value="$(arg world)"/>
      <param name="goal" value="$(arg first_goal)"/>
      <param name="planar" value="$(arg planar)"/>
      <remap from="myo/imu" to="$(arg myo_imu)"/>
      <remap from="myo/gesture" to="$(arg myo_gesture)"/>
    </node>
  </group>
  <!-- The teleop reads the launching terminal: start the launch in a terminal (output="screen"). -->
  <node if="$(eval input == 'keyboard')" pkg="hybrid_sa" type="keyboard_teleop" name="keyboard_teleop" output="screen">
    <rosparam file="$(find hybrid_sa)/config/keyboard_teleop.yaml" command="load"/>
  </node>

  <!-- Shared control (SC): goal prediction and assistance; w_sc from the blend (eq. 2.33). -->
  <node if="$(arg with_sc)" pkg="hybrid_sa" type="sc" name="sc">
    <rosparam file="$(find hybrid_sa)/config/sc.yaml" command="load"/>
    <param name="profile" value="$(arg sc_profile)"/>
    <param name="wait_for_weights" value="$(arg blended)"/>
  </node>

  <!-- Collision avoidance (CA): its input is v_in in hybrid, v_sc in direct ("SC to CA"): ca_input. -->
  <node if="$(arg with_ca)" pkg="hybrid_sa" type="ca" name="ca">
    <rosparam file="$(find hybrid_sa)/config/ca.yaml" command="load"/>
    <param name="planar" value="$(arg ca_planar)"/>
    <param name="goal_aware" value="$(eval arch == 'hybrid_goal')"/>
    <param name="ca_mode" value="$(arg ca_mode)"/>
    <remap if="$(eval ca_input == 'v_sc')" from="user/cmd_vel" to="/sc/cmd_vel"/>
  </node>
  <node if="$(arg blended)" pkg="hybrid_sa" type="blend" name="blend">
    <rosparam file="$(find hybrid_sa)/config/blend.yaml" command="load"/>
  </node>

  <!-- Ends the trial (success or time-out): the simulator stops at its last tick; prints and publishes
       the outcome, records the bag (record:=true), then ends the launch (required: also when it dies). -->
  <arg name="supervisor_required" default="true" doc="false: the launch runs on after the trial, the simulator stopped at its last tick (tests)"/>
  <node pkg="hybrid_sa" type="trial_supervisor" name="trial_supervisor" required="$(arg supervisor_required)" output="screen">
    <rosparam file="$(find hybrid_sa)/config/trial_supervisor.yaml" command="load"/>
    <param name="world" value="$(arg world)"/>
    <param name="arch" value="$(arg arch)"/>
    <param name="input" value="$(arg input)"/>
    <param name="goal" value="$(arg first_goal)"/>
    <param name="error_index" value="$(arg first_error)"/>
    <param name="results_dir" value="$(arg results)"/>
    <param name="trial_name" value="$(arg trial_name)"/>
    <param name="trials" value="$(arg trials)"/>
    <param name="switch_to" value="$(arg switch_to)"/>
    <param name="provenance" value="$(arg provenance)"/>
    <param name="launch" value="sim.launch arch:=$(arg arch) world:=$(arg world) input:=$(arg input) goal:=$(arg goal) error:=$(arg error) sc_profile:=$(arg sc_profile) lockstep:=$(arg lockstep) planar:=$(arg planar) end_at_radius:=$(arg end_at_radius) myo_replay:=$(arg myo_replay) operator:=$(arg operator) operator_seed:=$(arg operator_seed) trials:=$(arg trials)"/>
    <param name="end_launch" value="$(arg supervisor_required)"/>
    <param name="status_file" value="$(arg status_file)"/>
    <param if="$(arg record)" name="bag_dir" value="$(arg results)/bags"/>
    <!-- A human (MYO, keyboard) ends the trial with a pick, or within 3 cm (thesis 3.6.2); no time limit. -->
    <param if="$(eval input in ('myo', 'keyboard'))" name="end_on_user_pick" value="true"/>
    <param if="$(eval input in ('myo', 'keyboard'))" name="success_radius" value="0.03"/>
    <param if="$(eval input in ('myo', 'keyboard'))" name="time_limit" value="0.0"/>
    <param if="$(eval input in ('myo', 'keyboard'))" name="end_at_radius" value="$(arg end_at_radius)"/>
    <remap from="ur/cmd_vel" to="$(arg ur_input)"/>
    <remap from="myo/imu" to="$(arg myo_imu)"/>
    <remap from="myo/gesture" to="$(arg myo_gesture)"/>
    <!-- Bags (config/trial_supervisor.yaml bag_topics): no /clock, rosbag play makes it (option clock), and two
         clocks make rviz drop its tf. -->
  </node>

  <!-- map:=live: every node's live-map values over its config; before params:=, which a sweep point may set. -->
  <rosparam if="$(eval map == 'live')" file="$(find hybrid_sa)/config/maps/live.yaml" command="load"/>
  <!-- ... and the tick after a frame waits for the CA's receipt of its map (no CA: nobody uses the map) -->
  <param if="$(eval map == 'live' and arch in ('direct', 'hybrid', 'hybrid_goal'))" name="ur_control/camera/map_ack"
         value="/ca/map_taken"/>

  <!-- Last, so that its values win over every node's config (roslaunch: the last setting of a parameter). -->
  <rosparam if="$(eval params != '')" file="$(arg params)" command="load"/>

  <include if="$(arg rviz)" file="$(find hybrid_sa)/launch/rviz.launch">
    <arg name="v_out" value="$(arg ur_input)"/>
  </include>
</launch>
