<!--
  Impedance Lab's MJCF of the Baxter dual-arm robot (current MuJoCo syntax; loads in MuJoCo 4.0.1).

  Numbers (bodies, poses, inertials, joints and ranges, geoms, motors) are those of the model used by the report
  "Investigating Joint- and Task-Space Impedance Controllers using Baxter Robot" (MuJoCo 1.31 syntax, by Vikash Kumar,
  Roboti LLC, after Rethink Robotics' baxter_description; BSD-3 geometry, MIT model repository).
  Changes for current MuJoCo: local coordinates are the default (coordinate= dropped), <size> and the texture-file
  materials are gone, contacts are disabled by flag (the original used collision="predefined" with no pairs), and
  the sites right_ee / left_ee mark the report's end-effector point at the origin of <arm>_gripper_base.
  Meshes are resolved against meshdir; the loader lets a caller point it elsewhere and does not need the files.
-->
<mujoco model="baxter">
  <compiler angle="radian" meshdir="meshes/" autolimits="true" />
  <option gravity="0 0 0" timestep="0.001" integrator="Euler">
    <flag contact="disable" />
  </option>
  <asset>
    <mesh name="base_link" file="torso/base_link.STL" />
    <mesh name="base_link_collision" file="torso/base_link_collision.STL" />
    <mesh name="PEDESTAL" file="base/PEDESTAL.STL" />
    <mesh name="pedestal_link_collision" file="base/pedestal_link_collision.STL" />
    <mesh name="H0" file="head/H0.STL" />
    <mesh name="H1" file="head/H1.STL" />
    <mesh name="S0" file="upper_shoulder/S0.STL" />
    <mesh name="S1" file="lower_shoulder/S1.STL" />
    <mesh name="E0" file="upper_elbow/E0.STL" />
    <mesh name="E1" file="lower_elbow/E1.STL" />
    <mesh name="W0" file="upper_forearm/W0.STL" />
    <mesh name="W1" file="lower_forearm/W1.STL" />
    <mesh name="W2" file="wrist/W2.STL" />
    <mesh name="half_round_tip" file="electric_gripper/fingers/half_round_tip.STL" />
    <mesh name="electric_gripper_base" file="electric_gripper/electric_gripper_base.STL" />
    <mesh name="extended_narrow" file="electric_gripper/fingers/extended_narrow.STL" />
    <mesh name="paddle_tip" file="electric_gripper/fingers/paddle_tip.STL" />
  </asset>
  <default>
    <geom margin="0.001" />
    <joint limited="true" />
    <default class="viz">
      <geom contype="0" conaffinity="0" group="1" type="mesh" />
    </default>
  </default>
  <worldbody>
    <light directional="false" castshadow="false" cutoff="90" exponent="1" diffuse="1 1 1" specular="0 0 0" pos="1 0 1.5" dir="-1 0 -2.5" />
    <geom name="ground" type="plane" pos="0 0 -0.925" size="4 4 .05" rgba="0.7 0.6 0.5 1" />
    <body name="base" pos="0 0 0">
      <inertial pos="0 0 0" mass="10" diaginertia="0.001 0.001 0.001" />
      <body name="collision_head_link_1" pos="0.11 0 0.75">
        <inertial pos="0 0 0" mass="0.0001" diaginertia="1e-008 1e-008 1e-008" />
        <geom type="sphere" class="viz" size="0.001" rgba="0.8 0.3 0.3 0.3" pos="0 0 0" />
        <geom type="sphere" size="0.22" rgba="0.8 0.3 0.3 0.3" pos="-0.07 -0.04 0" />
      </body>
      <body name="collision_head_link_2" pos="0.11 0 0.75">
        <inertial pos="0 0 0" mass="0.0001" diaginertia="1e-008 1e-008 1e-008" />
        <geom type="sphere" size="0.001" rgba="0.8 0.3 0.3 0.3" pos="0 0 0" />
        <geom type="sphere" size="0.22" rgba="0.8 0.3 0.3 0.3" pos="-0.07 0.04 0" />
      </body>
      <body name="torso" pos="0 0 0">
        <inertial pos="0 0 0" quat="0.997433 0.00167178 0.0715546 -0.00209003" mass="35.3365" diaginertia="1.87139 1.66268 0.779991" />
        <geom class="viz" mesh="base_link" />
        <geom type="mesh" mesh="base_link_collision" />
        <body name="pedestal" pos="0 0 0">
          <inertial pos="0 0 0" quat="0.659267 -0.259505 -0.260945 0.655692" mass="60.864" diaginertia="6.0869 5.81635 4.20915" />
          <geom class="viz" rgba="0.2 0.2 0.2 1" mesh="PEDESTAL" />
          <geom pos="-.04 0 -.8" rgba="0.2 0.2 0.2 1" type="box" size=".46 .425 .16" />
          <geom pos="0 0 -.35" rgba="0.2 0.2 0.2 1" type="capsule" size=".165 .25" />
        </body>
        <body name="head" pos="0.06 0 0.686">
          <inertial pos="0 0 0" quat="0.339345 0.850736 -0.347392 0.201027" mass="0.547767" diaginertia="0.00474065 0.00461087 0.00199949" />
          <joint name="head_pan" type="hinge" pos="0 0 0" axis="0 0 1" range="-1.5708 1.5708" />
          <geom class="viz" rgba="0.2 0.2 0.2 1" mesh="H0" />
          <body name="screen" pos="0.1227 0 0" quat="0.453099 0.542864 0.542864 0.453099">
            <inertial pos="0 0 0" quat="0.995785 0.0113501 -0.000390852 0.0910132" mass="0.440171" diaginertia="0.0040484 0.00275826 0.00150834" />
            <geom class="viz" rgba="0.5 0.1 0.1 1" mesh="H1" pos="0 0 -.03" euler="0 -1.57 0" />
            <geom class="viz" name="display" type="box" size="0.109 0.08 0.002" rgba=".9 .9 .9 1" pos="0 -0.016 0" quat="0.991445 0.130526 0 0" />
          </body>
        </body>
        <body name="right_arm_mount" pos="0.024645 -0.219645 0.118588" quat="0.923879 0 0 -0.382684">
          <inertial pos="0 0 0" mass="0.0001" diaginertia="1e-008 1e-008 1e-008" />
          <body name="right_upper_shoulder" pos="0.055695 0 0.011038">
            <inertial pos="0.01783 0.00086 0.19127" quat="0.975667 0.0673303 -0.206117 0.0325173" mass="5.70044" diaginertia="0.0498344 0.0377511 0.0331351" />
            <joint name="right_s0" type="hinge" pos="0 0 0" axis="0 0 1" range="-1.70168 1.70168" />
            <geom class="viz" rgba="0.5 0.1 0.1 1" mesh="S0" />
            <geom type="cylinder" size="0.06 0.1361" rgba="0.5 0.1 0.1 1" pos="0 0 0.1361" />
            <body name="right_lower_shoulder" pos="0.069 0 0.27035" quat="0.707107 -0.707107 0 0">
              <inertial pos="0.06845 0.00269 -0.00529" quat="0.447487 0.536948 0.56425 0.439391" mass="3.22698" diaginertia="0.0278991 0.0212327 0.0112937" />
              <joint name="right_s1" type="hinge" pos="0 0 0" axis="0 0 1" range="-2.147 1.047" />
              <geom class="viz" rgba="0.5 0.1 0.1 1" mesh="S1" />
              <geom type="cylinder" size="0.06 0.06" rgba="0.5 0.1 0.1 1" pos="0 0 0" />
              <body name="right_upper_elbow" pos="0.102 0 0" quat="0.5 0.5 0.5 0.5">
                <inertial pos="-0.00276 0.00132 0.18086" quat="0.838995 -0.0423128 -0.121287 0.52876" mass="4.31272" diaginertia="0.0287695 0.0273625 0.011409" />
                <joint name="right_e0" type="hinge" pos="0 0 0" axis="0 0 1" range="-3.05418 3.05418" />
                <geom class="viz" rgba="0.5 0.1 0.1 1" mesh="E0" />
                <geom type="cylinder" size="0.06 0.0535" rgba="0.5 0.1 0.1 1" pos="0 0 -0.0535" />
                <geom name="right_upper_elbow_visual" type="cylinder" size="0.06 0.1365" pos="0 0 0.1365" />
                <body name="right_lower_elbow" pos="0.069 0 0.26242" quat="0.5 -0.5 -0.5 -0.5">
                  <inertial pos="0.02611 0.00159 -0.01117" quat="0.440433 0.577149 0.562777 0.395221" mass="2.07206" diaginertia="0.0132096 0.00950002 0.00685697" />
                  <joint name="right_e1" type="hinge" pos="0 0 0" axis="0 0 1" range="-0.05 2.618" />
                  <geom class="viz" rgba="0.5 0.1 0.1 1" mesh="E1" />
                  <geom type="cylinder" size="0.06 0.05" rgba="0.5 0.1 0.1 1" pos="0 0 0" />
                  <body name="right_upper_forearm" pos="0.10359 0 0" quat="0.5 0.5 0.5 0.5">
                    <inertial pos="-0.00168 0.0046 0.13952" quat="0.892709 -0.0256256 0.00446984 0.449882" mass="2.24665" diaginertia="0.016916 0.0165511 0.00371123" />
                    <joint name="right_w0" type="hinge" pos="0 0 0" axis="0 0 1" range="-3.059 3.059" />
                    <geom class="viz" rgba="0.5 0.1 0.1 1" mesh="W0" />
                    <geom type="cylinder" size="0.06 0.044" rgba="0.5 0.1 0.1 1" pos="0 0 -0.044" />
                    <geom name="right_upper_forearm_visual" type="cylinder" size="0.06 0.1036" pos="0 0 0.1" />
                    <body name="right_lower_forearm" pos="0.01 0 0.2707" quat="0.5 -0.5 -0.5 -0.5">
                      <inertial pos="0.06041 0.00697 0.006" quat="0.456911 0.468526 0.475683 0.587743" mass="1.60979" diaginertia="0.00708828 0.00552689 0.00379383" />
                      <joint name="right_w1" type="hinge" pos="0 0 0" axis="0 0 1" range="-1.5708 2.094" />
                      <geom class="viz" rgba="0.5 0.1 0.1 1" mesh="W1" />
                      <geom type="cylinder" size="0.06 0.05" rgba="0.5 0.1 0.1 1" pos="0 0 0" />
                      <body name="right_wrist" pos="0.115975 0 0" quat="0.5 0.5 0.5 0.5">
                        <inertial pos="0.00198 0.00125 0.01855" quat="0.0594843 0.68926 -0.16016 0.704082" mass="0.35093" diaginertia="0.0003082 0.000269928 0.000251035" />
                        <joint name="right_w2" type="hinge" pos="0 0 0" axis="0 0 1" range="-3.059 3.059" />
                        <geom class="viz" rgba="0.1 0.1 0.1 1" mesh="W2" />
                        <geom type="cylinder" size="0.06 0.0825" rgba="0.1 0.1 0.1 1" pos="0 0 0" />
                        <body name="right_hand" pos="0 0 0.11355">
                          <inertial pos="0.01093 0.00042 -0.01532" quat="0.025365 0.814618 0.0196357 0.579109" mass="0.19125" diaginertia="0.000246058 0.000211549 0.000167391" />
                          <geom type="cylinder" size="0.04 0.0232" pos="0 0 -0.0232" />
                          <body name="right_gripper_base" pos="0 0 0.025">
                            <inertial pos="0 0 0" quat="-0.5 0.5 0.5 0.5" mass="0.3" diaginertia="3e-08 2e-08 2e-08" />
                            <geom quat="0 0 0.707107 0.707107" class="viz" mesh="electric_gripper_base" />
                            <geom size="0.029 0.05" quat="0 0 0.707107 0.707107" type="cylinder" />
                            <site name="right_gripper_end_site" pos="0 0 0.025" />
                            <site name="right_ee" pos="0 0 0" size="0.01" />
                            <body name="r_gripper_l_finger" pos="0 -0.0015 0.02">
                              <inertial pos="0 0 0" quat="0 0 0 -1" mass="0.02" diaginertia="0.01 0.01 0.01" />
                              <joint name="r_gripper_l_finger_joint" pos="0 0 0" axis="0 1 0" type="slide" range="0 0.020833" />
                              <geom class="viz" mesh="extended_narrow" euler="1.57 1.57 0" rgba="0.1 0.1 0.1 1" />
                              <geom size="0.005 0.00675 0.05635" pos="0 0.01725 0.0615" quat="0 0 0 -1" type="box" rgba="0.1 0.1 0.1 1" />
                              <geom size="0.005 0.025 0.0085" pos="-0.005 -0.003 0.0083" quat="0 0 0 -1" type="box" rgba="0.1 0.1 0.1 1" />
                              <body name="r_gripper_l_finger_tip" pos="0 0.01725 0.1127">
                                <inertial pos="0 0 0" quat="0 0 0 1" mass="0.01" diaginertia="0.01 0.01 0.01" />
                                <geom pos="-.007 -.01 0.003" class="viz" mesh="half_round_tip" euler="-1.57 0 0" />
                                <geom size="0.008 0.0185" pos="0 -0.0045 -0.015" quat="0 0 0 1" type="cylinder" />
                              </body>
                            </body>
                            <body name="r_gripper_r_finger" pos="0 0.0015 0.02">
                              <inertial pos="0 0 0" mass="0.02" diaginertia="0.01 0.01 0.01" />
                              <joint name="r_gripper_r_finger_joint" pos="0 0 0" axis="0 1 0" type="slide" range="-0.020833 0" />
                              <geom class="viz" mesh="extended_narrow" euler="1.57 -1.57 0" rgba="0.1 0.1 0.1 1" />
                              <geom size="0.005 0.00675 0.05635" pos="0 -0.01725 0.0615" type="box" rgba="0.1 0.1 0.1 1" />
                              <geom size="0.005 0.025 0.0085" pos="0.005 0.003 0.0083" type="box" rgba="0.1 0.1 0.1 1" />
                              <body name="r_gripper_r_finger_tip" pos="0 -0.01725 0.1127">
                                <inertial pos="0 0 0" mass="0.01" diaginertia="0.01 0.01 0.01" />
                                <geom pos=".007 .01 0.003" class="viz" mesh="half_round_tip" euler="-1.57 3.14 0" />
                                <geom size="0.008 0.0185" pos="0 0.0045 -0.015" type="cylinder" />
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
          </body>
        </body>
        <body name="left_arm_mount" pos="0.024645 0.219645 0.118588" quat="0.923879 0 0 0.382684">
          <inertial pos="0 0 0" mass="0.0001" diaginertia="1e-008 1e-008 1e-008" />
          <body name="left_upper_shoulder" pos="0.055695 0 0.011038">
            <inertial pos="0.01783 0.00086 0.19127" quat="0.975667 0.0673303 -0.206117 0.0325173" mass="5.70044" diaginertia="0.0498344 0.0377511 0.0331351" />
            <joint name="left_s0" type="hinge" pos="0 0 0" axis="0 0 1" range="-1.70168 1.70168" />
            <geom class="viz" rgba="0.5 0.1 0.1 1" mesh="S0" />
            <geom type="cylinder" size="0.06 0.1361" rgba="0.5 0.1 0.1 1" pos="0 0 0.1361" />
            <body name="left_lower_shoulder" pos="0.069 0 0.27035" quat="0.707107 -0.707107 0 0">
              <inertial pos="0.06845 0.00269 -0.00529" quat="0.447487 0.536948 0.56425 0.439391" mass="3.22698" diaginertia="0.0278991 0.0212327 0.0112937" />
              <joint name="left_s1" type="hinge" pos="0 0 0" axis="0 0 1" range="-2.147 1.047" />
              <geom class="viz" rgba="0.5 0.1 0.1 1" mesh="S1" />
              <geom type="cylinder" size="0.06 0.06" rgba="0.5 0.1 0.1 1" pos="0 0 0" />
              <body name="left_upper_elbow" pos="0.102 0 0" quat="0.5 0.5 0.5 0.5">
                <inertial pos="-0.00276 0.00132 0.18086" quat="0.838995 -0.0423128 -0.121287 0.52876" mass="4.31272" diaginertia="0.0287695 0.0273625 0.011409" />
                <joint name="left_e0" type="hinge" pos="0 0 0" axis="0 0 1" range="-3.05418 3.05418" />
                <geom class="viz" rgba="0.5 0.1 0.1 1" mesh="E0" />
                <geom type="cylinder" size="0.06 0.0535" rgba="0.5 0.1 0.1 1" pos="0 0 -0.0535" />
                <geom name="left_upper_elbow_visual" type="cylinder" size="0.06 0.1365" pos="0 0 0.1365" />
                <body name="left_lower_elbow" pos="0.069 0 0.26242" quat="0.5 -0.5 -0.5 -0.5">
                  <inertial pos="0.02611 0.00159 -0.01117" quat="0.440433 0.577149 0.562777 0.395221" mass="2.07206" diaginertia="0.0132096 0.00950002 0.00685697" />
                  <joint name="left_e1" type="hinge" pos="0 0 0" axis="0 0 1" range="-0.05 2.618" />
                  <geom class="viz" rgba="0.5 0.1 0.1 1" mesh="E1" />
                  <geom type="cylinder" size="0.06 0.05" rgba="0.5 0.1 0.1 1" pos="0 0 0" />
                  <body name="left_upper_forearm" pos="0.10359 0 0" quat="0.5 0.5 0.5 0.5">
                    <inertial pos="-0.00168 0.0046 0.13952" quat="0.892709 -0.0256256 0.00446984 0.449882" mass="2.24665" diaginertia="0.016916 0.0165511 0.00371123" />
                    <joint name="left_w0" type="hinge" pos="0 0 0" axis="0 0 1" range="-3.059 3.059" />
                    <geom class="viz" rgba="0.5 0.1 0.1 1" mesh="W0" />
                    <geom type="cylinder" size="0.06 0.044" rgba="0.5 0.1 0.1 1" pos="0 0 -0.044" />
                    <geom name="left_upper_forearm_visual" type="cylinder" size="0.06 0.136" pos="0 0 0.136" />
                    <body name="left_lower_forearm" pos="0.01 0 0.2707" quat="0.5 -0.5 -0.5 -0.5">
                      <inertial pos="0.06041 0.00697 0.006" quat="0.456911 0.468526 0.475683 0.587743" mass="1.60979" diaginertia="0.00708828 0.00552689 0.00379383" />
                      <joint name="left_w1" type="hinge" pos="0 0 0" axis="0 0 1" range="-1.5708 2.094" />
                      <geom class="viz" rgba="0.5 0.1 0.1 1" mesh="W1" />
                      <geom type="cylinder" size="0.06 0.05" rgba="0.5 0.1 0.1 1" pos="0 0 0" />
                      <body name="left_wrist" pos="0.115975 0 0" quat="0.5 0.5 0.5 0.5">
                        <inertial pos="0.00198 0.00125 0.01855" quat="0.0594843 0.68926 -0.16016 0.704082" mass="0.35093" diaginertia="0.0003082 0.000269928 0.000251035" />
                        <joint name="left_w2" type="hinge" pos="0 0 0" axis="0 0 1" range="-3.059 3.059" />
                        <geom class="viz" rgba="0.1 0.1 0.1 1" mesh="W2" />
                        <geom type="cylinder" size="0.06 0.0825" rgba="0.1 0.1 0.1 1" pos="0 0 0" />
                        <body name="left_hand" pos="0 0 0.11355">
                          <inertial pos="0.01093 0.00042 -0.01532" quat="0.025365 0.814618 0.0196357 0.579109" mass="0.19125" diaginertia="0.000246058 0.000211549 0.000167391" />
                          <geom type="cylinder" size="0.04 0.0232" pos="0 0 -0.0232" />
                          <body name="left_gripper_base" pos="0 0 0.025">
                            <site name="grip" pos="0.02 0 0" rgba="1 0 0 1" size="0.02 0.02 0.02" />
                            <inertial pos="0 0 0" quat="-0.5 0.5 0.5 0.5" mass="0.3" diaginertia="3e-08 2e-08 2e-08" />
                            <geom quat="0 0 0.707107 0.707107" class="viz" mesh="electric_gripper_base" />
                            <geom size="0.029 0.05" quat="0 0 0.707107 0.707107" type="cylinder" />
                            <site name="left_gripper_end_site" pos="0 0 0.025" />
                            <site name="left_ee" pos="0 0 0" size="0.01" />
                            <body name="l_gripper_l_finger" pos="0 -0.0015 0.02">
                              <inertial pos="0 0 0" quat="0 0 0 -1" mass="0.02" diaginertia="0.01 0.01 0.01" />
                              <joint name="l_gripper_l_finger_joint" pos="0 0 0" axis="0 1 0" type="slide" range="0 0.020833" />
                              <geom class="viz" mesh="extended_narrow" euler="1.57 1.57 0" rgba="0.1 0.1 0.1 1" />
                              <geom size="0.005 0.00675 0.05635" pos="0 0.01725 0.0615" quat="0 0 0 -1" type="box" rgba="0.1 0.1 0.1 1" />
                              <geom size="0.005 0.025 0.0085" pos="-0.005 -0.003 0.0083" quat="0 0 0 -1" type="box" rgba="0.1 0.1 0.1 1" />
                              <body name="l_gripper_l_finger_tip" pos="0 0.01725 0.1127">
                                <site name="grip_l" pos="0.0 0.0 0" rgba="0 1 0 1" size="0.01 0.01 0.01" />
                                <inertial pos="0 0 0" quat="0 0 0 1" mass="0.01" diaginertia="0.01 0.01 0.01" />
                                <geom pos="-.007 -.01 0.003" class="viz" mesh="half_round_tip" euler="-1.57 0 0" />
                                <geom size="0.008 0.0185" pos="0 -0.0045 -0.015" quat="0 0 0 1" type="cylinder" />
                              </body>
                            </body>
                            <body name="l_gripper_r_finger" pos="0 0.0015 0.02">
                              <inertial pos="0 0 0" mass="0.02" diaginertia="0.01 0.01 0.01" />
                              <joint name="l_gripper_r_finger_joint" pos="0 0 0" axis="0 1 0" type="slide" range="-0.020833 0" />
                              <geom class="viz" mesh="extended_narrow" euler="1.57 -1.57 0" rgba="0.1 0.1 0.1 1" />
                              <geom size="0.005 0.00675 0.05635" pos="0 -0.01725 0.0615" type="box" rgba="0.1 0.1 0.1 1" />
                              <geom size="0.005 0.025 0.0085" pos="0.005 0.003 0.0083" type="box" rgba="0.1 0.1 0.1 1" />
                              <body name="l_gripper_r_finger_tip" pos="0 -0.01725 0.1127">
                                <site name="grip_r" pos="0.0 0.0 0" rgba="0 1 0 1" size="0.01 0.01 0.01" />
                                <inertial pos="0 0 0" mass="0.01" diaginertia="0.01 0.01 0.01" />
                                <geom pos=".007 .01 0.003" class="viz" mesh="half_round_tip" euler="-1.57 3.14 0" />
                                <geom size="0.008 0.0185" pos="0 0.0045 -0.015" type="cylinder" />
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
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="right_s0" name="motor_right_s0" gear="1" />
    <motor joint="right_s1" name="motor_right_s1" gear="1" />
    <motor joint="right_e0" name="motor_right_e0" gear="1" />
    <motor joint="right_e1" name="motor_right_e1" gear="1" />
    <motor joint="right_w0" name="motor_right_w0" gear="1" />
    <motor joint="right_w1" name="motor_right_w1" gear="1" />
    <motor joint="right_w2" name="motor_right_w2" gear="1" />
    <motor joint="left_s0" name="motor_left_s0" gear="1" />
    <motor joint="left_s1" name="motor_left_s1" gear="1" />
    <motor joint="left_e0" name="motor_left_e0" gear="1" />
    <motor joint="left_e1" name="motor_left_e1" gear="1" />
    <motor joint="left_w0" name="motor_left_w0" gear="1" />
    <motor joint="left_w1" name="motor_left_w1" gear="1" />
    <motor joint="left_w2" name="motor_left_w2" gear="1" />
  </actuator>
</mujoco>
