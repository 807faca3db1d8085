task:
  name: go2_flat
  id: TacLoco-Go2-Flat-v0
agent:
  num_steps_per_env: 24
  check_for_nan: true
  obs_groups:
    actor:
    - policy
    critic:
    - critic
  actor:
    class_name: MLPModel
    hidden_dims:
    - 128
    - 128
    - 128
    activation: elu
    obs_normalization: false
    distribution_cfg:
      class_name: GaussianDistribution
      init_std: 1.0
      std_type: scalar
  critic:
    class_name: MLPModel
    hidden_dims:
    - 128
    - 128
    - 128
    activation: elu
  algorithm:
    class_name: PPO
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
env:
  episode_length_s: 20.0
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
  observations:
    policy:
      terms:
        base_lin_vel:
          params: {}
          noise:
            low: -0.1
            high: 0.1
          clip: null
          scale: 1.0
          history_length: 0
        base_ang_vel:
          params: {}
          noise:
            low: -0.2
            high: 0.2
          clip: null
          scale: 1.0
          history_length: 0
        projected_gravity:
          params: {}
          noise:
            low: -0.05
            high: 0.05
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
          noise:
            low: -1.5
            high: 1.5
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
      enable_corruption: true
    critic:
      terms:
        base_lin_vel:
          params: {}
          noise:
            low: -0.1
            high: 0.1
          clip: null
          scale: 1.0
          history_length: 0
        base_ang_vel:
          params: {}
          noise:
            low: -0.2
            high: 0.2
          clip: null
          scale: 1.0
          history_length: 0
        projected_gravity:
          params: {}
          noise:
            low: -0.05
            high: 0.05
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
          noise:
            low: -1.5
            high: 1.5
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
        track_lin_vel_xy:
          params:
            command_name: base_velocity
            std: 0.5
          weight: 1.5
        track_ang_vel_z:
          params:
            command_name: base_velocity
            std: 0.5
          weight: 0.75
        lin_vel_z:
          params: {}
          weight: -2.0
        ang_vel_xy:
          params: {}
          weight: -0.05
        joint_torques:
          params: {}
          weight: -0.0002
        joint_acc:
          params: {}
          weight: -2.5e-07
        action_rate:
          params: {}
          weight: -0.01
        feet_air_time:
          params:
            command_name: base_velocity
            threshold: 0.5
          weight: 0.25
        flat_orientation:
          params: {}
          weight: -2.5
  terminations:
    time_out:
      params: {}
      time_out: true
    base_contact:
      params:
        slot: trunk
        threshold: 1.0
      time_out: false
  commands:
    base_velocity:
      params:
        lin_vel_x:
        - -1.0
        - 1.0
        lin_vel_y:
        - -1.0
        - 1.0
        ang_vel_z:
        - -1.0
        - 1.0
      resampling_time_range:
      - 10.0
      - 10.0
  events:
    base_mass:
      params:
        body: base
        delta_range:
        - -1.0
        - 3.0
      mode: startup
      interval_range_s: null
    reset_joints:
      params:
        position_range:
        - -0.1
        - 0.1
        velocity_range:
        - 0.0
        - 0.0
      mode: reset
      interval_range_s: null
  curriculum: {}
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
      default_joint_pos:
        FL_hip_joint: 0.0
        FL_thigh_joint: 0.9
        FL_calf_joint: -1.8
        FR_hip_joint: 0.0
        FR_thigh_joint: 0.9
        FR_calf_joint: -1.8
        RL_hip_joint: 0.0
        RL_thigh_joint: 0.9
        RL_calf_joint: -1.8
        RR_hip_joint: 0.0
        RR_thigh_joint: 0.9
        RR_calf_joint: -1.8
      mimic_joints: []
      shape_groups:
        ground:
        - FL_foot
        - FR_foot
        - RL_foot
        - RR_foot
      ee_body: null
      grasp_joint: null
    env_spacing: 2.0
    physics:
      physics_dt: 0.005
      decimation: 4
      iterations: 10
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
    object: null
    sensors:
      contact_forces:
        update_period: null
        slots:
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
        groups:
          feet:
          - FL_foot
          - FR_foot
          - RL_foot
          - RR_foot
    initial_gripper_squeeze: 0.004
    initial_pad_penetration: 0.001
  num_envs: null
seed: 0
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
  max_iterations: null
  resume: null
  fresh_envs: false
  max_minutes: 2
  log_dir: /tmp/session/logs
  run_name: gpu_1221
  save_interval: 500
  logger: tensorboard
  export: true
  print_model: false
  tf32: false
eval:
  policy: zero
  episodes: 8000
  out: null
  plot: null
  plots_dir: null
  traces: 2
  object: null
  disturbance_n: null
