task:
  name: tac_loco
  id: TacLoco-Go2-WX250s-Tactile-v0
agent:
  num_steps_per_env: 24
  check_for_nan: true
  obs_groups:
    actor:
    - policy
    critic:
    - policy
    - privileged
    - tactile
    history:
    - history
    privileged:
    - privileged
    tactile:
    - tactile
  actor:
    class_name: tac_loco.rl.models:TacLocoActor
    head_outputs:
    - 12
    - 7
    backbone_dims:
    - 256
    head_dims:
    - - 256
      - 128
    - - 256
      - 128
    tactile_encoder_dims:
    - 128
    tactile_latent_dim: 32
    privileged_encoder_dims:
    - 256
    - 128
    history_encoder_dims:
    - 512
    - 256
    - 128
    latent_dim: 96
    activation: elu
    obs_normalization: true
    distribution_cfg:
      class_name: GaussianDistribution
      init_std: 1.0
      std_type: scalar
  critic:
    class_name: tac_loco.rl.models:TwoHeadCritic
    backbone_dims:
    - 256
    head_dims:
    - - 256
      - 128
      - 64
    - - 256
      - 128
      - 64
    activation: elu
    obs_normalization: true
  algorithm:
    class_name: tac_loco.rl.ppo:TwoStreamPPO
    reward_groups:
    - loco
    - manip
    beta_start: 0.0
    beta_end: 1.0
    beta_steps: 1800
    adaptation_interval: 20
    roa_coef_schedule:
    - 0.0
    - 0.1
    - 600
    - 1400
    learning_rate: 0.001
    schedule: adaptive
    desired_kl: 0.01
    clip_param: 0.2
    gamma: 0.99
    lam: 0.95
    num_learning_epochs: 5
    num_mini_batches: 4
    value_loss_coef: 1.0
    use_clipped_value_loss: true
    entropy_coef: 0.01
    max_grad_norm: 1.0
    action_bound_coef: 0.1
    adaptation_action_coef: 0.0
