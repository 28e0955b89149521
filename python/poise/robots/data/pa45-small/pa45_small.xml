<mujoco model="pa45">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.001" integrator="Euler" cone="elliptic">
    <flag eulerdamp="disable" island="disable"/>
  </option>
  <size memory="20M"/>
  <visual><global offwidth="1280" offheight="720"/></visual>
  <default>
    <geom contype="2" conaffinity="1" condim="3"/>
    <equality solref="0.004 1" solimp="0.99 0.999 0.0001"/>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1=".25 .3 .35" rgb2=".3 .35 .4" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>
  </asset>
  <worldbody>
    <light pos="0 -2 3" dir="0 0.5 -1" directional="true"/>
    <geom name="floor" type="plane" size="20 20 0.1" material="grid" contype="1" conaffinity="2" friction="1 0.005 0.0001"/>
    <body name="pelvis" pos="0 0 0.507279957">
      <freejoint name="floating_base"/>
      <inertial pos="0 0 0.012" mass="2.788548009" fullinertia="0.008198331147 0.004350134894 0.009269133583 0 0 0"/>
      <geom type="box" rgba="0.3 0.35 0.45 1" pos="0 0 0.012" size="0.054 0.084 0.042"/>
      <site name="imu" pos="0 0 0" size="0.005"/>
      <body name="torso" pos="0 0 0.06">
        <joint name="waist_yaw" type="hinge" axis="0 0 1" range="-1 1" armature="0.00501938641668" damping="0.0648" frictionloss="0.055771"/>
        <inertial pos="0.008374679485 -3.551292265e-18 0.1475483259" mass="7.082911944" fullinertia="0.07488054507 0.06162133391 0.03025819982 0 0 0"/>
        <geom type="box" rgba="0.3 0.35 0.45 1" pos="0 0 0.132" size="0.06 0.09 0.12"/>
        <geom type="sphere" rgba="0.8 0.8 0.85 1" pos="0 0 0.339" size="0.054"/>
        <body name="left_shoulder_pitch_link" pos="0 0.108 0.228">
          <joint name="left_shoulder_pitch" type="hinge" axis="0 1 0" range="-2.5 1" armature="0.00167312880556" damping="0.0648" frictionloss="0.055771"/>
          <inertial pos="0 0 0" mass="0.1394274005" fullinertia="3.01163185e-05 3.01163185e-05 3.01163185e-05 0 0 0"/>
          <body name="left_shoulder_roll_link" pos="0 0 0">
            <joint name="left_shoulder_roll" type="hinge" axis="1 0 0" range="-0.3 2.5" armature="0.00167312880556" damping="0.0648" frictionloss="0.055771"/>
            <inertial pos="0 0 0" mass="0.1394274005" fullinertia="3.01163185e-05 3.01163185e-05 3.01163185e-05 0 0 0"/>
            <body name="left_upper_arm" pos="0 0 0">
              <joint name="left_shoulder_yaw" type="hinge" axis="0 0 1" range="-1.5 1.5" armature="0.00167312880556" damping="0.0648" frictionloss="0.055771"/>
              <inertial pos="0 0 -0.078" mass="0.5577096019" fullinertia="0.001211345255 0.001211345255 0.0001606203653 0 0 0"/>
              <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 0 0 -0.156" size="0.024"/>
              <body name="left_forearm" pos="0 0 -0.156">
                <joint name="left_elbow" type="hinge" axis="0 1 0" range="-2.2 0.3" armature="0.00167312880556" damping="0.0648" frictionloss="0.055771"/>
                <inertial pos="0 0 -0.072" mass="0.3718064012" fullinertia="0.0006834731171 0.0006834731171 8.198331147e-05 0 0 0"/>
                <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 0 0 -0.144" size="0.021"/>
              </body>
            </body>
          </body>
        </body>
        <body name="right_shoulder_pitch_link" pos="0 -0.108 0.228">
          <joint name="right_shoulder_pitch" type="hinge" axis="0 1 0" range="-2.5 1" armature="0.00167312880556" damping="0.0648" frictionloss="0.055771"/>
          <inertial pos="0 0 0" mass="0.1394274005" fullinertia="3.01163185e-05 3.01163185e-05 3.01163185e-05 0 0 0"/>
          <body name="right_shoulder_roll_link" pos="0 0 0">
            <joint name="right_shoulder_roll" type="hinge" axis="1 0 0" range="-2.5 0.3" armature="0.00167312880556" damping="0.0648" frictionloss="0.055771"/>
            <inertial pos="0 0 0" mass="0.1394274005" fullinertia="3.01163185e-05 3.01163185e-05 3.01163185e-05 0 0 0"/>
            <body name="right_upper_arm" pos="0 0 0">
              <joint name="right_shoulder_yaw" type="hinge" axis="0 0 1" range="-1.5 1.5" armature="0.00167312880556" damping="0.0648" frictionloss="0.055771"/>
              <inertial pos="0 0 -0.078" mass="0.5577096019" fullinertia="0.001211345255 0.001211345255 0.0001606203653 0 0 0"/>
              <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 0 0 -0.156" size="0.024"/>
              <body name="right_forearm" pos="0 0 -0.156">
                <joint name="right_elbow" type="hinge" axis="0 1 0" range="-2.2 0.3" armature="0.00167312880556" damping="0.0648" frictionloss="0.055771"/>
                <inertial pos="0 0 -0.072" mass="0.3718064012" fullinertia="0.0006834731171 0.0006834731171 8.198331147e-05 0 0 0"/>
                <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 0 0 -0.144" size="0.021"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="left_hip_yaw_link" pos="0 0.054 -0.012">
        <joint name="left_hip_yaw" type="hinge" axis="0 0 1" range="-0.6 0.6" armature="0.00669251522225" damping="0.0648" frictionloss="0.055771"/>
        <inertial pos="0 0 -0.018" mass="0.3253306011" fullinertia="0.0001249269508 0.0001249269508 0.0001249269508 0 0 0"/>
        <body name="left_hip_roll_link" pos="0 0 -0.036">
          <joint name="left_hip_roll" type="hinge" axis="1 0 0" range="-0.35 0.6" armature="0.00669251522225" damping="0.0648" frictionloss="0.055771"/>
          <inertial pos="0 0 0" mass="0.4182822014" fullinertia="0.0001606203653 0.0002057948431 0.0002057948431 0 0 0"/>
          <body name="left_thigh" pos="0 0 0">
            <joint name="left_hip_pitch" type="hinge" axis="0 1 0" range="-1.6 0.7" armature="0.00669251522225" damping="0.0648" frictionloss="0.055771"/>
            <inertial pos="0.02515721118 0 -0.09388799032" mass="1.766080406" fullinertia="0.007017091811 0.00743873067 0.001566058961 0 0.001573577642 0"/>
            <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 0.05590491374 0 -0.2086399785" size="0.03"/>
            <body name="left_shank" pos="0.05590491374 0 -0.2086399785">
              <joint name="left_knee" type="hinge" axis="0 1 0" range="-0.45 2" armature="0.00669251522225" damping="0.0648" frictionloss="0.055771"/>
              <inertial pos="-0.01677147412 0 -0.06259199354" mass="1.194428064" fullinertia="0.00461960047 0.004912682627 0.0008305747855 0 -0.0010937975 0"/>
              <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 -0.05590491374 0 -0.2086399785" size="0.027"/>
              <body name="left_ankle_cross" pos="-0.05590491374 0 -0.2086399785">
                <joint name="left_ankle_pitch" type="hinge" axis="0 1 0" range="-0.6981317008 0.3490658504" armature="0" damping="0.00432" frictionloss="0"/>
                <inertial pos="0 0 0" mass="0.03718064012" fullinertia="2.230838407e-06 2.230838407e-06 3.569341452e-06 0 0 0"/>
                <body name="left_foot" pos="0 0 0">
                  <joint name="left_ankle_roll" type="hinge" axis="1 0 0" range="-0.6981317008 0.6981317008" armature="0" damping="0.00432" frictionloss="0"/>
                  <inertial pos="0.012 0 -0.021" mass="0.3253306011" fullinertia="8.686327049e-05 0.0002742536967 0.000312317377 0 0 0"/>
                  <site name="left_ankle_ball_a" pos="-0.027 0.018 0" size="0.005"/>
                  <site name="left_ankle_ball_b" pos="-0.027 -0.018 0" size="0.005"/>
                  <body name="left_sole" pos="0 0 -0.042">
                    <inertial pos="0.018 0 0.006" mass="0.1394274005" fullinertia="4.350134894e-05 0.0002041217143 0.0002442768056 0 0 0"/>
                    <geom name="left_sole_geom" type="box" rgba="0.2 0.2 0.2 1" pos="0.018 0 0.006" size="0.066 0.03 0.006" friction="1 0.005 0.0001"/>
                    <site name="left_ft" pos="0 0 0.012" size="0.005"/>
                  </body>
                </body>
              </body>
              <body name="left_ankle_crank_a_link" pos="-0.04690491374 0.018 -0.02863997848">
                <joint name="left_ankle_crank_a" type="hinge" axis="0 1 0" range="-1.221730476 0.872664626" armature="0.00334625761112" damping="0.0648" frictionloss="0.055771"/>
                <inertial pos="-0.018 0 0" mass="0.02788548009" fullinertia="7.22791644e-07 3.373027672e-06 3.373027672e-06 0 0 0"/>
                <geom type="capsule" rgba="0.9 0.5 0.1 1" fromto="0 0 0 -0.036 0 0" size="0.0072" contype="0" conaffinity="0"/>
                <body name="left_ankle_rod_a_cross" pos="-0.036 0 0">
                  <joint name="left_ankle_rod_a_u1" type="hinge" axis="0 1 0" range="-3.141592654 3.141592654" armature="0" damping="0.00432" frictionloss="0"/>
                  <inertial pos="0 0 0" mass="0.002323790008" fullinertia="3.13711651e-08 3.13711651e-08 3.13711651e-08 0 0 0"/>
                  <body name="left_ankle_rod_a" pos="0 0 0">
                    <joint name="left_ankle_rod_a_u2" type="hinge" axis="1 0 -1.927470529e-17" range="-3.141592654 3.141592654" armature="0" damping="0.00432" frictionloss="0"/>
                    <inertial pos="-1.734723476e-18 0 -0.09" mass="0.02323790008" fullinertia="6.2817621e-05 6.2817621e-05 1.505815925e-07 0 -1.207888716e-21 0"/>
                    <geom type="capsule" rgba="0.2 0.6 0.9 1" fromto="0 0 0 -3.469446952e-18 0 -0.18" size="0.0036" contype="0" conaffinity="0"/>
                    <site name="left_ankle_rod_a_end" pos="-3.469446952e-18 0 -0.18" size="0.005"/>
                  </body>
                </body>
              </body>
              <body name="left_ankle_crank_b_link" pos="-0.04396491374 -0.018 -0.05863997848">
                <joint name="left_ankle_crank_b" type="hinge" axis="0 1 0" range="-1.221730476 0.872664626" armature="0.00334625761112" damping="0.0648" frictionloss="0.055771"/>
                <inertial pos="-0.018 0 0" mass="0.02788548009" fullinertia="7.22791644e-07 3.373027672e-06 3.373027672e-06 0 0 0"/>
                <geom type="capsule" rgba="0.9 0.5 0.1 1" fromto="0 0 0 -0.036 0 0" size="0.0072" contype="0" conaffinity="0"/>
                <body name="left_ankle_rod_b_cross" pos="-0.036 0 0">
                  <joint name="left_ankle_rod_b_u1" type="hinge" axis="0 1 0" range="-3.141592654 3.141592654" armature="0" damping="0.00432" frictionloss="0"/>
                  <inertial pos="0 0 0" mass="0.002323790008" fullinertia="3.13711651e-08 3.13711651e-08 3.13711651e-08 0 0 0"/>
                  <body name="left_ankle_rod_b" pos="0 0 0">
                    <joint name="left_ankle_rod_b_u2" type="hinge" axis="0.9998079753 0 -0.01959623632" range="-3.141592654 3.141592654" armature="0" damping="0.00432" frictionloss="0"/>
                    <inertial pos="-0.00147 0 -0.075" mass="0.02323790008" fullinertia="4.364638235e-05 4.36630917e-05 1.672909393e-07 0 -8.525176949e-07 0"/>
                    <geom type="capsule" rgba="0.2 0.6 0.9 1" fromto="0 0 0 -0.00294 0 -0.15" size="0.0036" contype="0" conaffinity="0"/>
                    <site name="left_ankle_rod_b_end" pos="-0.00294 0 -0.15" size="0.005"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="right_hip_yaw_link" pos="0 -0.054 -0.012">
        <joint name="right_hip_yaw" type="hinge" axis="0 0 1" range="-0.6 0.6" armature="0.00669251522225" damping="0.0648" frictionloss="0.055771"/>
        <inertial pos="0 0 -0.018" mass="0.3253306011" fullinertia="0.0001249269508 0.0001249269508 0.0001249269508 0 0 0"/>
        <body name="right_hip_roll_link" pos="0 0 -0.036">
          <joint name="right_hip_roll" type="hinge" axis="1 0 0" range="-0.6 0.35" armature="0.00669251522225" damping="0.0648" frictionloss="0.055771"/>
          <inertial pos="0 0 0" mass="0.4182822014" fullinertia="0.0001606203653 0.0002057948431 0.0002057948431 0 0 0"/>
          <body name="right_thigh" pos="0 0 0">
            <joint name="right_hip_pitch" type="hinge" axis="0 1 0" range="-1.6 0.7" armature="0.00669251522225" damping="0.0648" frictionloss="0.055771"/>
            <inertial pos="0.02515721118 0 -0.09388799032" mass="1.766080406" fullinertia="0.007017091811 0.00743873067 0.001566058961 0 0.001573577642 0"/>
            <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 0.05590491374 0 -0.2086399785" size="0.03"/>
            <body name="right_shank" pos="0.05590491374 0 -0.2086399785">
              <joint name="right_knee" type="hinge" axis="0 1 0" range="-0.45 2" armature="0.00669251522225" damping="0.0648" frictionloss="0.055771"/>
              <inertial pos="-0.01677147412 0 -0.06259199354" mass="1.194428064" fullinertia="0.00461960047 0.004912682627 0.0008305747855 0 -0.0010937975 0"/>
              <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 -0.05590491374 0 -0.2086399785" size="0.027"/>
              <body name="right_ankle_cross" pos="-0.05590491374 0 -0.2086399785">
                <joint name="right_ankle_pitch" type="hinge" axis="0 1 0" range="-0.6981317008 0.3490658504" armature="0" damping="0.00432" frictionloss="0"/>
                <inertial pos="0 0 0" mass="0.03718064012" fullinertia="2.230838407e-06 2.230838407e-06 3.569341452e-06 0 0 0"/>
                <body name="right_foot" pos="0 0 0">
                  <joint name="right_ankle_roll" type="hinge" axis="1 0 0" range="-0.6981317008 0.6981317008" armature="0" damping="0.00432" frictionloss="0"/>
                  <inertial pos="0.012 0 -0.021" mass="0.3253306011" fullinertia="8.686327049e-05 0.0002742536967 0.000312317377 0 0 0"/>
                  <site name="right_ankle_ball_a" pos="-0.027 -0.018 0" size="0.005"/>
                  <site name="right_ankle_ball_b" pos="-0.027 0.018 0" size="0.005"/>
                  <body name="right_sole" pos="0 0 -0.042">
                    <inertial pos="0.018 0 0.006" mass="0.1394274005" fullinertia="4.350134894e-05 0.0002041217143 0.0002442768056 0 0 0"/>
                    <geom name="right_sole_geom" type="box" rgba="0.2 0.2 0.2 1" pos="0.018 0 0.006" size="0.066 0.03 0.006" friction="1 0.005 0.0001"/>
                    <site name="right_ft" pos="0 0 0.012" size="0.005"/>
                  </body>
                </body>
              </body>
              <body name="right_ankle_crank_a_link" pos="-0.04690491374 -0.018 -0.02863997848">
                <joint name="right_ankle_crank_a" type="hinge" axis="0 1 0" range="-1.221730476 0.872664626" armature="0.00334625761112" damping="0.0648" frictionloss="0.055771"/>
                <inertial pos="-0.018 0 0" mass="0.02788548009" fullinertia="7.22791644e-07 3.373027672e-06 3.373027672e-06 0 0 0"/>
                <geom type="capsule" rgba="0.9 0.5 0.1 1" fromto="0 0 0 -0.036 0 0" size="0.0072" contype="0" conaffinity="0"/>
                <body name="right_ankle_rod_a_cross" pos="-0.036 0 0">
                  <joint name="right_ankle_rod_a_u1" type="hinge" axis="0 1 0" range="-3.141592654 3.141592654" armature="0" damping="0.00432" frictionloss="0"/>
                  <inertial pos="0 0 0" mass="0.002323790008" fullinertia="3.13711651e-08 3.13711651e-08 3.13711651e-08 0 0 0"/>
                  <body name="right_ankle_rod_a" pos="0 0 0">
                    <joint name="right_ankle_rod_a_u2" type="hinge" axis="1 0 -1.927470529e-17" range="-3.141592654 3.141592654" armature="0" damping="0.00432" frictionloss="0"/>
                    <inertial pos="-1.734723476e-18 0 -0.09" mass="0.02323790008" fullinertia="6.2817621e-05 6.2817621e-05 1.505815925e-07 0 -1.207888716e-21 0"/>
                    <geom type="capsule" rgba="0.2 0.6 0.9 1" fromto="0 0 0 -3.469446952e-18 0 -0.18" size="0.0036" contype="0" conaffinity="0"/>
                    <site name="right_ankle_rod_a_end" pos="-3.469446952e-18 0 -0.18" size="0.005"/>
                  </body>
                </body>
              </body>
              <body name="right_ankle_crank_b_link" pos="-0.04396491374 0.018 -0.05863997848">
                <joint name="right_ankle_crank_b" type="hinge" axis="0 1 0" range="-1.221730476 0.872664626" armature="0.00334625761112" damping="0.0648" frictionloss="0.055771"/>
                <inertial pos="-0.018 0 0" mass="0.02788548009" fullinertia="7.22791644e-07 3.373027672e-06 3.373027672e-06 0 0 0"/>
                <geom type="capsule" rgba="0.9 0.5 0.1 1" fromto="0 0 0 -0.036 0 0" size="0.0072" contype="0" conaffinity="0"/>
                <body name="right_ankle_rod_b_cross" pos="-0.036 0 0">
                  <joint name="right_ankle_rod_b_u1" type="hinge" axis="0 1 0" range="-3.141592654 3.141592654" armature="0" damping="0.00432" frictionloss="0"/>
                  <inertial pos="0 0 0" mass="0.002323790008" fullinertia="3.13711651e-08 3.13711651e-08 3.13711651e-08 0 0 0"/>
                  <body name="right_ankle_rod_b" pos="0 0 0">
                    <joint name="right_ankle_rod_b_u2" type="hinge" axis="0.9998079753 0 -0.01959623632" range="-3.141592654 3.141592654" armature="0" damping="0.00432" frictionloss="0"/>
                    <inertial pos="-0.00147 0 -0.075" mass="0.02323790008" fullinertia="4.364638235e-05 4.36630917e-05 1.672909393e-07 0 -8.525176949e-07 0"/>
                    <geom type="capsule" rgba="0.2 0.6 0.9 1" fromto="0 0 0 -0.00294 0 -0.15" size="0.0036" contype="0" conaffinity="0"/>
                    <site name="right_ankle_rod_b_end" pos="-0.00294 0 -0.15" size="0.005"/>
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
    <connect name="left_ankle_a_ball" site1="left_ankle_rod_a_end" site2="left_ankle_ball_a"/>
    <connect name="left_ankle_b_ball" site1="left_ankle_rod_b_end" site2="left_ankle_ball_b"/>
    <connect name="right_ankle_a_ball" site1="right_ankle_rod_a_end" site2="right_ankle_ball_a"/>
    <connect name="right_ankle_b_ball" site1="right_ankle_rod_b_end" site2="right_ankle_ball_b"/>
  </equality>
  <actuator>
    <motor name="waist_yaw" joint="waist_yaw" ctrlrange="-22.3084 22.3084"/>
    <motor name="left_shoulder_pitch" joint="left_shoulder_pitch" ctrlrange="-11.1542 11.1542"/>
    <motor name="left_shoulder_roll" joint="left_shoulder_roll" ctrlrange="-11.1542 11.1542"/>
    <motor name="left_shoulder_yaw" joint="left_shoulder_yaw" ctrlrange="-11.1542 11.1542"/>
    <motor name="left_elbow" joint="left_elbow" ctrlrange="-11.1542 11.1542"/>
    <motor name="right_shoulder_pitch" joint="right_shoulder_pitch" ctrlrange="-11.1542 11.1542"/>
    <motor name="right_shoulder_roll" joint="right_shoulder_roll" ctrlrange="-11.1542 11.1542"/>
    <motor name="right_shoulder_yaw" joint="right_shoulder_yaw" ctrlrange="-11.1542 11.1542"/>
    <motor name="right_elbow" joint="right_elbow" ctrlrange="-11.1542 11.1542"/>
    <motor name="left_hip_yaw" joint="left_hip_yaw" ctrlrange="-41.8282 41.8282"/>
    <motor name="left_hip_roll" joint="left_hip_roll" ctrlrange="-41.8282 41.8282"/>
    <motor name="left_hip_pitch" joint="left_hip_pitch" ctrlrange="-41.8282 41.8282"/>
    <motor name="left_knee" joint="left_knee" ctrlrange="-41.8282 41.8282"/>
    <motor name="left_ankle_crank_a" joint="left_ankle_crank_a" ctrlrange="-16.7313 16.7313"/>
    <motor name="left_ankle_crank_b" joint="left_ankle_crank_b" ctrlrange="-16.7313 16.7313"/>
    <motor name="right_hip_yaw" joint="right_hip_yaw" ctrlrange="-41.8282 41.8282"/>
    <motor name="right_hip_roll" joint="right_hip_roll" ctrlrange="-41.8282 41.8282"/>
    <motor name="right_hip_pitch" joint="right_hip_pitch" ctrlrange="-41.8282 41.8282"/>
    <motor name="right_knee" joint="right_knee" ctrlrange="-41.8282 41.8282"/>
    <motor name="right_ankle_crank_a" joint="right_ankle_crank_a" ctrlrange="-16.7313 16.7313"/>
    <motor name="right_ankle_crank_b" joint="right_ankle_crank_b" ctrlrange="-16.7313 16.7313"/>
  </actuator>
  <sensor>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_accel" site="imu"/>
    <framepos name="truth_base_pos" objtype="body" objname="pelvis"/>
    <framequat name="truth_base_quat" objtype="body" objname="pelvis"/>
    <framelinvel name="truth_base_linvel" objtype="body" objname="pelvis"/>
    <frameangvel name="truth_base_angvel" objtype="body" objname="pelvis"/>
    <subtreecom name="truth_com" body="pelvis"/>
    <force name="left_ft_force" site="left_ft"/>
    <torque name="left_ft_torque" site="left_ft"/>
    <force name="right_ft_force" site="right_ft"/>
    <torque name="right_ft_torque" site="right_ft"/>
    <jointpos name="enc_pos_waist_yaw" joint="waist_yaw"/>
    <jointvel name="enc_vel_waist_yaw" joint="waist_yaw"/>
    <jointpos name="enc_pos_left_shoulder_pitch" joint="left_shoulder_pitch"/>
    <jointvel name="enc_vel_left_shoulder_pitch" joint="left_shoulder_pitch"/>
    <jointpos name="enc_pos_left_shoulder_roll" joint="left_shoulder_roll"/>
    <jointvel name="enc_vel_left_shoulder_roll" joint="left_shoulder_roll"/>
    <jointpos name="enc_pos_left_shoulder_yaw" joint="left_shoulder_yaw"/>
    <jointvel name="enc_vel_left_shoulder_yaw" joint="left_shoulder_yaw"/>
    <jointpos name="enc_pos_left_elbow" joint="left_elbow"/>
    <jointvel name="enc_vel_left_elbow" joint="left_elbow"/>
    <jointpos name="enc_pos_right_shoulder_pitch" joint="right_shoulder_pitch"/>
    <jointvel name="enc_vel_right_shoulder_pitch" joint="right_shoulder_pitch"/>
    <jointpos name="enc_pos_right_shoulder_roll" joint="right_shoulder_roll"/>
    <jointvel name="enc_vel_right_shoulder_roll" joint="right_shoulder_roll"/>
    <jointpos name="enc_pos_right_shoulder_yaw" joint="right_shoulder_yaw"/>
    <jointvel name="enc_vel_right_shoulder_yaw" joint="right_shoulder_yaw"/>
    <jointpos name="enc_pos_right_elbow" joint="right_elbow"/>
    <jointvel name="enc_vel_right_elbow" joint="right_elbow"/>
    <jointpos name="enc_pos_left_hip_yaw" joint="left_hip_yaw"/>
    <jointvel name="enc_vel_left_hip_yaw" joint="left_hip_yaw"/>
    <jointpos name="enc_pos_left_hip_roll" joint="left_hip_roll"/>
    <jointvel name="enc_vel_left_hip_roll" joint="left_hip_roll"/>
    <jointpos name="enc_pos_left_hip_pitch" joint="left_hip_pitch"/>
    <jointvel name="enc_vel_left_hip_pitch" joint="left_hip_pitch"/>
    <jointpos name="enc_pos_left_knee" joint="left_knee"/>
    <jointvel name="enc_vel_left_knee" joint="left_knee"/>
    <jointpos name="truth_pos_left_ankle_pitch" joint="left_ankle_pitch"/>
    <jointvel name="truth_vel_left_ankle_pitch" joint="left_ankle_pitch"/>
    <jointpos name="truth_pos_left_ankle_roll" joint="left_ankle_roll"/>
    <jointvel name="truth_vel_left_ankle_roll" joint="left_ankle_roll"/>
    <jointpos name="enc_pos_left_ankle_crank_a" joint="left_ankle_crank_a"/>
    <jointvel name="enc_vel_left_ankle_crank_a" joint="left_ankle_crank_a"/>
    <jointpos name="enc_pos_left_ankle_crank_b" joint="left_ankle_crank_b"/>
    <jointvel name="enc_vel_left_ankle_crank_b" joint="left_ankle_crank_b"/>
    <jointpos name="enc_pos_right_hip_yaw" joint="right_hip_yaw"/>
    <jointvel name="enc_vel_right_hip_yaw" joint="right_hip_yaw"/>
    <jointpos name="enc_pos_right_hip_roll" joint="right_hip_roll"/>
    <jointvel name="enc_vel_right_hip_roll" joint="right_hip_roll"/>
    <jointpos name="enc_pos_right_hip_pitch" joint="right_hip_pitch"/>
    <jointvel name="enc_vel_right_hip_pitch" joint="right_hip_pitch"/>
    <jointpos name="enc_pos_right_knee" joint="right_knee"/>
    <jointvel name="enc_vel_right_knee" joint="right_knee"/>
    <jointpos name="truth_pos_right_ankle_pitch" joint="right_ankle_pitch"/>
    <jointvel name="truth_vel_right_ankle_pitch" joint="right_ankle_pitch"/>
    <jointpos name="truth_pos_right_ankle_roll" joint="right_ankle_roll"/>
    <jointvel name="truth_vel_right_ankle_roll" joint="right_ankle_roll"/>
    <jointpos name="enc_pos_right_ankle_crank_a" joint="right_ankle_crank_a"/>
    <jointvel name="enc_vel_right_ankle_crank_a" joint="right_ankle_crank_a"/>
    <jointpos name="enc_pos_right_ankle_crank_b" joint="right_ankle_crank_b"/>
    <jointvel name="enc_vel_right_ankle_crank_b" joint="right_ankle_crank_b"/>
  </sensor>
</mujoco>
