# The Go2 alone tracking planar velocity commands on flat ground (plain PPO): the robot-agnostic core's check and a
# throughput comparison with Isaac Lab's and mjlab's Go2 flat tasks.
name: go2_flat
id: TacLoco-Go2-Flat-v0
export: false   # the exporter (src/tac_loco/rl/export.py) writes the TAC-LOCO actor only, not rsl_rl's MLPModel
