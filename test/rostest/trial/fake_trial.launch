<!-- One simulated trial on the kinematic fake simulator (test/rostest/trial/fake_ur_sim.py) instead of
     PyBullet: the simulated user drives the fake directly (the `none` chain), the supervisor ends
     the trial. Same arguments as sim.launch where the runner passes them, so run_experiments can be
     tested end to end without the real simulator (arch and sc_profile are accepted and ignored). -->
<launch>
  <arg name="arch" default="none"/>
  <arg name="world" default="sim1_central"/>
  <arg name="input" default="sim_periodic"/>
  <arg name="goal" default="box0"/>
  <arg name="error" default="0"/>
  <arg name="sc_profile" default="not_attracted"/>
  <arg name="record" default="false"/>
  <arg name="results" default="$(optenv HYBRID_SA_TEST_TMP /tmp)/hybrid_sa_fake_trial"/>
  <arg name="trial_name" default="fake_$(arg world)_$(arg input)_$(arg goal)_$(arg error)"/>
  <arg name="trials" default="" doc="several trials in this launch: goal:error ... (the runner option batch)"/>
  <arg name="required" default="true" doc="false in a rostest, whose test node must outlive the trial"/>
  <arg name="provenance" default="" doc="a provenance record file (run_experiments); empty: the supervisor collects one"/>

  <param name="use_sim_time" value="true"/>
  <param name="lockstep" value="true"/>
  <node pkg="hybrid_sa" type="fake_ur_sim.py" name="fake_ur_sim" required="$(arg required)">
    <param name="world" value="$(arg world)"/>
    <remap from="ur/cmd_vel" to="/user/cmd_vel"/>
  </node>
  <node pkg="hybrid_sa" type="sim_input" name="sim_input">
    <rosparam file="$(find hybrid_sa)/config/sim_input.yaml" command="load"/>
    <param name="mode" value="$(arg input)"/>
    <param name="world" value="$(arg world)"/>
    <param name="goal" value="$(arg goal)"/>
    <param name="error_index" value="$(arg error)"/>
  </node>
  <node pkg="hybrid_sa" type="trial_supervisor" name="trial_supervisor" required="$(arg required)" output="screen">
    <rosparam file="$(find hybrid_sa)/config/trial_supervisor.yaml" command="load"/>
    <param name="world" value="$(arg world)"/>
    <param name="arch" value="$(arg arch)"/>
    <param name="input" value="$(arg input)"/>
    <param name="goal" value="$(arg goal)"/>
    <param name="error_index" value="$(arg error)"/>
    <param name="results_dir" value="$(arg results)"/>
    <param name="trial_name" value="$(arg trial_name)"/>
    <param name="trials" value="$(arg trials)"/>
    <param name="provenance" value="$(arg provenance)"/>
    <param name="launch" value="fake_trial.launch world:=$(arg world) input:=$(arg input) goal:=$(arg goal) error:=$(arg error) trials:=$(arg trials)"/>
    <param if="$(arg record)" name="bag_dir" value="$(arg results)/bags"/>
    <param name="sim_reset" value="/fake_ur_sim/reset"/>
    <param name="end_launch" value="$(arg required)"/>
    <remap from="ur/cmd_vel" to="/user/cmd_vel"/>
  </node>
</launch>
