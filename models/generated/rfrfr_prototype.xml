<mujoco model="rfrfr_rfrfr_prototype__design_3">
  <compiler angle="radian"/>

  <option timestep="0.01" tolerance="1e-10" gravity="0 -9.81 0" integrator="discrete" iterations="50">
    <flag contact="disable"/>
  </option>

  <size nkey="1"/>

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
      <geom name="inner/clamp" size="0.002 0.004 0.017" type="box" contype="0" conaffinity="0" rgba="0.2 0.2 0.25 1" mass="0"/>
      <geom name="inner/rod0/clamped" size="0.001 0.00657455" pos="0.00857455 0 -0.015" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
      <geom name="inner/rod1/clamped" size="0.001 0.00657455" pos="0.00857455 0 -0.005" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
      <geom name="inner/rod2/clamped" size="0.001 0.00657455" pos="0.00857455 0 0.005" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
      <geom name="inner/rod3/clamped" size="0.001 0.00657455" pos="0.00857455 0 0.015" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
      <body name="inner/rod0/seg01" pos="0.0151491 0 -0.015">
        <joint name="inner/rod0/seg01/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
        <joint name="inner/rod0/seg01/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
        <joint name="inner/rod0/seg01/bend_z" stiffness="0.911342" damping="0.182268"/>
        <geom name="inner/rod0/seg01/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
        <body name="inner/rod0/seg02" pos="0.035924 0 0">
          <joint name="inner/rod0/seg02/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
          <joint name="inner/rod0/seg02/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
          <joint name="inner/rod0/seg02/bend_z" stiffness="0.911342" damping="0.182268"/>
          <geom name="inner/rod0/seg02/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
          <body name="inner/rod0/seg03" pos="0.0262982 0 0">
            <joint name="inner/rod0/seg03/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
            <joint name="inner/rod0/seg03/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
            <joint name="inner/rod0/seg03/bend_z" stiffness="0.911342" damping="0.182268"/>
            <geom name="inner/rod0/seg03/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
            <body name="inner/rod0/seg04" pos="0.035924 0 0">
              <joint name="inner/rod0/seg04/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
              <joint name="inner/rod0/seg04/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
              <joint name="inner/rod0/seg04/bend_z" stiffness="0.911342" damping="0.182268"/>
              <geom name="inner/rod0/seg04/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
              <body name="inner/rod0/seg05" pos="0.0262982 0 0">
                <joint name="inner/rod0/seg05/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                <joint name="inner/rod0/seg05/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                <joint name="inner/rod0/seg05/bend_z" stiffness="0.911342" damping="0.182268"/>
                <geom name="inner/rod0/seg05/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                <body name="inner/rod0/seg06" pos="0.035924 0 0">
                  <joint name="inner/rod0/seg06/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                  <joint name="inner/rod0/seg06/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                  <joint name="inner/rod0/seg06/bend_z" stiffness="0.911342" damping="0.182268"/>
                  <geom name="inner/rod0/seg06/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                  <body name="inner/rod0/seg07" pos="0.0262982 0 0">
                    <joint name="inner/rod0/seg07/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                    <joint name="inner/rod0/seg07/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                    <joint name="inner/rod0/seg07/bend_z" stiffness="0.911342" damping="0.182268"/>
                    <geom name="inner/rod0/seg07/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                    <body name="inner/rod0/seg08" pos="0.035924 0 0">
                      <joint name="inner/rod0/seg08/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                      <joint name="inner/rod0/seg08/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                      <joint name="inner/rod0/seg08/bend_z" stiffness="0.911342" damping="0.182268"/>
                      <geom name="inner/rod0/seg08/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                      <body name="inner/rod0/seg09" pos="0.0262982 0 0">
                        <joint name="inner/rod0/seg09/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                        <joint name="inner/rod0/seg09/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                        <joint name="inner/rod0/seg09/bend_z" stiffness="0.911342" damping="0.182268"/>
                        <geom name="inner/rod0/seg09/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                        <body name="inner/rod0/seg10" pos="0.035924 0 0">
                          <joint name="inner/rod0/seg10/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                          <joint name="inner/rod0/seg10/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                          <joint name="inner/rod0/seg10/bend_z" stiffness="0.911342" damping="0.182268"/>
                          <geom name="inner/rod0/seg10/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                          <body name="inner/rod0/seg11" pos="0.0262982 0 0">
                            <joint name="inner/rod0/seg11/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                            <joint name="inner/rod0/seg11/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                            <joint name="inner/rod0/seg11/bend_z" stiffness="0.911342" damping="0.182268"/>
                            <geom name="inner/rod0/seg11/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                            <body name="inner/rod0/seg12" pos="0.035924 0 0">
                              <joint name="inner/rod0/seg12/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                              <joint name="inner/rod0/seg12/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                              <joint name="inner/rod0/seg12/bend_z" stiffness="0.911342" damping="0.182268"/>
                              <geom name="inner/rod0/seg12/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                              <body name="inner/rod0/seg13" pos="0.0262982 0 0">
                                <joint name="inner/rod0/seg13/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                <joint name="inner/rod0/seg13/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                <joint name="inner/rod0/seg13/bend_z" stiffness="0.911342" damping="0.182268"/>
                                <geom name="inner/rod0/seg13/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                <body name="inner/rod0/seg14" pos="0.035924 0 0">
                                  <joint name="inner/rod0/seg14/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                  <joint name="inner/rod0/seg14/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                  <joint name="inner/rod0/seg14/bend_z" stiffness="0.911342" damping="0.182268"/>
                                  <geom name="inner/rod0/seg14/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                  <body name="inner/rod0/seg15" pos="0.0262982 0 0">
                                    <joint name="inner/rod0/seg15/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                    <joint name="inner/rod0/seg15/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                    <joint name="inner/rod0/seg15/bend_z" stiffness="0.911342" damping="0.182268"/>
                                    <geom name="inner/rod0/seg15/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                    <body name="inner/rod0/seg16" pos="0.035924 0 0">
                                      <joint name="inner/rod0/seg16/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                      <joint name="inner/rod0/seg16/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                      <joint name="inner/rod0/seg16/bend_z" stiffness="0.911342" damping="0.182268"/>
                                      <geom name="inner/rod0/seg16/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                      <body name="inner/rod0/seg17" pos="0.0262982 0 0">
                                        <joint name="inner/rod0/seg17/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                        <joint name="inner/rod0/seg17/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                        <joint name="inner/rod0/seg17/bend_z" stiffness="0.911342" damping="0.182268"/>
                                        <geom name="inner/rod0/seg17/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                        <body name="inner/rod0/seg18" pos="0.035924 0 0">
                                          <joint name="inner/rod0/seg18/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                          <joint name="inner/rod0/seg18/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                          <joint name="inner/rod0/seg18/bend_z" stiffness="0.911342" damping="0.182268"/>
                                          <geom name="inner/rod0/seg18/geom" size="0.001 0.00657455" pos="0.00657455 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                          <body name="ee" pos="0.0151491 0 0.015">
                                            <inertial pos="0 0 0" mass="0.218" diaginertia="0.00013 0.00013 0.00013"/>
                                            <geom name="ee/block" size="0.015 0.015 0.017" type="box" contype="0" conaffinity="0" rgba="0.8 0.2 0.2 1" mass="0"/>
                                            <site name="ee/site" size="0.004" rgba="1 0 0 1"/>
                                            <body name="outer_tip">
                                              <inertial pos="0 0 0" mass="0.004" diaginertia="9.33333e-07 9.33333e-07 1e-07"/>
                                              <joint name="ee/joint" damping="0.001"/>
                                              <geom name="outer_tip/axle" size="0.004 0.035" type="cylinder" contype="0" conaffinity="0" rgba="0.6 0.6 0.65 1" mass="0"/>
                                            </body>
                                          </body>
                                        </body>
                                      </body>
                                      <body name="inner/spacer8" pos="0.0131491 0 0.015">
                                        <inertial pos="0 0 0" mass="0.002" diaginertia="1.98667e-07 1.96833e-07 1.01667e-08"/>
                                        <geom name="inner/spacer8/geom" size="0.0025 0.003 0.017" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                                      </body>
                                    </body>
                                  </body>
                                  <body name="inner/spacer7" pos="0.0131491 0 0.015">
                                    <inertial pos="0 0 0" mass="0.002" diaginertia="1.98667e-07 1.96833e-07 1.01667e-08"/>
                                    <geom name="inner/spacer7/geom" size="0.0025 0.003 0.017" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                                  </body>
                                </body>
                              </body>
                              <body name="inner/spacer6" pos="0.0131491 0 0.015">
                                <inertial pos="0 0 0" mass="0.002" diaginertia="1.98667e-07 1.96833e-07 1.01667e-08"/>
                                <geom name="inner/spacer6/geom" size="0.0025 0.003 0.017" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                              </body>
                            </body>
                          </body>
                          <body name="inner/spacer5" pos="0.0131491 0 0.015">
                            <inertial pos="0 0 0" mass="0.002" diaginertia="1.98667e-07 1.96833e-07 1.01667e-08"/>
                            <geom name="inner/spacer5/geom" size="0.0025 0.003 0.017" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                          </body>
                        </body>
                      </body>
                      <body name="inner/spacer4" pos="0.0131491 0 0.015">
                        <inertial pos="0 0 0" mass="0.002" diaginertia="1.98667e-07 1.96833e-07 1.01667e-08"/>
                        <geom name="inner/spacer4/geom" size="0.0025 0.003 0.017" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                      </body>
                    </body>
                  </body>
                  <body name="inner/spacer3" pos="0.0131491 0 0.015">
                    <inertial pos="0 0 0" mass="0.002" diaginertia="1.98667e-07 1.96833e-07 1.01667e-08"/>
                    <geom name="inner/spacer3/geom" size="0.0025 0.003 0.017" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                  </body>
                </body>
              </body>
              <body name="inner/spacer2" pos="0.0131491 0 0.015">
                <inertial pos="0 0 0" mass="0.002" diaginertia="1.98667e-07 1.96833e-07 1.01667e-08"/>
                <geom name="inner/spacer2/geom" size="0.0025 0.003 0.017" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
              </body>
            </body>
          </body>
          <body name="inner/spacer1" pos="0.0131491 0 0.015">
            <inertial pos="0 0 0" mass="0.002" diaginertia="1.98667e-07 1.96833e-07 1.01667e-08"/>
            <geom name="inner/spacer1/geom" size="0.0025 0.003 0.017" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
          </body>
        </body>
      </body>
      <body name="inner/rod1/seg01" pos="0.0151491 0 -0.005">
        <joint name="inner/rod1/seg01/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
        <joint name="inner/rod1/seg01/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
        <joint name="inner/rod1/seg01/bend_z" stiffness="0.911342" damping="0.182268"/>
        <geom name="inner/rod1/seg01/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
        <body name="inner/rod1/seg02" pos="0.035924 0 0">
          <joint name="inner/rod1/seg02/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
          <joint name="inner/rod1/seg02/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
          <joint name="inner/rod1/seg02/bend_z" stiffness="0.911342" damping="0.182268"/>
          <geom name="inner/rod1/seg02/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
          <body name="inner/rod1/seg03" pos="0.0262982 0 0">
            <joint name="inner/rod1/seg03/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
            <joint name="inner/rod1/seg03/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
            <joint name="inner/rod1/seg03/bend_z" stiffness="0.911342" damping="0.182268"/>
            <geom name="inner/rod1/seg03/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
            <body name="inner/rod1/seg04" pos="0.035924 0 0">
              <joint name="inner/rod1/seg04/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
              <joint name="inner/rod1/seg04/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
              <joint name="inner/rod1/seg04/bend_z" stiffness="0.911342" damping="0.182268"/>
              <geom name="inner/rod1/seg04/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
              <body name="inner/rod1/seg05" pos="0.0262982 0 0">
                <joint name="inner/rod1/seg05/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                <joint name="inner/rod1/seg05/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                <joint name="inner/rod1/seg05/bend_z" stiffness="0.911342" damping="0.182268"/>
                <geom name="inner/rod1/seg05/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                <body name="inner/rod1/seg06" pos="0.035924 0 0">
                  <joint name="inner/rod1/seg06/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                  <joint name="inner/rod1/seg06/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                  <joint name="inner/rod1/seg06/bend_z" stiffness="0.911342" damping="0.182268"/>
                  <geom name="inner/rod1/seg06/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                  <body name="inner/rod1/seg07" pos="0.0262982 0 0">
                    <joint name="inner/rod1/seg07/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                    <joint name="inner/rod1/seg07/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                    <joint name="inner/rod1/seg07/bend_z" stiffness="0.911342" damping="0.182268"/>
                    <geom name="inner/rod1/seg07/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                    <body name="inner/rod1/seg08" pos="0.035924 0 0">
                      <joint name="inner/rod1/seg08/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                      <joint name="inner/rod1/seg08/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                      <joint name="inner/rod1/seg08/bend_z" stiffness="0.911342" damping="0.182268"/>
                      <geom name="inner/rod1/seg08/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                      <body name="inner/rod1/seg09" pos="0.0262982 0 0">
                        <joint name="inner/rod1/seg09/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                        <joint name="inner/rod1/seg09/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                        <joint name="inner/rod1/seg09/bend_z" stiffness="0.911342" damping="0.182268"/>
                        <geom name="inner/rod1/seg09/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                        <body name="inner/rod1/seg10" pos="0.035924 0 0">
                          <joint name="inner/rod1/seg10/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                          <joint name="inner/rod1/seg10/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                          <joint name="inner/rod1/seg10/bend_z" stiffness="0.911342" damping="0.182268"/>
                          <geom name="inner/rod1/seg10/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                          <body name="inner/rod1/seg11" pos="0.0262982 0 0">
                            <joint name="inner/rod1/seg11/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                            <joint name="inner/rod1/seg11/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                            <joint name="inner/rod1/seg11/bend_z" stiffness="0.911342" damping="0.182268"/>
                            <geom name="inner/rod1/seg11/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                            <body name="inner/rod1/seg12" pos="0.035924 0 0">
                              <joint name="inner/rod1/seg12/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                              <joint name="inner/rod1/seg12/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                              <joint name="inner/rod1/seg12/bend_z" stiffness="0.911342" damping="0.182268"/>
                              <geom name="inner/rod1/seg12/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                              <body name="inner/rod1/seg13" pos="0.0262982 0 0">
                                <joint name="inner/rod1/seg13/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                <joint name="inner/rod1/seg13/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                <joint name="inner/rod1/seg13/bend_z" stiffness="0.911342" damping="0.182268"/>
                                <geom name="inner/rod1/seg13/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                <body name="inner/rod1/seg14" pos="0.035924 0 0">
                                  <joint name="inner/rod1/seg14/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                  <joint name="inner/rod1/seg14/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                  <joint name="inner/rod1/seg14/bend_z" stiffness="0.911342" damping="0.182268"/>
                                  <geom name="inner/rod1/seg14/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                  <body name="inner/rod1/seg15" pos="0.0262982 0 0">
                                    <joint name="inner/rod1/seg15/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                    <joint name="inner/rod1/seg15/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                    <joint name="inner/rod1/seg15/bend_z" stiffness="0.911342" damping="0.182268"/>
                                    <geom name="inner/rod1/seg15/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                    <body name="inner/rod1/seg16" pos="0.035924 0 0">
                                      <joint name="inner/rod1/seg16/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                      <joint name="inner/rod1/seg16/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                      <joint name="inner/rod1/seg16/bend_z" stiffness="0.911342" damping="0.182268"/>
                                      <geom name="inner/rod1/seg16/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                      <body name="inner/rod1/seg17" pos="0.0262982 0 0">
                                        <joint name="inner/rod1/seg17/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                        <joint name="inner/rod1/seg17/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                        <joint name="inner/rod1/seg17/bend_z" stiffness="0.911342" damping="0.182268"/>
                                        <geom name="inner/rod1/seg17/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                        <body name="inner/rod1/seg18" pos="0.035924 0 0">
                                          <joint name="inner/rod1/seg18/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                          <joint name="inner/rod1/seg18/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                          <joint name="inner/rod1/seg18/bend_z" stiffness="0.911342" damping="0.182268"/>
                                          <geom name="inner/rod1/seg18/geom" size="0.001 0.00657455" pos="0.00657455 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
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
            </body>
          </body>
        </body>
      </body>
      <body name="inner/rod2/seg01" pos="0.0151491 0 0.005">
        <joint name="inner/rod2/seg01/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
        <joint name="inner/rod2/seg01/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
        <joint name="inner/rod2/seg01/bend_z" stiffness="0.911342" damping="0.182268"/>
        <geom name="inner/rod2/seg01/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
        <body name="inner/rod2/seg02" pos="0.035924 0 0">
          <joint name="inner/rod2/seg02/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
          <joint name="inner/rod2/seg02/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
          <joint name="inner/rod2/seg02/bend_z" stiffness="0.911342" damping="0.182268"/>
          <geom name="inner/rod2/seg02/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
          <body name="inner/rod2/seg03" pos="0.0262982 0 0">
            <joint name="inner/rod2/seg03/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
            <joint name="inner/rod2/seg03/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
            <joint name="inner/rod2/seg03/bend_z" stiffness="0.911342" damping="0.182268"/>
            <geom name="inner/rod2/seg03/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
            <body name="inner/rod2/seg04" pos="0.035924 0 0">
              <joint name="inner/rod2/seg04/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
              <joint name="inner/rod2/seg04/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
              <joint name="inner/rod2/seg04/bend_z" stiffness="0.911342" damping="0.182268"/>
              <geom name="inner/rod2/seg04/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
              <body name="inner/rod2/seg05" pos="0.0262982 0 0">
                <joint name="inner/rod2/seg05/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                <joint name="inner/rod2/seg05/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                <joint name="inner/rod2/seg05/bend_z" stiffness="0.911342" damping="0.182268"/>
                <geom name="inner/rod2/seg05/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                <body name="inner/rod2/seg06" pos="0.035924 0 0">
                  <joint name="inner/rod2/seg06/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                  <joint name="inner/rod2/seg06/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                  <joint name="inner/rod2/seg06/bend_z" stiffness="0.911342" damping="0.182268"/>
                  <geom name="inner/rod2/seg06/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                  <body name="inner/rod2/seg07" pos="0.0262982 0 0">
                    <joint name="inner/rod2/seg07/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                    <joint name="inner/rod2/seg07/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                    <joint name="inner/rod2/seg07/bend_z" stiffness="0.911342" damping="0.182268"/>
                    <geom name="inner/rod2/seg07/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                    <body name="inner/rod2/seg08" pos="0.035924 0 0">
                      <joint name="inner/rod2/seg08/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                      <joint name="inner/rod2/seg08/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                      <joint name="inner/rod2/seg08/bend_z" stiffness="0.911342" damping="0.182268"/>
                      <geom name="inner/rod2/seg08/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                      <body name="inner/rod2/seg09" pos="0.0262982 0 0">
                        <joint name="inner/rod2/seg09/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                        <joint name="inner/rod2/seg09/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                        <joint name="inner/rod2/seg09/bend_z" stiffness="0.911342" damping="0.182268"/>
                        <geom name="inner/rod2/seg09/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                        <body name="inner/rod2/seg10" pos="0.035924 0 0">
                          <joint name="inner/rod2/seg10/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                          <joint name="inner/rod2/seg10/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                          <joint name="inner/rod2/seg10/bend_z" stiffness="0.911342" damping="0.182268"/>
                          <geom name="inner/rod2/seg10/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                          <body name="inner/rod2/seg11" pos="0.0262982 0 0">
                            <joint name="inner/rod2/seg11/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                            <joint name="inner/rod2/seg11/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                            <joint name="inner/rod2/seg11/bend_z" stiffness="0.911342" damping="0.182268"/>
                            <geom name="inner/rod2/seg11/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                            <body name="inner/rod2/seg12" pos="0.035924 0 0">
                              <joint name="inner/rod2/seg12/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                              <joint name="inner/rod2/seg12/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                              <joint name="inner/rod2/seg12/bend_z" stiffness="0.911342" damping="0.182268"/>
                              <geom name="inner/rod2/seg12/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                              <body name="inner/rod2/seg13" pos="0.0262982 0 0">
                                <joint name="inner/rod2/seg13/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                <joint name="inner/rod2/seg13/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                <joint name="inner/rod2/seg13/bend_z" stiffness="0.911342" damping="0.182268"/>
                                <geom name="inner/rod2/seg13/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                <body name="inner/rod2/seg14" pos="0.035924 0 0">
                                  <joint name="inner/rod2/seg14/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                  <joint name="inner/rod2/seg14/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                  <joint name="inner/rod2/seg14/bend_z" stiffness="0.911342" damping="0.182268"/>
                                  <geom name="inner/rod2/seg14/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                  <body name="inner/rod2/seg15" pos="0.0262982 0 0">
                                    <joint name="inner/rod2/seg15/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                    <joint name="inner/rod2/seg15/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                    <joint name="inner/rod2/seg15/bend_z" stiffness="0.911342" damping="0.182268"/>
                                    <geom name="inner/rod2/seg15/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                    <body name="inner/rod2/seg16" pos="0.035924 0 0">
                                      <joint name="inner/rod2/seg16/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                      <joint name="inner/rod2/seg16/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                      <joint name="inner/rod2/seg16/bend_z" stiffness="0.911342" damping="0.182268"/>
                                      <geom name="inner/rod2/seg16/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                      <body name="inner/rod2/seg17" pos="0.0262982 0 0">
                                        <joint name="inner/rod2/seg17/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                        <joint name="inner/rod2/seg17/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                        <joint name="inner/rod2/seg17/bend_z" stiffness="0.911342" damping="0.182268"/>
                                        <geom name="inner/rod2/seg17/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                        <body name="inner/rod2/seg18" pos="0.035924 0 0">
                                          <joint name="inner/rod2/seg18/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                          <joint name="inner/rod2/seg18/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                          <joint name="inner/rod2/seg18/bend_z" stiffness="0.911342" damping="0.182268"/>
                                          <geom name="inner/rod2/seg18/geom" size="0.001 0.00657455" pos="0.00657455 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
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
            </body>
          </body>
        </body>
      </body>
      <body name="inner/rod3/seg01" pos="0.0151491 0 0.015">
        <joint name="inner/rod3/seg01/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
        <joint name="inner/rod3/seg01/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
        <joint name="inner/rod3/seg01/bend_z" stiffness="0.911342" damping="0.182268"/>
        <geom name="inner/rod3/seg01/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
        <body name="inner/rod3/seg02" pos="0.035924 0 0">
          <joint name="inner/rod3/seg02/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
          <joint name="inner/rod3/seg02/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
          <joint name="inner/rod3/seg02/bend_z" stiffness="0.911342" damping="0.182268"/>
          <geom name="inner/rod3/seg02/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
          <body name="inner/rod3/seg03" pos="0.0262982 0 0">
            <joint name="inner/rod3/seg03/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
            <joint name="inner/rod3/seg03/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
            <joint name="inner/rod3/seg03/bend_z" stiffness="0.911342" damping="0.182268"/>
            <geom name="inner/rod3/seg03/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
            <body name="inner/rod3/seg04" pos="0.035924 0 0">
              <joint name="inner/rod3/seg04/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
              <joint name="inner/rod3/seg04/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
              <joint name="inner/rod3/seg04/bend_z" stiffness="0.911342" damping="0.182268"/>
              <geom name="inner/rod3/seg04/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
              <body name="inner/rod3/seg05" pos="0.0262982 0 0">
                <joint name="inner/rod3/seg05/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                <joint name="inner/rod3/seg05/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                <joint name="inner/rod3/seg05/bend_z" stiffness="0.911342" damping="0.182268"/>
                <geom name="inner/rod3/seg05/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                <body name="inner/rod3/seg06" pos="0.035924 0 0">
                  <joint name="inner/rod3/seg06/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                  <joint name="inner/rod3/seg06/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                  <joint name="inner/rod3/seg06/bend_z" stiffness="0.911342" damping="0.182268"/>
                  <geom name="inner/rod3/seg06/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                  <body name="inner/rod3/seg07" pos="0.0262982 0 0">
                    <joint name="inner/rod3/seg07/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                    <joint name="inner/rod3/seg07/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                    <joint name="inner/rod3/seg07/bend_z" stiffness="0.911342" damping="0.182268"/>
                    <geom name="inner/rod3/seg07/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                    <body name="inner/rod3/seg08" pos="0.035924 0 0">
                      <joint name="inner/rod3/seg08/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                      <joint name="inner/rod3/seg08/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                      <joint name="inner/rod3/seg08/bend_z" stiffness="0.911342" damping="0.182268"/>
                      <geom name="inner/rod3/seg08/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                      <body name="inner/rod3/seg09" pos="0.0262982 0 0">
                        <joint name="inner/rod3/seg09/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                        <joint name="inner/rod3/seg09/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                        <joint name="inner/rod3/seg09/bend_z" stiffness="0.911342" damping="0.182268"/>
                        <geom name="inner/rod3/seg09/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                        <body name="inner/rod3/seg10" pos="0.035924 0 0">
                          <joint name="inner/rod3/seg10/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                          <joint name="inner/rod3/seg10/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                          <joint name="inner/rod3/seg10/bend_z" stiffness="0.911342" damping="0.182268"/>
                          <geom name="inner/rod3/seg10/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                          <body name="inner/rod3/seg11" pos="0.0262982 0 0">
                            <joint name="inner/rod3/seg11/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                            <joint name="inner/rod3/seg11/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                            <joint name="inner/rod3/seg11/bend_z" stiffness="0.911342" damping="0.182268"/>
                            <geom name="inner/rod3/seg11/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                            <body name="inner/rod3/seg12" pos="0.035924 0 0">
                              <joint name="inner/rod3/seg12/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                              <joint name="inner/rod3/seg12/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                              <joint name="inner/rod3/seg12/bend_z" stiffness="0.911342" damping="0.182268"/>
                              <geom name="inner/rod3/seg12/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                              <body name="inner/rod3/seg13" pos="0.0262982 0 0">
                                <joint name="inner/rod3/seg13/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                <joint name="inner/rod3/seg13/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                <joint name="inner/rod3/seg13/bend_z" stiffness="0.911342" damping="0.182268"/>
                                <geom name="inner/rod3/seg13/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                <body name="inner/rod3/seg14" pos="0.035924 0 0">
                                  <joint name="inner/rod3/seg14/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                  <joint name="inner/rod3/seg14/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                  <joint name="inner/rod3/seg14/bend_z" stiffness="0.911342" damping="0.182268"/>
                                  <geom name="inner/rod3/seg14/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                  <body name="inner/rod3/seg15" pos="0.0262982 0 0">
                                    <joint name="inner/rod3/seg15/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                    <joint name="inner/rod3/seg15/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                    <joint name="inner/rod3/seg15/bend_z" stiffness="0.911342" damping="0.182268"/>
                                    <geom name="inner/rod3/seg15/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                    <body name="inner/rod3/seg16" pos="0.035924 0 0">
                                      <joint name="inner/rod3/seg16/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                      <joint name="inner/rod3/seg16/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                      <joint name="inner/rod3/seg16/bend_z" stiffness="0.911342" damping="0.182268"/>
                                      <geom name="inner/rod3/seg16/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                      <body name="inner/rod3/seg17" pos="0.0262982 0 0">
                                        <joint name="inner/rod3/seg17/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                        <joint name="inner/rod3/seg17/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                        <joint name="inner/rod3/seg17/bend_z" stiffness="0.911342" damping="0.182268"/>
                                        <geom name="inner/rod3/seg17/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
                                        <body name="inner/rod3/seg18" pos="0.035924 0 0">
                                          <joint name="inner/rod3/seg18/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                          <joint name="inner/rod3/seg18/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                          <joint name="inner/rod3/seg18/bend_z" stiffness="0.911342" damping="0.182268"/>
                                          <geom name="inner/rod3/seg18/geom" size="0.001 0.00657455" pos="0.00657455 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.75 0.35 0.05 1" density="1900"/>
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
            </body>
          </body>
        </body>
      </body>
    </body>
    <body name="motor2" quat="0.707107 0 0 -0.707107">
      <inertial pos="0 0 0" mass="0.05" diaginertia="0.0001 0.0001 0.0001"/>
      <joint name="motor2" ref="-1.5708" armature="1"/>
      <geom name="motor2/hub" size="0.01 0.006 0.037" type="box" contype="0" conaffinity="0" rgba="0.35 0.35 0.4 1" mass="0"/>
      <geom name="outer_pos/clamp" size="0.002 0.004 0.007" pos="0 0 0.025" type="box" contype="0" conaffinity="0" rgba="0.2 0.2 0.25 1" mass="0"/>
      <geom name="outer_pos/rod0/clamped" size="0.001 0.00657455" pos="0.00857455 0 0.02" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
      <geom name="outer_pos/rod1/clamped" size="0.001 0.00657455" pos="0.00857455 0 0.03" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
      <geom name="outer_neg/clamp" size="0.002 0.004 0.007" pos="0 0 -0.025" type="box" contype="0" conaffinity="0" rgba="0.2 0.2 0.25 1" mass="0"/>
      <geom name="outer_neg/rod0/clamped" size="0.001 0.00657455" pos="0.00857455 0 -0.03" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
      <geom name="outer_neg/rod1/clamped" size="0.001 0.00657455" pos="0.00857455 0 -0.02" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
      <body name="outer_pos/rod0/seg01" pos="0.0151491 0 0.02">
        <joint name="outer_pos/rod0/seg01/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
        <joint name="outer_pos/rod0/seg01/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
        <joint name="outer_pos/rod0/seg01/bend_z" stiffness="0.911342" damping="0.182268"/>
        <geom name="outer_pos/rod0/seg01/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
        <body name="outer_pos/rod0/seg02" pos="0.035924 0 0">
          <joint name="outer_pos/rod0/seg02/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
          <joint name="outer_pos/rod0/seg02/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
          <joint name="outer_pos/rod0/seg02/bend_z" stiffness="0.911342" damping="0.182268"/>
          <geom name="outer_pos/rod0/seg02/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
          <body name="outer_pos/rod0/seg03" pos="0.0262982 0 0">
            <joint name="outer_pos/rod0/seg03/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
            <joint name="outer_pos/rod0/seg03/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
            <joint name="outer_pos/rod0/seg03/bend_z" stiffness="0.911342" damping="0.182268"/>
            <geom name="outer_pos/rod0/seg03/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
            <body name="outer_pos/rod0/seg04" pos="0.035924 0 0">
              <joint name="outer_pos/rod0/seg04/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
              <joint name="outer_pos/rod0/seg04/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
              <joint name="outer_pos/rod0/seg04/bend_z" stiffness="0.911342" damping="0.182268"/>
              <geom name="outer_pos/rod0/seg04/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
              <body name="outer_pos/rod0/seg05" pos="0.0262982 0 0">
                <joint name="outer_pos/rod0/seg05/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                <joint name="outer_pos/rod0/seg05/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                <joint name="outer_pos/rod0/seg05/bend_z" stiffness="0.911342" damping="0.182268"/>
                <geom name="outer_pos/rod0/seg05/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                <body name="outer_pos/rod0/seg06" pos="0.035924 0 0">
                  <joint name="outer_pos/rod0/seg06/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                  <joint name="outer_pos/rod0/seg06/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                  <joint name="outer_pos/rod0/seg06/bend_z" stiffness="0.911342" damping="0.182268"/>
                  <geom name="outer_pos/rod0/seg06/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                  <body name="outer_pos/rod0/seg07" pos="0.0262982 0 0">
                    <joint name="outer_pos/rod0/seg07/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                    <joint name="outer_pos/rod0/seg07/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                    <joint name="outer_pos/rod0/seg07/bend_z" stiffness="0.911342" damping="0.182268"/>
                    <geom name="outer_pos/rod0/seg07/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                    <body name="outer_pos/rod0/seg08" pos="0.035924 0 0">
                      <joint name="outer_pos/rod0/seg08/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                      <joint name="outer_pos/rod0/seg08/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                      <joint name="outer_pos/rod0/seg08/bend_z" stiffness="0.911342" damping="0.182268"/>
                      <geom name="outer_pos/rod0/seg08/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                      <body name="outer_pos/rod0/seg09" pos="0.0262982 0 0">
                        <joint name="outer_pos/rod0/seg09/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                        <joint name="outer_pos/rod0/seg09/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                        <joint name="outer_pos/rod0/seg09/bend_z" stiffness="0.911342" damping="0.182268"/>
                        <geom name="outer_pos/rod0/seg09/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                        <body name="outer_pos/rod0/seg10" pos="0.035924 0 0">
                          <joint name="outer_pos/rod0/seg10/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                          <joint name="outer_pos/rod0/seg10/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                          <joint name="outer_pos/rod0/seg10/bend_z" stiffness="0.911342" damping="0.182268"/>
                          <geom name="outer_pos/rod0/seg10/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                          <body name="outer_pos/rod0/seg11" pos="0.0262982 0 0">
                            <joint name="outer_pos/rod0/seg11/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                            <joint name="outer_pos/rod0/seg11/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                            <joint name="outer_pos/rod0/seg11/bend_z" stiffness="0.911342" damping="0.182268"/>
                            <geom name="outer_pos/rod0/seg11/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                            <body name="outer_pos/rod0/seg12" pos="0.035924 0 0">
                              <joint name="outer_pos/rod0/seg12/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                              <joint name="outer_pos/rod0/seg12/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                              <joint name="outer_pos/rod0/seg12/bend_z" stiffness="0.911342" damping="0.182268"/>
                              <geom name="outer_pos/rod0/seg12/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                              <body name="outer_pos/rod0/seg13" pos="0.0262982 0 0">
                                <joint name="outer_pos/rod0/seg13/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                <joint name="outer_pos/rod0/seg13/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                <joint name="outer_pos/rod0/seg13/bend_z" stiffness="0.911342" damping="0.182268"/>
                                <geom name="outer_pos/rod0/seg13/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                                <body name="outer_pos/rod0/seg14" pos="0.035924 0 0">
                                  <joint name="outer_pos/rod0/seg14/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                  <joint name="outer_pos/rod0/seg14/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                  <joint name="outer_pos/rod0/seg14/bend_z" stiffness="0.911342" damping="0.182268"/>
                                  <geom name="outer_pos/rod0/seg14/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                                  <body name="outer_pos/rod0/seg15" pos="0.0262982 0 0">
                                    <joint name="outer_pos/rod0/seg15/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                    <joint name="outer_pos/rod0/seg15/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                    <joint name="outer_pos/rod0/seg15/bend_z" stiffness="0.911342" damping="0.182268"/>
                                    <geom name="outer_pos/rod0/seg15/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                                    <body name="outer_pos/rod0/seg16" pos="0.035924 0 0">
                                      <joint name="outer_pos/rod0/seg16/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                      <joint name="outer_pos/rod0/seg16/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                      <joint name="outer_pos/rod0/seg16/bend_z" stiffness="0.911342" damping="0.182268"/>
                                      <geom name="outer_pos/rod0/seg16/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                                      <body name="outer_pos/rod0/seg17" pos="0.0262982 0 0">
                                        <joint name="outer_pos/rod0/seg17/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                        <joint name="outer_pos/rod0/seg17/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                        <joint name="outer_pos/rod0/seg17/bend_z" stiffness="0.911342" damping="0.182268"/>
                                        <geom name="outer_pos/rod0/seg17/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                                        <body name="outer_pos/rod0/seg18" pos="0.035924 0 0">
                                          <joint name="outer_pos/rod0/seg18/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                          <joint name="outer_pos/rod0/seg18/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                          <joint name="outer_pos/rod0/seg18/bend_z" stiffness="0.911342" damping="0.182268"/>
                                          <geom name="outer_pos/rod0/seg18/geom" size="0.001 0.00657455" pos="0.00657455 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                                        </body>
                                      </body>
                                      <body name="outer_pos/spacer8" pos="0.0131491 0 0.005">
                                        <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
                                        <geom name="outer_pos/spacer8/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                                      </body>
                                    </body>
                                  </body>
                                  <body name="outer_pos/spacer7" pos="0.0131491 0 0.005">
                                    <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
                                    <geom name="outer_pos/spacer7/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                                  </body>
                                </body>
                              </body>
                              <body name="outer_pos/spacer6" pos="0.0131491 0 0.005">
                                <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
                                <geom name="outer_pos/spacer6/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                              </body>
                            </body>
                          </body>
                          <body name="outer_pos/spacer5" pos="0.0131491 0 0.005">
                            <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
                            <geom name="outer_pos/spacer5/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                          </body>
                        </body>
                      </body>
                      <body name="outer_pos/spacer4" pos="0.0131491 0 0.005">
                        <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
                        <geom name="outer_pos/spacer4/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                      </body>
                    </body>
                  </body>
                  <body name="outer_pos/spacer3" pos="0.0131491 0 0.005">
                    <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
                    <geom name="outer_pos/spacer3/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                  </body>
                </body>
              </body>
              <body name="outer_pos/spacer2" pos="0.0131491 0 0.005">
                <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
                <geom name="outer_pos/spacer2/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
              </body>
            </body>
          </body>
          <body name="outer_pos/spacer1" pos="0.0131491 0 0.005">
            <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
            <geom name="outer_pos/spacer1/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
          </body>
        </body>
      </body>
      <body name="outer_pos/rod1/seg01" pos="0.0151491 0 0.03">
        <joint name="outer_pos/rod1/seg01/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
        <joint name="outer_pos/rod1/seg01/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
        <joint name="outer_pos/rod1/seg01/bend_z" stiffness="0.911342" damping="0.182268"/>
        <geom name="outer_pos/rod1/seg01/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
        <body name="outer_pos/rod1/seg02" pos="0.035924 0 0">
          <joint name="outer_pos/rod1/seg02/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
          <joint name="outer_pos/rod1/seg02/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
          <joint name="outer_pos/rod1/seg02/bend_z" stiffness="0.911342" damping="0.182268"/>
          <geom name="outer_pos/rod1/seg02/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
          <body name="outer_pos/rod1/seg03" pos="0.0262982 0 0">
            <joint name="outer_pos/rod1/seg03/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
            <joint name="outer_pos/rod1/seg03/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
            <joint name="outer_pos/rod1/seg03/bend_z" stiffness="0.911342" damping="0.182268"/>
            <geom name="outer_pos/rod1/seg03/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
            <body name="outer_pos/rod1/seg04" pos="0.035924 0 0">
              <joint name="outer_pos/rod1/seg04/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
              <joint name="outer_pos/rod1/seg04/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
              <joint name="outer_pos/rod1/seg04/bend_z" stiffness="0.911342" damping="0.182268"/>
              <geom name="outer_pos/rod1/seg04/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
              <body name="outer_pos/rod1/seg05" pos="0.0262982 0 0">
                <joint name="outer_pos/rod1/seg05/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                <joint name="outer_pos/rod1/seg05/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                <joint name="outer_pos/rod1/seg05/bend_z" stiffness="0.911342" damping="0.182268"/>
                <geom name="outer_pos/rod1/seg05/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                <body name="outer_pos/rod1/seg06" pos="0.035924 0 0">
                  <joint name="outer_pos/rod1/seg06/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                  <joint name="outer_pos/rod1/seg06/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                  <joint name="outer_pos/rod1/seg06/bend_z" stiffness="0.911342" damping="0.182268"/>
                  <geom name="outer_pos/rod1/seg06/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                  <body name="outer_pos/rod1/seg07" pos="0.0262982 0 0">
                    <joint name="outer_pos/rod1/seg07/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                    <joint name="outer_pos/rod1/seg07/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                    <joint name="outer_pos/rod1/seg07/bend_z" stiffness="0.911342" damping="0.182268"/>
                    <geom name="outer_pos/rod1/seg07/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                    <body name="outer_pos/rod1/seg08" pos="0.035924 0 0">
                      <joint name="outer_pos/rod1/seg08/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                      <joint name="outer_pos/rod1/seg08/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                      <joint name="outer_pos/rod1/seg08/bend_z" stiffness="0.911342" damping="0.182268"/>
                      <geom name="outer_pos/rod1/seg08/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                      <body name="outer_pos/rod1/seg09" pos="0.0262982 0 0">
                        <joint name="outer_pos/rod1/seg09/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                        <joint name="outer_pos/rod1/seg09/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                        <joint name="outer_pos/rod1/seg09/bend_z" stiffness="0.911342" damping="0.182268"/>
                        <geom name="outer_pos/rod1/seg09/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                        <body name="outer_pos/rod1/seg10" pos="0.035924 0 0">
                          <joint name="outer_pos/rod1/seg10/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                          <joint name="outer_pos/rod1/seg10/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                          <joint name="outer_pos/rod1/seg10/bend_z" stiffness="0.911342" damping="0.182268"/>
                          <geom name="outer_pos/rod1/seg10/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                          <body name="outer_pos/rod1/seg11" pos="0.0262982 0 0">
                            <joint name="outer_pos/rod1/seg11/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                            <joint name="outer_pos/rod1/seg11/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                            <joint name="outer_pos/rod1/seg11/bend_z" stiffness="0.911342" damping="0.182268"/>
                            <geom name="outer_pos/rod1/seg11/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                            <body name="outer_pos/rod1/seg12" pos="0.035924 0 0">
                              <joint name="outer_pos/rod1/seg12/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                              <joint name="outer_pos/rod1/seg12/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                              <joint name="outer_pos/rod1/seg12/bend_z" stiffness="0.911342" damping="0.182268"/>
                              <geom name="outer_pos/rod1/seg12/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                              <body name="outer_pos/rod1/seg13" pos="0.0262982 0 0">
                                <joint name="outer_pos/rod1/seg13/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                <joint name="outer_pos/rod1/seg13/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                <joint name="outer_pos/rod1/seg13/bend_z" stiffness="0.911342" damping="0.182268"/>
                                <geom name="outer_pos/rod1/seg13/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                                <body name="outer_pos/rod1/seg14" pos="0.035924 0 0">
                                  <joint name="outer_pos/rod1/seg14/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                  <joint name="outer_pos/rod1/seg14/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                  <joint name="outer_pos/rod1/seg14/bend_z" stiffness="0.911342" damping="0.182268"/>
                                  <geom name="outer_pos/rod1/seg14/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                                  <body name="outer_pos/rod1/seg15" pos="0.0262982 0 0">
                                    <joint name="outer_pos/rod1/seg15/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                    <joint name="outer_pos/rod1/seg15/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                    <joint name="outer_pos/rod1/seg15/bend_z" stiffness="0.911342" damping="0.182268"/>
                                    <geom name="outer_pos/rod1/seg15/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                                    <body name="outer_pos/rod1/seg16" pos="0.035924 0 0">
                                      <joint name="outer_pos/rod1/seg16/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                      <joint name="outer_pos/rod1/seg16/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                      <joint name="outer_pos/rod1/seg16/bend_z" stiffness="0.911342" damping="0.182268"/>
                                      <geom name="outer_pos/rod1/seg16/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                                      <body name="outer_pos/rod1/seg17" pos="0.0262982 0 0">
                                        <joint name="outer_pos/rod1/seg17/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                        <joint name="outer_pos/rod1/seg17/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                        <joint name="outer_pos/rod1/seg17/bend_z" stiffness="0.911342" damping="0.182268"/>
                                        <geom name="outer_pos/rod1/seg17/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
                                        <body name="outer_pos/rod1/seg18" pos="0.035924 0 0">
                                          <joint name="outer_pos/rod1/seg18/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                          <joint name="outer_pos/rod1/seg18/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                          <joint name="outer_pos/rod1/seg18/bend_z" stiffness="0.911342" damping="0.182268"/>
                                          <geom name="outer_pos/rod1/seg18/geom" size="0.001 0.00657455" pos="0.00657455 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.1 0.25 0.7 1" density="1900"/>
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
            </body>
          </body>
        </body>
      </body>
      <body name="outer_neg/rod0/seg01" pos="0.0151491 0 -0.03">
        <joint name="outer_neg/rod0/seg01/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
        <joint name="outer_neg/rod0/seg01/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
        <joint name="outer_neg/rod0/seg01/bend_z" stiffness="0.911342" damping="0.182268"/>
        <geom name="outer_neg/rod0/seg01/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
        <body name="outer_neg/rod0/seg02" pos="0.035924 0 0">
          <joint name="outer_neg/rod0/seg02/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
          <joint name="outer_neg/rod0/seg02/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
          <joint name="outer_neg/rod0/seg02/bend_z" stiffness="0.911342" damping="0.182268"/>
          <geom name="outer_neg/rod0/seg02/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
          <body name="outer_neg/rod0/seg03" pos="0.0262982 0 0">
            <joint name="outer_neg/rod0/seg03/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
            <joint name="outer_neg/rod0/seg03/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
            <joint name="outer_neg/rod0/seg03/bend_z" stiffness="0.911342" damping="0.182268"/>
            <geom name="outer_neg/rod0/seg03/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
            <body name="outer_neg/rod0/seg04" pos="0.035924 0 0">
              <joint name="outer_neg/rod0/seg04/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
              <joint name="outer_neg/rod0/seg04/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
              <joint name="outer_neg/rod0/seg04/bend_z" stiffness="0.911342" damping="0.182268"/>
              <geom name="outer_neg/rod0/seg04/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
              <body name="outer_neg/rod0/seg05" pos="0.0262982 0 0">
                <joint name="outer_neg/rod0/seg05/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                <joint name="outer_neg/rod0/seg05/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                <joint name="outer_neg/rod0/seg05/bend_z" stiffness="0.911342" damping="0.182268"/>
                <geom name="outer_neg/rod0/seg05/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                <body name="outer_neg/rod0/seg06" pos="0.035924 0 0">
                  <joint name="outer_neg/rod0/seg06/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                  <joint name="outer_neg/rod0/seg06/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                  <joint name="outer_neg/rod0/seg06/bend_z" stiffness="0.911342" damping="0.182268"/>
                  <geom name="outer_neg/rod0/seg06/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                  <body name="outer_neg/rod0/seg07" pos="0.0262982 0 0">
                    <joint name="outer_neg/rod0/seg07/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                    <joint name="outer_neg/rod0/seg07/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                    <joint name="outer_neg/rod0/seg07/bend_z" stiffness="0.911342" damping="0.182268"/>
                    <geom name="outer_neg/rod0/seg07/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                    <body name="outer_neg/rod0/seg08" pos="0.035924 0 0">
                      <joint name="outer_neg/rod0/seg08/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                      <joint name="outer_neg/rod0/seg08/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                      <joint name="outer_neg/rod0/seg08/bend_z" stiffness="0.911342" damping="0.182268"/>
                      <geom name="outer_neg/rod0/seg08/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                      <body name="outer_neg/rod0/seg09" pos="0.0262982 0 0">
                        <joint name="outer_neg/rod0/seg09/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                        <joint name="outer_neg/rod0/seg09/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                        <joint name="outer_neg/rod0/seg09/bend_z" stiffness="0.911342" damping="0.182268"/>
                        <geom name="outer_neg/rod0/seg09/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                        <body name="outer_neg/rod0/seg10" pos="0.035924 0 0">
                          <joint name="outer_neg/rod0/seg10/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                          <joint name="outer_neg/rod0/seg10/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                          <joint name="outer_neg/rod0/seg10/bend_z" stiffness="0.911342" damping="0.182268"/>
                          <geom name="outer_neg/rod0/seg10/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                          <body name="outer_neg/rod0/seg11" pos="0.0262982 0 0">
                            <joint name="outer_neg/rod0/seg11/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                            <joint name="outer_neg/rod0/seg11/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                            <joint name="outer_neg/rod0/seg11/bend_z" stiffness="0.911342" damping="0.182268"/>
                            <geom name="outer_neg/rod0/seg11/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                            <body name="outer_neg/rod0/seg12" pos="0.035924 0 0">
                              <joint name="outer_neg/rod0/seg12/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                              <joint name="outer_neg/rod0/seg12/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                              <joint name="outer_neg/rod0/seg12/bend_z" stiffness="0.911342" damping="0.182268"/>
                              <geom name="outer_neg/rod0/seg12/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                              <body name="outer_neg/rod0/seg13" pos="0.0262982 0 0">
                                <joint name="outer_neg/rod0/seg13/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                <joint name="outer_neg/rod0/seg13/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                <joint name="outer_neg/rod0/seg13/bend_z" stiffness="0.911342" damping="0.182268"/>
                                <geom name="outer_neg/rod0/seg13/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                                <body name="outer_neg/rod0/seg14" pos="0.035924 0 0">
                                  <joint name="outer_neg/rod0/seg14/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                  <joint name="outer_neg/rod0/seg14/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                  <joint name="outer_neg/rod0/seg14/bend_z" stiffness="0.911342" damping="0.182268"/>
                                  <geom name="outer_neg/rod0/seg14/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                                  <body name="outer_neg/rod0/seg15" pos="0.0262982 0 0">
                                    <joint name="outer_neg/rod0/seg15/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                    <joint name="outer_neg/rod0/seg15/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                    <joint name="outer_neg/rod0/seg15/bend_z" stiffness="0.911342" damping="0.182268"/>
                                    <geom name="outer_neg/rod0/seg15/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                                    <body name="outer_neg/rod0/seg16" pos="0.035924 0 0">
                                      <joint name="outer_neg/rod0/seg16/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                      <joint name="outer_neg/rod0/seg16/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                      <joint name="outer_neg/rod0/seg16/bend_z" stiffness="0.911342" damping="0.182268"/>
                                      <geom name="outer_neg/rod0/seg16/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                                      <body name="outer_neg/rod0/seg17" pos="0.0262982 0 0">
                                        <joint name="outer_neg/rod0/seg17/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                        <joint name="outer_neg/rod0/seg17/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                        <joint name="outer_neg/rod0/seg17/bend_z" stiffness="0.911342" damping="0.182268"/>
                                        <geom name="outer_neg/rod0/seg17/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                                        <body name="outer_neg/rod0/seg18" pos="0.035924 0 0">
                                          <joint name="outer_neg/rod0/seg18/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                          <joint name="outer_neg/rod0/seg18/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                          <joint name="outer_neg/rod0/seg18/bend_z" stiffness="0.911342" damping="0.182268"/>
                                          <geom name="outer_neg/rod0/seg18/geom" size="0.001 0.00657455" pos="0.00657455 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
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
            </body>
          </body>
        </body>
      </body>
      <body name="outer_neg/rod1/seg01" pos="0.0151491 0 -0.02">
        <joint name="outer_neg/rod1/seg01/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
        <joint name="outer_neg/rod1/seg01/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
        <joint name="outer_neg/rod1/seg01/bend_z" stiffness="0.911342" damping="0.182268"/>
        <geom name="outer_neg/rod1/seg01/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
        <body name="outer_neg/rod1/seg02" pos="0.035924 0 0">
          <joint name="outer_neg/rod1/seg02/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
          <joint name="outer_neg/rod1/seg02/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
          <joint name="outer_neg/rod1/seg02/bend_z" stiffness="0.911342" damping="0.182268"/>
          <geom name="outer_neg/rod1/seg02/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
          <body name="outer_neg/rod1/seg03" pos="0.0262982 0 0">
            <joint name="outer_neg/rod1/seg03/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
            <joint name="outer_neg/rod1/seg03/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
            <joint name="outer_neg/rod1/seg03/bend_z" stiffness="0.911342" damping="0.182268"/>
            <geom name="outer_neg/rod1/seg03/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
            <body name="outer_neg/rod1/seg04" pos="0.035924 0 0">
              <joint name="outer_neg/rod1/seg04/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
              <joint name="outer_neg/rod1/seg04/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
              <joint name="outer_neg/rod1/seg04/bend_z" stiffness="0.911342" damping="0.182268"/>
              <geom name="outer_neg/rod1/seg04/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
              <body name="outer_neg/rod1/seg05" pos="0.0262982 0 0">
                <joint name="outer_neg/rod1/seg05/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                <joint name="outer_neg/rod1/seg05/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                <joint name="outer_neg/rod1/seg05/bend_z" stiffness="0.911342" damping="0.182268"/>
                <geom name="outer_neg/rod1/seg05/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                <body name="outer_neg/rod1/seg06" pos="0.035924 0 0">
                  <joint name="outer_neg/rod1/seg06/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                  <joint name="outer_neg/rod1/seg06/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                  <joint name="outer_neg/rod1/seg06/bend_z" stiffness="0.911342" damping="0.182268"/>
                  <geom name="outer_neg/rod1/seg06/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                  <body name="outer_neg/rod1/seg07" pos="0.0262982 0 0">
                    <joint name="outer_neg/rod1/seg07/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                    <joint name="outer_neg/rod1/seg07/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                    <joint name="outer_neg/rod1/seg07/bend_z" stiffness="0.911342" damping="0.182268"/>
                    <geom name="outer_neg/rod1/seg07/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                    <body name="outer_neg/rod1/seg08" pos="0.035924 0 0">
                      <joint name="outer_neg/rod1/seg08/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                      <joint name="outer_neg/rod1/seg08/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                      <joint name="outer_neg/rod1/seg08/bend_z" stiffness="0.911342" damping="0.182268"/>
                      <geom name="outer_neg/rod1/seg08/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                      <body name="outer_neg/rod1/seg09" pos="0.0262982 0 0">
                        <joint name="outer_neg/rod1/seg09/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                        <joint name="outer_neg/rod1/seg09/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                        <joint name="outer_neg/rod1/seg09/bend_z" stiffness="0.911342" damping="0.182268"/>
                        <geom name="outer_neg/rod1/seg09/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                        <body name="outer_neg/rod1/seg10" pos="0.035924 0 0">
                          <joint name="outer_neg/rod1/seg10/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                          <joint name="outer_neg/rod1/seg10/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                          <joint name="outer_neg/rod1/seg10/bend_z" stiffness="0.911342" damping="0.182268"/>
                          <geom name="outer_neg/rod1/seg10/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                          <body name="outer_neg/rod1/seg11" pos="0.0262982 0 0">
                            <joint name="outer_neg/rod1/seg11/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                            <joint name="outer_neg/rod1/seg11/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                            <joint name="outer_neg/rod1/seg11/bend_z" stiffness="0.911342" damping="0.182268"/>
                            <geom name="outer_neg/rod1/seg11/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                            <body name="outer_neg/rod1/seg12" pos="0.035924 0 0">
                              <joint name="outer_neg/rod1/seg12/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                              <joint name="outer_neg/rod1/seg12/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                              <joint name="outer_neg/rod1/seg12/bend_z" stiffness="0.911342" damping="0.182268"/>
                              <geom name="outer_neg/rod1/seg12/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                              <body name="outer_neg/rod1/seg13" pos="0.0262982 0 0">
                                <joint name="outer_neg/rod1/seg13/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                <joint name="outer_neg/rod1/seg13/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                <joint name="outer_neg/rod1/seg13/bend_z" stiffness="0.911342" damping="0.182268"/>
                                <geom name="outer_neg/rod1/seg13/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                                <body name="outer_neg/rod1/seg14" pos="0.035924 0 0">
                                  <joint name="outer_neg/rod1/seg14/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                  <joint name="outer_neg/rod1/seg14/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                  <joint name="outer_neg/rod1/seg14/bend_z" stiffness="0.911342" damping="0.182268"/>
                                  <geom name="outer_neg/rod1/seg14/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                                  <body name="outer_neg/rod1/seg15" pos="0.0262982 0 0">
                                    <joint name="outer_neg/rod1/seg15/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                    <joint name="outer_neg/rod1/seg15/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                    <joint name="outer_neg/rod1/seg15/bend_z" stiffness="0.911342" damping="0.182268"/>
                                    <geom name="outer_neg/rod1/seg15/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                                    <body name="outer_neg/rod1/seg16" pos="0.035924 0 0">
                                      <joint name="outer_neg/rod1/seg16/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                      <joint name="outer_neg/rod1/seg16/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                      <joint name="outer_neg/rod1/seg16/bend_z" stiffness="0.911342" damping="0.182268"/>
                                      <geom name="outer_neg/rod1/seg16/geom" size="0.001 0.0131491" pos="0.0131491 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                                      <body name="outer_neg/rod1/seg17" pos="0.0262982 0 0">
                                        <joint name="outer_neg/rod1/seg17/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                        <joint name="outer_neg/rod1/seg17/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                        <joint name="outer_neg/rod1/seg17/bend_z" stiffness="0.911342" damping="0.182268"/>
                                        <geom name="outer_neg/rod1/seg17/geom" size="0.001 0.017962" pos="0.017962 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                                        <body name="outer_neg/rod1/seg18" pos="0.035924 0 0">
                                          <joint name="outer_neg/rod1/seg18/twist" stiffness="0.701033" armature="1e-07" damping="0.140207" axis="1 0 0"/>
                                          <joint name="outer_neg/rod1/seg18/bend_y" stiffness="0.911342" damping="0.182268" axis="0 1 0"/>
                                          <joint name="outer_neg/rod1/seg18/bend_z" stiffness="0.911342" damping="0.182268"/>
                                          <geom name="outer_neg/rod1/seg18/geom" size="0.001 0.00657455" pos="0.00657455 0 0" quat="0.707107 0 0.707107 0" type="cylinder" contype="0" conaffinity="0" rgba="0.05 0.45 0.3 1" density="1900"/>
                                        </body>
                                      </body>
                                      <body name="outer_neg/spacer8" pos="0.0131491 0 -0.005">
                                        <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
                                        <geom name="outer_neg/spacer8/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                                      </body>
                                    </body>
                                  </body>
                                  <body name="outer_neg/spacer7" pos="0.0131491 0 -0.005">
                                    <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
                                    <geom name="outer_neg/spacer7/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                                  </body>
                                </body>
                              </body>
                              <body name="outer_neg/spacer6" pos="0.0131491 0 -0.005">
                                <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
                                <geom name="outer_neg/spacer6/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                              </body>
                            </body>
                          </body>
                          <body name="outer_neg/spacer5" pos="0.0131491 0 -0.005">
                            <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
                            <geom name="outer_neg/spacer5/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                          </body>
                        </body>
                      </body>
                      <body name="outer_neg/spacer4" pos="0.0131491 0 -0.005">
                        <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
                        <geom name="outer_neg/spacer4/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                      </body>
                    </body>
                  </body>
                  <body name="outer_neg/spacer3" pos="0.0131491 0 -0.005">
                    <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
                    <geom name="outer_neg/spacer3/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
                  </body>
                </body>
              </body>
              <body name="outer_neg/spacer2" pos="0.0131491 0 -0.005">
                <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
                <geom name="outer_neg/spacer2/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
              </body>
            </body>
          </body>
          <body name="outer_neg/spacer1" pos="0.0131491 0 -0.005">
            <inertial pos="0 0 0" mass="0.002" diaginertia="3.86667e-08 3.68333e-08 1.01667e-08"/>
            <geom name="outer_neg/spacer1/geom" size="0.0025 0.003 0.007" type="box" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 0.9" mass="0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <equality>
    <weld name="inner/rod1/spacer1" body1="inner/rod1/seg02" body2="inner/spacer1" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod2/spacer1" body1="inner/rod2/seg02" body2="inner/spacer1" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod3/spacer1" body1="inner/rod3/seg02" body2="inner/spacer1" anchor="0 0 0.015" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod1/spacer2" body1="inner/rod1/seg04" body2="inner/spacer2" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod2/spacer2" body1="inner/rod2/seg04" body2="inner/spacer2" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod3/spacer2" body1="inner/rod3/seg04" body2="inner/spacer2" anchor="0 0 0.015" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod1/spacer3" body1="inner/rod1/seg06" body2="inner/spacer3" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod2/spacer3" body1="inner/rod2/seg06" body2="inner/spacer3" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod3/spacer3" body1="inner/rod3/seg06" body2="inner/spacer3" anchor="0 0 0.015" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod1/spacer4" body1="inner/rod1/seg08" body2="inner/spacer4" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod2/spacer4" body1="inner/rod2/seg08" body2="inner/spacer4" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod3/spacer4" body1="inner/rod3/seg08" body2="inner/spacer4" anchor="0 0 0.015" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod1/spacer5" body1="inner/rod1/seg10" body2="inner/spacer5" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod2/spacer5" body1="inner/rod2/seg10" body2="inner/spacer5" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod3/spacer5" body1="inner/rod3/seg10" body2="inner/spacer5" anchor="0 0 0.015" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod1/spacer6" body1="inner/rod1/seg12" body2="inner/spacer6" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod2/spacer6" body1="inner/rod2/seg12" body2="inner/spacer6" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod3/spacer6" body1="inner/rod3/seg12" body2="inner/spacer6" anchor="0 0 0.015" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod1/spacer7" body1="inner/rod1/seg14" body2="inner/spacer7" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod2/spacer7" body1="inner/rod2/seg14" body2="inner/spacer7" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod3/spacer7" body1="inner/rod3/seg14" body2="inner/spacer7" anchor="0 0 0.015" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod1/spacer8" body1="inner/rod1/seg16" body2="inner/spacer8" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod2/spacer8" body1="inner/rod2/seg16" body2="inner/spacer8" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod3/spacer8" body1="inner/rod3/seg16" body2="inner/spacer8" anchor="0 0 0.015" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_pos/rod1/spacer1" body1="outer_pos/rod1/seg02" body2="outer_pos/spacer1" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_pos/rod1/spacer2" body1="outer_pos/rod1/seg04" body2="outer_pos/spacer2" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_pos/rod1/spacer3" body1="outer_pos/rod1/seg06" body2="outer_pos/spacer3" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_pos/rod1/spacer4" body1="outer_pos/rod1/seg08" body2="outer_pos/spacer4" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_pos/rod1/spacer5" body1="outer_pos/rod1/seg10" body2="outer_pos/spacer5" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_pos/rod1/spacer6" body1="outer_pos/rod1/seg12" body2="outer_pos/spacer6" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_pos/rod1/spacer7" body1="outer_pos/rod1/seg14" body2="outer_pos/spacer7" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_pos/rod1/spacer8" body1="outer_pos/rod1/seg16" body2="outer_pos/spacer8" anchor="0 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_neg/rod0/spacer1" body1="outer_neg/rod0/seg02" body2="outer_neg/spacer1" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_neg/rod0/spacer2" body1="outer_neg/rod0/seg04" body2="outer_neg/spacer2" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_neg/rod0/spacer3" body1="outer_neg/rod0/seg06" body2="outer_neg/spacer3" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_neg/rod0/spacer4" body1="outer_neg/rod0/seg08" body2="outer_neg/spacer4" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_neg/rod0/spacer5" body1="outer_neg/rod0/seg10" body2="outer_neg/spacer5" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_neg/rod0/spacer6" body1="outer_neg/rod0/seg12" body2="outer_neg/spacer6" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_neg/rod0/spacer7" body1="outer_neg/rod0/seg14" body2="outer_neg/spacer7" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_neg/rod0/spacer8" body1="outer_neg/rod0/seg16" body2="outer_neg/spacer8" anchor="0 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod1/tip" body1="inner/rod1/seg18" body2="ee" anchor="-0.002 0 -0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod2/tip" body1="inner/rod2/seg18" body2="ee" anchor="-0.002 0 0.005" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="inner/rod3/tip" body1="inner/rod3/seg18" body2="ee" anchor="-0.002 0 0.015" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_pos/rod0/tip" body1="outer_pos/rod0/seg18" body2="outer_tip" anchor="-0.002 0 0.02" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_pos/rod1/tip" body1="outer_pos/rod1/seg18" body2="outer_tip" anchor="-0.002 0 0.03" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_neg/rod0/tip" body1="outer_neg/rod0/seg18" body2="outer_tip" anchor="-0.002 0 -0.03" solref="0.0002" solimp="0.99 0.999"/>
    <weld name="outer_neg/rod1/tip" body1="outer_neg/rod1/seg18" body2="outer_tip" anchor="-0.002 0 -0.02" solref="0.0002" solimp="0.99 0.999"/>
  </equality>

  <actuator>
    <general name="motor1/inner_chain_angle_rad" joint="motor1" ctrlrange="-6.28319 6.28319" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000 -200"/>
    <general name="motor2/outer_chains_angle_rad" joint="motor2" ctrlrange="-6.28319 6.28319" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000 -200"/>
  </actuator>

  <keyframe>
    <key name="assembly" ctrl="-1.5708 -1.5708"/>
  </keyframe>
</mujoco>
