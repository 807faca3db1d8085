# Root of the Hydra config tree shared by train.py and play.py. Pick a task with task=<name> (a file in task/).
defaults:
  - task: tac_loco
  - _self_

seed: 0

env:
  num_envs: null          # null: the task's default (play: 2)

sim:
  device: auto            # auto: cuda:0 when CUDA is present, else cpu

play:
  steps: 500              # control steps (50 Hz)
  policy: zero            # zero (default-pose targets), random, or a checkpoint / exported TorchScript path
  rrd: null               # write a .rrd file here instead of spawning the viewer (headless)
  spawn: true             # spawn the rerun viewer when rrd is null
  logged_envs: 1          # how many envs to draw in 3D and plot
  usd: null               # also write a USD animation of the logged envs here

hydra:
  output_subdir: null
  run:
    dir: .
