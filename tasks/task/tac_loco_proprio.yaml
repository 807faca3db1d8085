# No tactile observation; the gripper width is still observed through joint positions.
name: tac_loco_proprio
id: TacLoco-Go2-WX250s-Proprio-v0
