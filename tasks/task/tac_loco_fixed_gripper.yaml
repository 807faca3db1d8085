# Deep Whole-Body Control baseline: gripper held at its initial width, no gripper action, no tactile input.
name: tac_loco_fixed_gripper
id: TacLoco-Go2-WX250s-FixedGripper-v0
