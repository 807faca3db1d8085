# The Go2 alone tracking planar velocity commands on flat ground (plain PPO): the robot-agnostic core's check and a
# throughput comparison with Isaac Lab's and mjlab's Go2 flat tasks.
name: go2_flat
id: TacLoco-Go2-Flat-v0
