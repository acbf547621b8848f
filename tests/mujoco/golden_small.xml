<mujoco model="rfrfr_rfrfr_prototype__design_3">
  <compiler angle="radian"/>

  <option timestep="0.01" tolerance="1e-10" gravity="0 -9.81 0" integrator="discrete" iterations="50">
    <flag contact="disable"/>
  </option>

  <statistic extent="1.2" center="0 -0.1 0"/>

  <visual>
    <global offwidth="1920" offheight="1080"/>
  </visual>

  <worldbody>
    <geom name="backdrop" size="1.5 1.5 0.1" pos="0 0 -0.1" type="plane" contype="0" conaffinity="0" group="2" rgba="0.93 0.93 0.95 1"/>
    <geom name="motor_axis" size="0.004 0.06" type="cylinder" contype="0" conaffinity="0" rgba="0.3 0.3 0.3 1"/>
    <camera name="front" pos="0 -0.05 1.55"/>
    <camera name="oblique" quat="0.924574 0.143248 0.348886 -0.0540543" pos="1.4 -0.6 1.6"/>
    <light name="key" castshadow="false" pos="0.3 0.8 2.5" dir="-0.0953463 -0.286039 -0.953463"/>
    <body name="motor1" quat="0.707107 0 0 -0.707107">
      <inertial pos="0 0 0" mass="0.05" diaginertia="0.0001 0.0001 0.0001"/>
      <joint name="motor1" ref="-1.5708" armature="1"/>
      <geom name="motor1/hub" size="0.01 0.006 0.012" type="box" contype="0" conaffinity="0" rgba="0.35 0.35 0.4 1" mass="0"/>
      <geom name="inner/clamp" size="0.002 0.004 0.007" type="box" contype="0" conaffinity="0" rgba="0.2 0.2 0.25 1" mass="0"/>
      <geom name="inner/rod0/clamped" size="0.001 0.0295855" pos="0.0315855 0 -0.005" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
      <geom name="inner/rod1/clamped" size="0.001 0.0295855" pos="0.0315855 0 0.005" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
      <body name="inner/rod0/seg01" pos="0.061171 0 -0.005">
        <joint name="inner/rod0/seg01/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
        <joint name="inner/rod0/seg01/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
        <joint name="inner/rod0/seg01/bend_z" stiffness="0.202521" damping="0.0405041"/>
        <geom name="inner/rod0/seg01/geom" size="0.001 0.080829" pos="0.080829 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
        <body name="inner/rod0/seg02" pos="0.161658 0 0">
          <joint name="inner/rod0/seg02/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
          <joint name="inner/rod0/seg02/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
          <joint name="inner/rod0/seg02/bend_z" stiffness="0.202521" damping="0.0405041"/>
          <geom name="inner/rod0/seg02/geom" size="0.001 0.059171" pos="0.059171 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
          <body name="inner/rod0/seg03" pos="0.118342 0 0">
            <joint name="inner/rod0/seg03/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
            <joint name="inner/rod0/seg03/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
            <joint name="inner/rod0/seg03/bend_z" stiffness="0.202521" damping="0.0405041"/>
            <geom name="inner/rod0/seg03/geom" size="0.001 0.080829" pos="0.080829 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
            <body name="inner/rod0/seg04" pos="0.161658 0 0">
              <joint name="inner/rod0/seg04/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
              <joint name="inner/rod0/seg04/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
              <joint name="inner/rod0/seg04/bend_z" stiffness="0.202521" damping="0.0405041"/>
              <geom name="inner/rod0/seg04/geom" size="0.001 0.0295855" pos="0.0295855 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
              <body name="ee" pos="0.061171 0 0.005">
                <inertial pos="0 0 0" mass="0.218" diaginertia="0.00013 0.00013 0.00013"/>
                <geom name="ee/block" size="0.015 0.015 0.007" type="box" contype="0" conaffinity="0" rgba="0.8 0.2 0.2 1" mass="0"/>
                <site name="ee/site" size="0.004" rgba="1 0 0 1"/>
                <body name="outer_tip">
                  <inertial pos="0 0 0" mass="0.004" diaginertia="9.33333e-07 9.33333e-07 1e-07"/>
                  <joint name="ee/joint" damping="0.001"/>
                  <geom name="outer_tip/axle" size="0.004 0.035" type="cylinder" contype="0" conaffinity="0" rgba="0.6 0.6 0.65 1" mass="0"/>
                </body>
              </body>
            </body>
          </body>
          <body name="inner/spacer1" pos="0.059171 0 0.005">
            <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
            <geom name="inner/spacer1/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
          </body>
        </body>
      </body>
      <body name="inner/rod1/seg01" pos="0.061171 0 0.005">
        <joint name="inner/rod1/seg01/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
        <joint name="inner/rod1/seg01/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
        <joint name="inner/rod1/seg01/bend_z" stiffness="0.202521" damping="0.0405041"/>
        <geom name="inner/rod1/seg01/geom" size="0.001 0.080829" pos="0.080829 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
        <body name="inner/rod1/seg02" pos="0.161658 0 0">
          <joint name="inner/rod1/seg02/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
          <joint name="inner/rod1/seg02/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
          <joint name="inner/rod1/seg02/bend_z" stiffness="0.202521" damping="0.0405041"/>
          <geom name="inner/rod1/seg02/geom" size="0.001 0.059171" pos="0.059171 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
          <body name="inner/rod1/seg03" pos="0.118342 0 0">
            <joint name="inner/rod1/seg03/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
            <joint name="inner/rod1/seg03/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
            <joint name="inner/rod1/seg03/bend_z" stiffness="0.202521" damping="0.0405041"/>
            <geom name="inner/rod1/seg03/geom" size="0.001 0.080829" pos="0.080829 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
            <body name="inner/rod1/seg04" pos="0.161658 0 0">
              <joint name="inner/rod1/seg04/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
              <joint name="inner/rod1/seg04/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
              <joint name="inner/rod1/seg04/bend_z" stiffness="0.202521" damping="0.0405041"/>
              <geom name="inner/rod1/seg04/geom" size="0.001 0.0295855" pos="0.0295855 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
            </body>
          </body>
        </body>
      </body>
    </body>
    <body name="motor2" quat="0.707107 0 0 -0.707107">
      <inertial pos="0 0 0" mass="0.05" diaginertia="0.0001 0.0001 0.0001"/>
      <joint name="motor2" ref="-1.5708" armature="1"/>
      <geom name="motor2/hub" size="0.01 0.006 0.037" type="box" contype="0" conaffinity="0" rgba="0.35 0.35 0.4 1" mass="0"/>
      <geom name="outer_pos/clamp" size="0.002 0.004 0.002" pos="0 0 0.025" type="box" contype="0" conaffinity="0" rgba="0.2 0.2 0.25 1" mass="0"/>
      <geom name="outer_pos/rod0/clamped" size="0.001 0.0295855" pos="0.0315855 0 0.025" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
      <geom name="outer_neg/clamp" size="0.002 0.004 0.002" pos="0 0 -0.025" type="box" contype="0" conaffinity="0" rgba="0.2 0.2 0.25 1" mass="0"/>
      <geom name="outer_neg/rod0/clamped" size="0.001 0.0295855" pos="0.0315855 0 -0.025" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
      <body name="outer_pos/rod0/seg01" pos="0.061171 0 0.025">
        <joint name="outer_pos/rod0/seg01/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
        <joint name="outer_pos/rod0/seg01/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
        <joint name="outer_pos/rod0/seg01/bend_z" stiffness="0.202521" damping="0.0405041"/>
        <geom name="outer_pos/rod0/seg01/geom" size="0.001 0.080829" pos="0.080829 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
        <body name="outer_pos/rod0/seg02" pos="0.161658 0 0">
          <joint name="outer_pos/rod0/seg02/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
          <joint name="outer_pos/rod0/seg02/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
          <joint name="outer_pos/rod0/seg02/bend_z" stiffness="0.202521" damping="0.0405041"/>
          <geom name="outer_pos/rod0/seg02/geom" size="0.001 0.059171" pos="0.059171 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
          <body name="outer_pos/rod0/seg03" pos="0.118342 0 0">
            <joint name="outer_pos/rod0/seg03/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
            <joint name="outer_pos/rod0/seg03/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
            <joint name="outer_pos/rod0/seg03/bend_z" stiffness="0.202521" damping="0.0405041"/>
            <geom name="outer_pos/rod0/seg03/geom" size="0.001 0.080829" pos="0.080829 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
            <body name="outer_pos/rod0/seg04" pos="0.161658 0 0">
              <joint name="outer_pos/rod0/seg04/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
              <joint name="outer_pos/rod0/seg04/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
              <joint name="outer_pos/rod0/seg04/bend_z" stiffness="0.202521" damping="0.0405041"/>
              <geom name="outer_pos/rod0/seg04/geom" size="0.001 0.0295855" pos="0.0295855 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
            </body>
          </body>
          <body name="outer_pos/spacer1" pos="0.059171 0 0">
            <inertial pos="0 0 0" mass="0.002" diaginertia="8.66667e-09 6.83333e-09 1.01667e-08"/>
            <geom name="outer_pos/spacer1/geom" size="0.0025 0.003 0.002" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
          </body>
        </body>
      </body>
      <body name="outer_neg/rod0/seg01" pos="0.061171 0 -0.025">
        <joint name="outer_neg/rod0/seg01/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
        <joint name="outer_neg/rod0/seg01/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
        <joint name="outer_neg/rod0/seg01/bend_z" stiffness="0.202521" damping="0.0405041"/>
        <geom name="outer_neg/rod0/seg01/geom" size="0.001 0.080829" pos="0.080829 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
        <body name="outer_neg/rod0/seg02" pos="0.161658 0 0">
          <joint name="outer_neg/rod0/seg02/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
          <joint name="outer_neg/rod0/seg02/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
          <joint name="outer_neg/rod0/seg02/bend_z" stiffness="0.202521" damping="0.0405041"/>
          <geom name="outer_neg/rod0/seg02/geom" size="0.001 0.059171" pos="0.059171 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
          <body name="outer_neg/rod0/seg03" pos="0.118342 0 0">
            <joint name="outer_neg/rod0/seg03/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
            <joint name="outer_neg/rod0/seg03/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
            <joint name="outer_neg/rod0/seg03/bend_z" stiffness="0.202521" damping="0.0405041"/>
            <geom name="outer_neg/rod0/seg03/geom" size="0.001 0.080829" pos="0.080829 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
            <body name="outer_neg/rod0/seg04" pos="0.161658 0 0">
              <joint name="outer_neg/rod0/seg04/twist" stiffness="0.155785" armature="1e-07" damping="0.031157" axis="1 0 0"/>
              <joint name="outer_neg/rod0/seg04/bend_y" stiffness="0.202521" damping="0.0405041" axis="0 1 0"/>
              <joint name="outer_neg/rod0/seg04/bend_z" stiffness="0.202521" damping="0.0405041"/>
              <geom name="outer_neg/rod0/seg04/geom" size="0.001 0.0295855" pos="0.0295855 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
            </body>
          </body>
          <body name="outer_neg/spacer1" pos="0.059171 0 0">
            <inertial pos="0 0 0" mass="0.002" diaginertia="8.66667e-09 6.83333e-09 1.01667e-08"/>
            <geom name="outer_neg/spacer1/geom" size="0.0025 0.003 0.002" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <weld name="inner/rod1/spacer1" body1="inner/rod1/seg02" body2="inner/spacer1" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod1/tip" body1="inner/rod1/seg04" body2="ee" anchor="-0.002 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_pos/rod0/tip" body1="outer_pos/rod0/seg04" body2="outer_tip" anchor="-0.002 0 0.025" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_neg/rod0/tip" body1="outer_neg/rod0/seg04" body2="outer_tip" anchor="-0.002 0 -0.025" solref="0.0002" solimp="0.99 0.999"/>
  </equality>

  <actuator>
    <general name="motor1/inner_chain_angle_rad" joint="motor1" ctrlrange="-6.28319 6.28319" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000 -200"/>
    <general name="motor2/outer_chains_angle_rad" joint="motor2" ctrlrange="-6.28319 6.28319" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000 -200"/>
  </actuator>
</mujoco>
