# Root of the Hydra config tree shared by train.py and play.py. Pick a task with task=<name> (a file in task/).
defaults:
  - task: tac_loco
  - optional agent: ${task}   # the task's learner config (tac_loco.agent_cfg): agent.algorithm.learning_rate=5e-4 ...
  - optional env: ${task}     # the task's env config (tac_loco.env_tree): env.episode_length_s=15 ...
  - _self_
  - schedule: paper           # the iteration counts; schedule=short scales all of them by 0.2 (tasks/schedule/)
  - override hydra/job_logging: disabled    # keep library INFO logs (onnx export, ...) off the console
  - override hydra/hydra_logging: disabled

seed: 0

env:                      # and the task's env tree (python train.py task=<name> --cfg job prints it)
  num_envs: null          # null: play 2; train 4096 on a GPU, 4 on a CPU

sim:
  device: auto            # auto: cuda:0 when CUDA is present, else cpu

play:
  steps: 500              # control steps (50 Hz)
  policy: zero            # zero (default-pose targets), random, or a checkpoint / exported TorchScript path
  rrd: null               # write a .rrd file here instead of spawning the viewer (headless)
  spawn: true             # spawn the rerun viewer when rrd is null; no display: records to <task>_play.rrd instead
  logged_envs: 1          # how many envs to draw in 3D and plot
  usd: null               # also write a USD animation of the logged envs here

train:
  max_iterations: null    # null: 10000 on a GPU (ours: the paper gives no count), 10 on a CPU
  resume: null            # a model_<it>.pt of the same task; a last or interrupted one resumes bit for bit
  fresh_envs: false       # resume from a checkpoint without env state (an interval one): envs start new episodes
  max_minutes: null       # wall-clock budget: stop after the iteration that passes it, writing the last checkpoint
  log_dir: logs           # runs go to <log_dir>/<task name>/<run_name or time stamp>
  run_name: ""            # on a resume: go on in this run instead of the checkpoint's folder
  save_interval: 500
  logger: tensorboard
  export: ${oc.select:task.export,true}  # write policy.pt / .onnx / .json next to the last checkpoint (a task file may say no)
  print_model: false      # print the actor and critic modules at start-up
  tf32: false             # TF32 matmuls on CUDA (faster PPO update, ~1e-3 relative matmul error)
  cuda_graph: false       # CUDA only: replay each rollout (policy, env steps, storage) as one captured CUDA graph
  cuda_graph_update: false  # CUDA, one GPU: replay each PPO update (all its mini-batch steps) as one CUDA graph

eval:
  policy: zero            # zero, random, or a checkpoint / exported TorchScript path
  episodes: 8000          # the paper's count; each round resets every env, the first episode of each counts
  out: null               # write the JSON summary here (success, retention, distributions, traces, per-episode)
  plot: null              # draw the retention curve (PNG) here
  plots_dir: null         # an existing folder: retention.png, tracking_errors.png, traces.png
  traces: 2               # rollouts traced for the grasp-adaptation figure (the first envs of the first round)
  object: null            # null: the task's 30 mm cylinder; else cylinder, or unseen: sphere, strawberry, box, capsule
  disturbance_n: null     # extra random pushes on the object up to this many newtons (the paper's test: 5.6)
  gripper_offset: null    # added to the policy's gripper action, in [-2, 2] (+ opens): how much grip it needs
  latent: history         # history (deployment), or privileged: a training checkpoint's privileged encoder (ROA's PPO phase)

hydra:
  output_subdir: null
  run:
    dir: .