env:
  episode_length_s: 8.5
  actions:
    legs:
      params: {}
      joint_names:
      - FL_hip_joint
      - FL_thigh_joint
      - FL_calf_joint
      - FR_hip_joint
      - FR_thigh_joint
      - FR_calf_joint
      - RL_hip_joint
      - RL_thigh_joint
      - RL_calf_joint
      - RR_hip_joint
      - RR_thigh_joint
      - RR_calf_joint
      scale: 0.25
      use_default_offset: true
      clip: null
    arm:
      params: {}
      joint_names:
      - waist
      - shoulder
      - elbow
      - forearm_roll
      - wrist_angle
      - wrist_rotate
      scale: 0.25
      use_default_offset: true
      clip: null
    gripper:
      params: {}
      joint_names:
      - left_finger
      scale: 0.006
      use_default_offset: true
      clip:
      - -1.0
      - 1.0
  observations:
    policy:
      terms:
        base_ang_vel:
          params: {}
          noise:
            low: -0.2
            high: 0.2
          clip: null
          scale: 1.0
          history_length: 0
        joint_pos:
          params:
            joint_names:
            - FL_hip_joint
            - FL_thigh_joint
            - FL_calf_joint
            - FR_hip_joint
            - FR_thigh_joint
            - FR_calf_joint
            - RL_hip_joint
            - RL_thigh_joint
            - RL_calf_joint
            - RR_hip_joint
            - RR_thigh_joint
            - RR_calf_joint
            - waist
            - shoulder
            - elbow
            - forearm_roll
            - wrist_angle
            - wrist_rotate
            - left_finger
          noise:
            low: -0.01
            high: 0.01
          clip: null
          scale: 1.0
          history_length: 0
        joint_vel:
          params:
            joint_names:
            - FL_hip_joint
            - FL_thigh_joint
            - FL_calf_joint
            - FR_hip_joint
            - FR_thigh_joint
            - FR_calf_joint
            - RL_hip_joint
            - RL_thigh_joint
            - RL_calf_joint
            - RR_hip_joint
            - RR_thigh_joint
            - RR_calf_joint
            - waist
            - shoulder
            - elbow
            - forearm_roll
            - wrist_angle
            - wrist_rotate
            - left_finger
          noise:
            low: -1.5
            high: 1.5
          clip: null
          scale: 0.05
          history_length: 0
        projected_gravity:
          params: {}
          noise:
            low: -0.05
            high: 0.05
          clip: null
          scale: 1.0
          history_length: 0
        last_action:
          params: {}
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
        velocity_command:
          params:
            command_name: base_velocity
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
        ee_position_command:
          params:
            command_name: ee_position
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
      concatenate: true
      history_length: null
      enable_corruption: true
    tactile:
      terms:
        maps:
          params: {}
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
      concatenate: true
      history_length: null
      enable_corruption: false
    history:
      terms:
        base_ang_vel:
          params: {}
          noise:
            low: -0.2
            high: 0.2
          clip: null
          scale: 1.0
          history_length: 0
        joint_pos:
          params:
            joint_names:
            - FL_hip_joint
            - FL_thigh_joint
            - FL_calf_joint
            - FR_hip_joint
            - FR_thigh_joint
            - FR_calf_joint
            - RL_hip_joint
            - RL_thigh_joint
            - RL_calf_joint
            - RR_hip_joint
            - RR_thigh_joint
            - RR_calf_joint
            - waist
            - shoulder
            - elbow
            - forearm_roll
            - wrist_angle
            - wrist_rotate
            - left_finger
          noise:
            low: -0.01
            high: 0.01
          clip: null
          scale: 1.0
          history_length: 0
        joint_vel:
          params:
            joint_names:
            - FL_hip_joint
            - FL_thigh_joint
            - FL_calf_joint
            - FR_hip_joint
            - FR_thigh_joint
            - FR_calf_joint
            - RL_hip_joint
            - RL_thigh_joint
            - RL_calf_joint
            - RR_hip_joint
            - RR_thigh_joint
            - RR_calf_joint
            - waist
            - shoulder
            - elbow
            - forearm_roll
            - wrist_angle
            - wrist_rotate
            - left_finger
          noise:
            low: -1.5
            high: 1.5
          clip: null
          scale: 0.05
          history_length: 0
        projected_gravity:
          params: {}
          noise:
            low: -0.05
            high: 0.05
          clip: null
          scale: 1.0
          history_length: 0
        last_action:
          params: {}
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
      concatenate: true
      history_length: 10
      enable_corruption: true
    privileged:
      terms:
        body_mass:
          params:
            body: base
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
        ee_mass:
          params:
            body: fingers_link
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
        base_lin_vel:
          params: {}
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
        joint_torque:
          params:
            joint_names:
            - FL_hip_joint
            - FL_thigh_joint
            - FL_calf_joint
            - FR_hip_joint
            - FR_thigh_joint
            - FR_calf_joint
            - RL_hip_joint
            - RL_thigh_joint
            - RL_calf_joint
            - RR_hip_joint
            - RR_thigh_joint
            - RR_calf_joint
            - waist
            - shoulder
            - elbow
            - forearm_roll
            - wrist_angle
            - wrist_rotate
            - left_finger
          noise: null
          clip: null
          scale: 0.05
          history_length: 0
        feet_contact:
          params:
            threshold: 1.0
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
        ee_position:
          params: {}
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
        ee_orientation:
          params: {}
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
        ee_lin_vel:
          params: {}
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
        ee_ang_vel:
          params: {}
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
        object_position:
          params: {}
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
        object_velocity:
          params: {}
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
        grasp_forces:
          params: {}
          noise: null
          clip: null
          scale: 0.1
          history_length: 0
        base_ang_vel:
          params: {}
          noise:
            low: -0.2
            high: 0.2
          clip: null
          scale: 1.0
          history_length: 0
        joint_pos:
          params:
            joint_names:
            - FL_hip_joint
            - FL_thigh_joint
            - FL_calf_joint
            - FR_hip_joint
            - FR_thigh_joint
            - FR_calf_joint
            - RL_hip_joint
            - RL_thigh_joint
            - RL_calf_joint
            - RR_hip_joint
            - RR_thigh_joint
            - RR_calf_joint
            - waist
            - shoulder
            - elbow
            - forearm_roll
            - wrist_angle
            - wrist_rotate
            - left_finger
          noise:
            low: -0.01
            high: 0.01
          clip: null
          scale: 1.0
          history_length: 0
        joint_vel:
          params:
            joint_names:
            - FL_hip_joint
            - FL_thigh_joint
            - FL_calf_joint
            - FR_hip_joint
            - FR_thigh_joint
            - FR_calf_joint
            - RL_hip_joint
            - RL_thigh_joint
            - RL_calf_joint
            - RR_hip_joint
            - RR_thigh_joint
            - RR_calf_joint
            - waist
            - shoulder
            - elbow
            - forearm_roll
            - wrist_angle
            - wrist_rotate
            - left_finger
          noise:
            low: -1.5
            high: 1.5
          clip: null
          scale: 0.05
          history_length: 0
        projected_gravity:
          params: {}
          noise:
            low: -0.05
            high: 0.05
          clip: null
          scale: 1.0
          history_length: 0
        last_action:
          params: {}
          noise: null
          clip: null
          scale: 1.0
          history_length: 0
      concatenate: true
      history_length: null
      enable_corruption: false
  rewards:
    loco:
      terms:
        lin_vel:
          params:
            command_name: base_velocity
            sigma: 0.25
          weight: 1.5
        yaw_rate:
          params:
            command_name: base_velocity
            sigma: 0.25
          weight: 1.5
        vertical_velocity:
          params: {}
          weight: -2.5
        roll_pitch_rate:
          params: {}
          weight: -0.2
        leg_torque:
          params:
            joint_names:
            - FL_hip_joint
            - FL_thigh_joint
            - FL_calf_joint
            - FR_hip_joint
            - FR_thigh_joint
            - FR_calf_joint
            - RL_hip_joint
            - RL_thigh_joint
            - RL_calf_joint
            - RR_hip_joint
            - RR_thigh_joint
            - RR_calf_joint
          weight: -2.0e-05
        leg_acceleration:
          params:
            joint_names:
            - FL_hip_joint
            - FL_thigh_joint
            - FL_calf_joint
            - FR_hip_joint
            - FR_thigh_joint
            - FR_calf_joint
            - RL_hip_joint
            - RL_thigh_joint
            - RL_calf_joint
            - RR_hip_joint
            - RR_thigh_joint
            - RR_calf_joint
          weight: -2.5e-07
        feet_air_time:
          params:
            threshold: 1.0
            target: 0.3
            scale: 25.0
          weight: 0.4
        feet_contact:
          params:
            force_cap: 10.0
          weight: 0.005
        hip_deviation:
          params:
            joint_names:
            - FL_hip_joint
            - FR_hip_joint
            - RL_hip_joint
            - RR_hip_joint
          weight: -0.4
        thigh_calf_deviation:
          params:
            joint_names:
            - FL_thigh_joint
            - FL_calf_joint
            - FR_thigh_joint
            - FR_calf_joint
            - RL_thigh_joint
            - RL_calf_joint
            - RR_thigh_joint
            - RR_calf_joint
          weight: -0.04
        action_rate:
          params:
            action_term: legs
          weight: -0.01
        action_smoothness:
          params:
            action_terms:
            - legs
          weight: -0.02
        base_height:
          params:
            target_height: 0.285
          weight: -5.0
        base_orientation:
          params: {}
          weight: -1.0
        feet_gait:
          params:
            threshold: 1.0
            sigma: 0.05
            max_error: 0.2
          weight: 0.5
    manip:
      terms:
        retention:
          params:
            distance: 0.03
            sharpness: 100.0
          weight: 5.0
        slip:
          params:
            velocity: 0.05
          weight: -0.3
        force_moderation:
          params: {}
          weight: -0.005
        ee_position_exp:
          params:
            command_name: ee_position
            sigma: 0.3
          weight: 1.5
        ee_position_l1:
          params:
            command_name: ee_position
          weight: 1.0
        action_rate:
          params:
            action_terms:
            - arm
            - gripper
          weight: -0.002
        action_smoothness:
          params:
            action_terms:
            - arm
            - gripper
          weight: -0.005
  terminations:
    trajectory_complete:
      params: {}
      time_out: true
    time_out:
      params: {}
      time_out: true
    robot_fallen:
      params:
        min_height: 0.12
        max_tilt_cos: 0.5
        contact_threshold: 1.0
      time_out: false
    object_lost:
      params:
        loss_distance: 0.05
        grace_period_s: 2.0
        reach_tolerance: 0.05
      time_out: false
  commands:
    base_velocity:
      params:
        lin_vel_x:
        - 0.1
        - 0.8
        ang_vel_z:
        - -0.5
        - 0.5
      resampling_time_range:
      - 1000000.0
      - 1000000.0
    ee_position:
      params:
        x_range:
        - 0.28
        - 0.51
        y_range:
        - -0.35
        - 0.35
        z_range:
        - -0.07
        - 0.2
        duration_range:
        - 4.0
        - 8.0
      resampling_time_range:
      - 1000000.0
      - 1000000.0
  events:
    arm_configuration:
      params:
        offset_range:
          waist:
          - -0.4
          - 0.4
          shoulder:
          - -0.25
          - 0.25
          elbow:
          - -0.25
          - 0.25
          forearm_roll:
          - -0.2
          - 0.2
          wrist_angle:
          - -0.25
          - 0.25
          wrist_rotate:
          - -0.2
          - 0.2
      mode: reset
      interval_range_s: null
    ground_friction:
      params:
        group: ground
        static_range:
        - 0.5
        - 1.5
        dynamic_range:
        - 0.4
        - 1.0
      mode: reset
      interval_range_s: null
    gripper_friction:
      params:
        group: gripper
        static_range:
        - 0.4
        - 1.2
        dynamic_range:
        - 0.3
        - 1.0
      mode: reset
      interval_range_s: null
    body_mass:
      params:
        body: base
        delta_range:
        - -0.5
        - 1.5
      mode: startup
      interval_range_s: null
    ee_mass:
      params:
        body: fingers_link
        delta_range:
        - 0.0
        - 0.5
      mode: startup
      interval_range_s: null
    leg_gains:
      params:
        joint_group: legs
        scale_range:
        - 0.9
        - 1.1
      mode: reset
      interval_range_s: null
    arm_gains:
      params:
        joint_group: arm
        scale_range:
        - 0.8
        - 1.2
      mode: reset
      interval_range_s: null
    object_pull:
      params:
        stiffness_range:
        - 0.0
        - 18.0
        damping_range:
        - 0.1
        - 0.5
        threshold_range:
        - 0.5
        - 10.0
      mode: reset
      interval_range_s: null
    tactile:
      params: {}
      mode: reset
      interval_range_s: null
  curriculum: {}
  compile_managers: false
  graph_managers: false
  scene:
    robot:
      root_body: base
      actuators:
        legs:
          joint_names:
          - FL_hip_joint
          - FL_thigh_joint
          - FL_calf_joint
          - FR_hip_joint
          - FR_thigh_joint
          - FR_calf_joint
          - RL_hip_joint
          - RL_thigh_joint
          - RL_calf_joint
          - RR_hip_joint
          - RR_thigh_joint
          - RR_calf_joint
          stiffness:
          - 60.0
          - 60.0
          - 60.0
          - 60.0
          - 60.0
          - 60.0
          - 60.0
          - 60.0
          - 60.0
          - 60.0
          - 60.0
          - 60.0
          damping:
          - 1.5
          - 1.5
          - 1.5
          - 1.5
          - 1.5
          - 1.5
          - 1.5
          - 1.5
          - 1.5
          - 1.5
          - 1.5
          - 1.5
          effort_limit:
          - 23.7
          - 23.7
          - 45.43
          - 23.7
          - 23.7
          - 45.43
          - 23.7
          - 23.7
          - 45.43
          - 23.7
          - 23.7
          - 45.43
          velocity_limit:
          - 30.1
          - 30.1
          - 15.7
          - 30.1
          - 30.1
          - 15.7
          - 30.1
          - 30.1
          - 15.7
          - 30.1
          - 30.1
          - 15.7
          armature:
          - 0.01
          - 0.01
          - 0.01
          - 0.01
          - 0.01
          - 0.01
          - 0.01
          - 0.01
          - 0.01
          - 0.01
          - 0.01
          - 0.01
        arm:
          joint_names:
          - waist
          - shoulder
          - elbow
          - forearm_roll
          - wrist_angle
          - wrist_rotate
          stiffness:
          - 20.0
          - 30.0
          - 25.0
          - 5.0
          - 6.0
          - 3.0
          damping:
          - 1.2
          - 1.8
          - 1.5
          - 0.25
          - 0.3
          - 0.15
          effort_limit:
          - 10.0
          - 20.0
          - 15.0
          - 2.0
          - 5.0
          - 1.0
          velocity_limit:
          - 3.14159
          - 3.14159
          - 3.14159
          - 3.14159
          - 3.14159
          - 3.14159
          armature:
          - 0.02
          - 0.04
          - 0.03
          - 0.005
          - 0.005
          - 0.002
        gripper:
          joint_names:
          - left_finger
          stiffness:
          - 16000.0
          damping:
          - 400.0
          effort_limit:
          - 40.0
          velocity_limit:
          - 1.0
          armature:
          - 0.1
      default_joint_pos:
        FL_hip_joint: 0.0
        FR_hip_joint: 0.0
        RL_hip_joint: 0.0
        RR_hip_joint: 0.0
        FL_thigh_joint: 0.9
        FR_thigh_joint: 0.9
        RL_thigh_joint: 0.9
        RR_thigh_joint: 0.9
        FL_calf_joint: -1.8
        FR_calf_joint: -1.8
        RL_calf_joint: -1.8
        RR_calf_joint: -1.8
        waist: 0.0
        shoulder: 0.46
        elbow: 1.06
        forearm_roll: 0.0
        wrist_angle: -1.52
        wrist_rotate: 0.0
        left_finger: 0.0135
      mimic_joints:
      - joint: right_finger
        leader: left_finger
        ratio: -1.0
        driven: true
      shape_groups:
        ground:
        - FL_foot
        - FR_foot
        - RL_foot
        - RR_foot
        gripper:
        - left_pad
        - right_pad
      ee_body: fingers_link
      grasp_joint: left_finger
    env_spacing: 2.0
    physics:
      physics_dt: 0.005
      decimation: 4
      iterations: 7
      ls_iterations: 10
      cone: elliptic
      impratio: 10.0
      enable_multiccd: true
      nconmax: 32
      njmax: 192
      contact_gap: 0.005
      ground_friction: 0.8
      use_graph: true
      solver_options: {}
      warn_on_iteration_limits: false
      max_joint_speed: 1000.0
    object:
      shape: cylinder
      size:
      - 0.015
      - 0.03
      mass: 0.05
      friction: 0.8
    sensors:
      contact_forces:
        update_period: null
        slots:
          left_pad:
            shapes:
            - left_pad
            against: object
            exclude_bodies: []
          right_pad:
            shapes:
            - right_pad
            against: object
            exclude_bodies: []
          FL_foot:
            shapes:
            - FL_foot
            against: ground
            exclude_bodies: []
          FR_foot:
            shapes:
            - FR_foot
            against: ground
            exclude_bodies: []
          RL_foot:
            shapes:
            - RL_foot
            against: ground
            exclude_bodies: []
          RR_foot:
            shapes:
            - RR_foot
            against: ground
            exclude_bodies: []
          trunk:
            shapes: null
            against: ground
            exclude_bodies:
            - FL_calf
            - FR_calf
            - RL_calf
            - RR_calf
            - left_finger_link
            - right_finger_link
        groups:
          pads:
          - left_pad
          - right_pad
          feet:
          - FL_foot
          - FR_foot
          - RL_foot
          - RR_foot
      tactile:
        update_period: 0.01
        tactile:
          update_period: 0.01
          kn: 1.0
          kd: 0.003
          f_ref: 0.0001
          tau: 0.0001
          offset: 0.0
          reference_stiffness: 52.5
          stiffness_range:
          - 5.0
          - 100.0
          offset_range:
          - 0.001
          - 0.003
          noise_std: 0.0
          dropout_prob: 0.0
          mesh_voxel_size: 0.0005
          mesh_padding: 0.005
        sites:
        - left_tactile
        - right_tactile
        pad_shapes:
        - left_pad
        - right_pad
    initial_gripper_squeeze: 0.004
    initial_pad_penetration: 0.001
  num_envs: null
seed: 1
sim:
  device: auto
play:
  steps: 500
  policy: zero
  rrd: null
  spawn: true
  logged_envs: 1
  usd: null
train:
  max_iterations: 2000
  resume: null
  fresh_envs: false
  max_minutes: 13
  log_dir: /tmp/session/logs
  run_name: bound_scratch_s1
  save_interval: 50
  logger: tensorboard
  export: true
  print_model: false
  tf32: false
  cuda_graph: true
  cuda_graph_update: true
eval:
  policy: zero
  episodes: 8000
  out: null
  plot: null
  plots_dir: null
  traces: 2
  object: null
  disturbance_n: null
  gripper_offset: null
  latent: history
