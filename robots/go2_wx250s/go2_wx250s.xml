<!--
  Unitree Go2 + Interbotix WidowX 250s (6 DOF) + tactile fin-pad parallel gripper, primitive collision shapes only.
  Written for tac-loco; every number is sourced in robots/README.md. Actuator gains and limits are set in code
  (src/tac_loco/robots/go2_wx250s.py), their single source of truth, so this file declares no actuators.

  Contact filtering (MuJoCo contype/conaffinity bits): 1 ground, 2 robot body, 4 tactile pads, 8 object.
  Robot body geoms touch only the ground; pads touch only the object.
-->
<mujoco model="go2_wx250s">
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>
  <option timestep="0.005" cone="elliptic" impratio="10" integrator="implicitfast"/>

  <default>
    <default class="robot">
      <geom contype="2" conaffinity="1" density="0" friction="0.8 0.02 0.01" condim="3" group="3"/>
      <joint damping="0.1" armature="0.01" frictionloss="0.0"/>
      <default class="abduction">
        <joint axis="1 0 0" range="-1.0472 1.0472" damping="0.5" frictionloss="0.1"/>
      </default>
      <default class="front_hip">
        <joint axis="0 1 0" range="-1.5708 3.4907" damping="0.5" frictionloss="0.1"/>
      </default>
      <default class="back_hip">
        <joint axis="0 1 0" range="-0.5236 4.5379" damping="0.5" frictionloss="0.1"/>
      </default>
      <default class="knee">
        <joint axis="0 1 0" range="-2.7227 -0.83776" damping="0.5" frictionloss="0.1"/>
      </default>
      <default class="thigh">
        <geom type="capsule" size="0.016" fromto="0 0 -0.02 0 0 -0.19"/>
      </default>
      <default class="calf">
        <geom type="capsule" size="0.012" fromto="0.008 0 -0.01 0.02 0 -0.185"/>
      </default>
      <default class="foot">
        <geom type="sphere" size="0.022" pos="-0.002 0 -0.213" priority="1" condim="3" friction="0.8 0.02 0.01"/>
      </default>
      <default class="arm_link">
        <geom type="capsule" contype="2" conaffinity="1"/>
      </default>
      <default class="pad">
        <!-- Compliant TPU fin pad, priority over the object so the pad's friction, solref and solimp govern
             pad-object contacts. solref in MuJoCo's direct form (-stiffness 3000 1/s^2, -damping 150 1/s): the
             randomised pad stiffness scales the first (tactile_bridge.pad_solref_stiffness), the damping stays,
             so a soft pad is not also a slow one. solimp hardens the contact from impedance 0.9 to 0.999 over
             7.5 mm: the fin yields, then bottoms out, so no stiffness lets the object sink more than ~7 mm into
             the 10 mm fin (docs/physics.md, "Gripper"). -->
        <geom type="box" size="0.033 0.005 0.0125" contype="4" conaffinity="8" priority="2" condim="4"
          friction="0.8 0.005 0.0001" solref="-3000 -150" solimp="0.9 0.999 0.0075 0.5 2"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base" pos="0 0 0.295" childclass="robot">
      <inertial pos="0.021112 0 -0.005366" quat="-0.000543471 0.713435 -0.00173769 0.700719" mass="6.921"
        diaginertia="0.107027 0.0980771 0.0244531"/>
      <freejoint name="root"/>
      <geom name="trunk" type="box" size="0.1881 0.04675 0.057"/>
      <geom name="head" type="sphere" size="0.047" pos="0.293 0 -0.06"/>

      <body name="FL_hip" pos="0.1934 0.0465 0">
        <inertial pos="-0.0054 0.00194 -0.000105" quat="0.497014 0.499245 0.505462 0.498237" mass="0.678"
          diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="FL_hip_joint" class="abduction"/>
        <body name="FL_thigh" pos="0 0.0955 0">
          <inertial pos="-0.00374 -0.0223 -0.0327" quat="0.829533 0.0847635 -0.0200632 0.551623" mass="1.152"
            diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="FL_thigh_joint" class="front_hip"/>
          <geom name="FL_thigh" class="thigh"/>
          <body name="FL_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 -0.000622121 -0.141417" quat="0.710672 0.00154099 -0.00450087 0.703508"
              mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="FL_calf_joint" class="knee"/>
            <geom name="FL_calf" class="calf"/>
            <geom name="FL_foot" class="foot"/>
          </body>
        </body>
      </body>

      <body name="FR_hip" pos="0.1934 -0.0465 0">
        <inertial pos="-0.0054 -0.00194 -0.000105" quat="0.498237 0.505462 0.499245 0.497014" mass="0.678"
          diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="FR_hip_joint" class="abduction"/>
        <body name="FR_thigh" pos="0 -0.0955 0">
          <inertial pos="-0.00374 0.0223 -0.0327" quat="0.551623 -0.0200632 0.0847635 0.829533" mass="1.152"
            diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="FR_thigh_joint" class="front_hip"/>
          <geom name="FR_thigh" class="thigh"/>
          <body name="FR_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 0.000622121 -0.141417" quat="0.703508 -0.00450087 0.00154099 0.710672"
              mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="FR_calf_joint" class="knee"/>
            <geom name="FR_calf" class="calf"/>
            <geom name="FR_foot" class="foot"/>
          </body>
        </body>
      </body>

      <body name="RL_hip" pos="-0.1934 0.0465 0">
        <inertial pos="0.0054 0.00194 -0.000105" quat="0.505462 0.498237 0.497014 0.499245" mass="0.678"
          diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="RL_hip_joint" class="abduction"/>
        <body name="RL_thigh" pos="0 0.0955 0">
          <inertial pos="-0.00374 -0.0223 -0.0327" quat="0.829533 0.0847635 -0.0200632 0.551623" mass="1.152"
            diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="RL_thigh_joint" class="back_hip"/>
          <geom name="RL_thigh" class="thigh"/>
          <body name="RL_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 -0.000622121 -0.141417" quat="0.710672 0.00154099 -0.00450087 0.703508"
              mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="RL_calf_joint" class="knee"/>
            <geom name="RL_calf" class="calf"/>
            <geom name="RL_foot" class="foot"/>
          </body>
        </body>
      </body>

      <body name="RR_hip" pos="-0.1934 -0.0465 0">
        <inertial pos="0.0054 -0.00194 -0.000105" quat="0.499245 0.497014 0.498237 0.505462" mass="0.678"
          diaginertia="0.00088403 0.000596003 0.000479967"/>
        <joint name="RR_hip_joint" class="abduction"/>
        <body name="RR_thigh" pos="0 -0.0955 0">
          <inertial pos="-0.00374 0.0223 -0.0327" quat="0.551623 -0.0200632 0.0847635 0.829533" mass="1.152"
            diaginertia="0.00594973 0.00584149 0.000878787"/>
          <joint name="RR_thigh_joint" class="back_hip"/>
          <geom name="RR_thigh" class="thigh"/>
          <body name="RR_calf" pos="0 0 -0.213">
            <inertial pos="0.00629595 0.000622121 -0.141417" quat="0.703508 -0.00450087 0.00154099 0.710672"
              mass="0.241352" diaginertia="0.0014901 0.00146356 5.31397e-05"/>
            <joint name="RR_calf_joint" class="knee"/>
            <geom name="RR_calf" class="calf"/>
            <geom name="RR_foot" class="foot"/>
          </body>
        </body>
      </body>

      <!-- WidowX 250s, base plate bolted on the trunk's top face (z = +0.057), 0.07 m ahead of the trunk centre. -->
      <body name="arm_base_link" pos="0.07 0 0.057">
        <inertial pos="-0.0380446 0.000613892 0.0193354" mass="0.538736"
          fullinertia="0.0006921 0.002115 0.002524 1.635e-05 -4.642e-05 6.998e-07"/>
        <geom name="arm_base" type="box" size="0.05 0.05 0.03" pos="-0.02 0 0.03"/>
        <body name="shoulder_link" pos="0 0 0.072">
          <inertial pos="2.23482e-05 4.14609e-05 0.0066287" mass="0.480879"
            fullinertia="0.0005557 0.000379 0.0005889 -2.2e-09 -1.225e-06 -3.561e-07"/>
          <joint name="waist" axis="0 0 1" range="-3.1416 3.1416"/>
          <body name="upper_arm_link" pos="0 0 0.03865">
            <inertial pos="0.0171605 2.725e-07 0.191323" mass="0.430811"
              fullinertia="0.003587 0.003463 0.0004566 0 -0.0004272 0"/>
            <joint name="shoulder" axis="0 1 0" range="-1.8850 1.9897"/>
            <geom name="upper_arm" class="arm_link" size="0.02" fromto="0 0 0.02 0.04975 0 0.25"/>
            <body name="upper_forearm_link" pos="0.04975 0 0.25">
              <inertial pos="0.107963 0.000115876 0" mass="0.234589"
                fullinertia="3.971e-05 0.0008878 0.000888 2.353e-06 0 0"/>
              <joint name="elbow" axis="0 1 0" range="-2.1468 1.6057"/>
              <geom name="upper_forearm" class="arm_link" size="0.018" fromto="0.02 0 0 0.175 0 0"/>
              <body name="lower_forearm_link" pos="0.175 0 0">
                <inertial pos="0.0374395 -0.00522252 0" mass="0.220991"
                  fullinertia="6.369e-05 0.0001677 0.0001834 2.292e-05 0 0"/>
                <joint name="forearm_roll" axis="1 0 0" range="-3.1416 3.1416"/>
                <geom name="lower_forearm" class="arm_link" size="0.016" fromto="0 0 0 0.065 0 0"/>
                <body name="wrist_link" pos="0.075 0 0">
                  <inertial pos="0.04236 -1.0663e-05 0.010577" mass="0.084957"
                    fullinertia="2.822e-05 3.082e-05 3.152e-05 -1.91e-08 -2.548e-06 2.3e-09"/>
                  <joint name="wrist_angle" axis="0 1 0" range="-1.7453 2.1468"/>
                  <geom name="wrist" class="arm_link" size="0.016" fromto="0.01 0 0 0.06 0 0"/>
                  <body name="gripper_link" pos="0.065 0 0">
                    <inertial pos="0.021631 2.516e-07 0.01141" mass="0.072885"
                      fullinertia="1.836e-05 2.537e-05 1.674e-05 0 -4.34e-07 0"/>
                    <joint name="wrist_rotate" axis="1 0 0" range="-3.1416 3.1416"/>
                    <geom name="gripper_housing" type="box" size="0.03 0.03 0.02" pos="0.03 0 0.0"/>
                    <!-- End effector: midway between the pad faces at their centre; 0.066 m to the stock
                         fingers_link (0.043 ee_arm + 0.023 ee_bar) plus 0.030 m to the centre of the 66 mm fins. -->
                    <body name="fingers_link" pos="0.096 0 0">
                      <inertial pos="-0.0865 0 0.005" mass="0.038539" diaginertia="2.9e-05 8e-06 2.9e-05"/>
                      <site name="ee" size="0.004"/>
                      <body name="left_finger_link">
                        <inertial pos="-0.012 0.008 0" mass="0.026246" diaginertia="5.5e-06 2.5e-06 4.5e-06"/>
                        <joint name="left_finger" type="slide" axis="0 1 0" range="0.004 0.026" damping="0.5"
                          armature="0.1"/>
                        <geom name="left_pad" class="pad" pos="0 0.005 0"/>
                        <site name="left_tactile" quat="0.70710678 0.70710678 0 0" size="0.002"/>
                      </body>
                      <body name="right_finger_link">
                        <inertial pos="-0.012 -0.008 0" mass="0.026246" diaginertia="5.5e-06 2.5e-06 4.5e-06"/>
                        <joint name="right_finger" type="slide" axis="0 1 0" range="-0.026 -0.004" damping="0.5"
                          armature="0.1"/>
                        <geom name="right_pad" class="pad" pos="0 -0.005 0"/>
                        <site name="right_tactile" quat="0.70710678 -0.70710678 0 0" size="0.002"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <!-- The fingers move as mirror images, as through the real gripper's linkage; both are driven (each with the
         gripper's PD, src/tac_loco/sim/scene.py), so the equality carries no pad load, only asymmetry. -->
    <joint name="finger_mimic" joint1="right_finger" joint2="left_finger" polycoef="0 -1 0 0 0"
      solref="0.005 1"/>
  </equality>

</mujoco>
