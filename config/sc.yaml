# Shared control node (thesis 2.1-2.2): goal prediction (eq. 2.15-2.20, 2.23, 2.33) and assistance. Distances in
# metres, velocities in m/s, positions in base_link.
# Generated from hybrid_sa.protocol.param_schema.SCHEMAS['sc'] by `make params`: edit the schema (each key's type,
# default, range, unit and meaning), not this file.
profile: always_attracted     # always_attracted | not_attracted: which entry of `profiles` is used
profiles:                     # cost profiles by name; the one in use overrides the top-level keys.
                              #   always_attracted: the original node of [18] (Javdani's defaults), the goals pull
                              #   the gripper every tick. not_attracted (thesis 2.2): the robot moves only while the
                              #   user commands; a lower cost per command (many small commands, each weighs less)
                              #   and m_far < m_close (a stronger help to reach the grasp target)
  always_attracted:
    linear: 2.25              # Huber cost slope (eq. 2.23's alpha)
    delta: 0.07               # [m] switch between the linear (near) and the constant (far) cost
    constant: 0.2             # cost added to every step
    m_far: 1.0                # assistance gain farther than delta from the target
    m_close: 1.0              # assistance gain within delta of the target
    attracted: true           # with u = 0, act on the last non-zero command (v_sc = u_last + a); false: v_sc = 0
                              #   and the belief sees a zero command
  not_attracted:
    linear: 1.5
    delta: 0.1
    constant: 0.1
    m_far: 2.0
    m_close: 8.0
    attracted: false
apply_time: 0.1               # [s] x' = x + u * apply_time (T^u of eq. 2.10)
max_prob: 0.99                # cap of any goal's probability; the excess is spread over the others
robot_cost_multiplier: 40.0   # the assistance -grad Q is divided by this (robot cost C^r = this * C^u)
near_distance: 0.02           # [m] below this the assistance fades linearly to zero (no jitter at the target)
threshold_enabled: false      # eq. 2.24 pick: off in the chapter-3 experiments, on in the demo
p_thresh: 0.5                 # eq. 2.24: pick when p(g) >= p(g') + p_thresh for every other goal g'
user_pick_enabled: true       # an Empty on user/pick picks the most probable goal (once per trial)
weights_max_age: 0.5          # [s] blend/weights older than this (blend not running) count as w_sc = 1 (eq. 2.33)
wait_for_weights: auto        # lockstep: tick t uses exactly the weights blend stamped with the previous tick,
                              #   waiting for them (true), or the latest (false); auto: true while blend/weights has
                              #   a connected publisher (arch:=hybrid), false otherwise
weights_wait: 0.2             # [s] wall time a tick waits for the previous tick's weights; then the latest are
                              #   used (logged). Below blend's timeout
weights_connect_timeout: 10.0  # [s] wall time; with weights expected, the goals' uniform belief (the readiness
                               #   the simulator waits for) waits this long for blend/weights to connect
max_speed: 0.5                # [m/s] a faster or non-finite user/cmd_vel is rejected (v_sc = 0 that tick); v_sc
                              #   itself is scaled down to this speed
input_timeout: 0.25           # [s] free-run: a user/cmd_vel further than this from the pose tick is missing: v_sc
                              #   = 0 that tick (a dead input node stops the gripper within this + one tick)
frame_id: base_link           # frame of v_sc and of the positions it expects
input_frames: [base_link, world, ""]  # accepted frames of goals, gripper pose and user/cmd_vel (world ==
                                      #   base_link here)
goal_publishers: [goal_detector]  # the only nodes whose goals are taken (caller id; relative names in this node's
                                  #   namespace): in ROS 1 any process can publish
