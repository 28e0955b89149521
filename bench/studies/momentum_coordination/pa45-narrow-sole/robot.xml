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
    <body name="pelvis" pos="0 0 0.8454665949">
      <freejoint name="floating_base"/>
      <inertial pos="0 0 0.02" mass="6" fullinertia="0.049 0.026 0.0554 0 0 0"/>
      <geom type="box" rgba="0.3 0.35 0.45 1" pos="0 0 0.02" size="0.09 0.14 0.07"/>
      <site name="imu" pos="0 0 0" size="0.005"/>
      <body name="torso" pos="0 0 0.1">
        <joint name="waist_yaw" type="hinge" axis="0 0 1" range="-1 1" armature="0.03" damping="0.3" frictionloss="0.2"/>
        <inertial pos="0.01395779914 -7.967889982e-18 0.2459138765" mass="15.24" fullinertia="0.447548 0.3683 0.180848 0 0 0"/>
        <geom type="box" rgba="0.3 0.35 0.45 1" pos="0 0 0.22" size="0.1 0.15 0.2"/>
        <geom type="sphere" rgba="0.8 0.8 0.85 1" pos="0 0 0.565" size="0.09"/>
        <body name="left_shoulder_pitch_link" pos="0 0.18 0.38">
          <joint name="left_shoulder_pitch" type="hinge" axis="0 1 0" range="-2.5 1" armature="0.01" damping="0.3" frictionloss="0.2"/>
          <inertial pos="0 0 0" mass="0.3" fullinertia="0.00018 0.00018 0.00018 0 0 0"/>
          <body name="left_shoulder_roll_link" pos="0 0 0">
            <joint name="left_shoulder_roll" type="hinge" axis="1 0 0" range="-0.3 2.5" armature="0.01" damping="0.3" frictionloss="0.2"/>
            <inertial pos="0 0 0" mass="0.3" fullinertia="0.00018 0.00018 0.00018 0 0 0"/>
            <body name="left_upper_arm" pos="0 0 0">
              <joint name="left_shoulder_yaw" type="hinge" axis="0 0 1" range="-1.5 1.5" armature="0.01" damping="0.3" frictionloss="0.2"/>
              <inertial pos="0 0 -0.13" mass="1.2" fullinertia="0.00724 0.00724 0.00096 0 0 0"/>
              <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 0 0 -0.26" size="0.04"/>
              <body name="left_forearm" pos="0 0 -0.26">
                <joint name="left_elbow" type="hinge" axis="0 1 0" range="-2.2 0.3" armature="0.01" damping="0.3" frictionloss="0.2"/>
                <inertial pos="0 0 -0.12" mass="0.8" fullinertia="0.004085 0.004085 0.00049 0 0 0"/>
                <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 0 0 -0.24" size="0.035"/>
              </body>
            </body>
          </body>
        </body>
        <body name="right_shoulder_pitch_link" pos="0 -0.18 0.38">
          <joint name="right_shoulder_pitch" type="hinge" axis="0 1 0" range="-2.5 1" armature="0.01" damping="0.3" frictionloss="0.2"/>
          <inertial pos="0 0 0" mass="0.3" fullinertia="0.00018 0.00018 0.00018 0 0 0"/>
          <body name="right_shoulder_roll_link" pos="0 0 0">
            <joint name="right_shoulder_roll" type="hinge" axis="1 0 0" range="-2.5 0.3" armature="0.01" damping="0.3" frictionloss="0.2"/>
            <inertial pos="0 0 0" mass="0.3" fullinertia="0.00018 0.00018 0.00018 0 0 0"/>
            <body name="right_upper_arm" pos="0 0 0">
              <joint name="right_shoulder_yaw" type="hinge" axis="0 0 1" range="-1.5 1.5" armature="0.01" damping="0.3" frictionloss="0.2"/>
              <inertial pos="0 0 -0.13" mass="1.2" fullinertia="0.00724 0.00724 0.00096 0 0 0"/>
              <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 0 0 -0.26" size="0.04"/>
              <body name="right_forearm" pos="0 0 -0.26">
                <joint name="right_elbow" type="hinge" axis="0 1 0" range="-2.2 0.3" armature="0.01" damping="0.3" frictionloss="0.2"/>
                <inertial pos="0 0 -0.12" mass="0.8" fullinertia="0.004085 0.004085 0.00049 0 0 0"/>
                <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 0 0 -0.24" size="0.035"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="left_hip_yaw_link" pos="0 0.09 -0.02">
        <joint name="left_hip_yaw" type="hinge" axis="0 0 1" range="-0.6 0.6" armature="0.04" damping="0.3" frictionloss="0.2"/>
        <inertial pos="0 0 -0.03" mass="0.7" fullinertia="0.0007466666667 0.0007466666667 0.0007466666667 0 0 0"/>
        <body name="left_hip_roll_link" pos="0 0 -0.06">
          <joint name="left_hip_roll" type="hinge" axis="1 0 0" range="-0.35 0.6" armature="0.04" damping="0.3" frictionloss="0.2"/>
          <inertial pos="0 0 0" mass="0.9" fullinertia="0.00096 0.00123 0.00123 0 0 0"/>
          <body name="left_thigh" pos="0 0 0">
            <joint name="left_hip_pitch" type="hinge" axis="0 1 0" range="-1.6 0.7" armature="0.04" damping="0.3" frictionloss="0.2"/>
            <inertial pos="0.04192868531 0 -0.1564799839" mass="3.8" fullinertia="0.04193993785 0.04446 0.009360062155 0 0.009405 0"/>
            <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 0.09317485624 0 -0.3477332975" size="0.05"/>
            <body name="left_shank" pos="0.09317485624 0 -0.3477332975">
              <joint name="left_knee" type="hinge" axis="0 1 0" range="-0.45 2" armature="0.04" damping="0.3" frictionloss="0.2"/>
              <inertial pos="-0.02795245687 0 -0.1043199892" mass="2.57" fullinertia="0.0276105489 0.02936225 0.004964201099 0 -0.0065374375 0"/>
              <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 -0.09317485624 0 -0.3477332975" size="0.045"/>
              <body name="left_ankle_cross" pos="-0.09317485624 0 -0.3477332975">
                <joint name="left_ankle_pitch" type="hinge" axis="0 1 0" range="-0.6981317008 0.3490658504" armature="0" damping="0.02" frictionloss="0"/>
                <inertial pos="0 0 0" mass="0.08" fullinertia="1.333333333e-05 1.333333333e-05 2.133333333e-05 0 0 0"/>
                <body name="left_foot" pos="0 0 0">
                  <joint name="left_ankle_roll" type="hinge" axis="1 0 0" range="-0.6981317008 0.6981317008" armature="0" damping="0.02" frictionloss="0"/>
                  <inertial pos="0.02 0 -0.035" mass="0.7" fullinertia="0.0005191666667 0.001639166667 0.001866666667 0 0 0"/>
                  <site name="left_ankle_ball_a" pos="-0.045 0.03 0" size="0.005"/>
                  <site name="left_ankle_ball_b" pos="-0.045 -0.03 0" size="0.005"/>
                  <body name="left_sole" pos="0 0 -0.07">
                    <inertial pos="0.03 0 0.01" mass="0.3" fullinertia="7.25e-05 0.00122 0.0012725 0 0 0"/>
                    <geom name="left_sole_geom" type="box" rgba="0.2 0.2 0.2 1" pos="0.03 0 0.01" size="0.11 0.025 0.01" friction="1 0.005 0.0001"/>
                    <site name="left_ft" pos="0 0 0.02" size="0.005"/>
                  </body>
                </body>
              </body>
              <body name="left_ankle_crank_a_link" pos="-0.07817485624 0.03 -0.04773329746">
                <joint name="left_ankle_crank_a" type="hinge" axis="0 1 0" range="-1.221730476 0.872664626" armature="0.02" damping="0.3" frictionloss="0.2"/>
                <inertial pos="-0.03 0 0" mass="0.06" fullinertia="4.32e-06 2.016e-05 2.016e-05 0 0 0"/>
                <geom type="capsule" rgba="0.9 0.5 0.1 1" fromto="0 0 0 -0.06 0 0" size="0.012" contype="0" conaffinity="0"/>
                <body name="left_ankle_rod_a_cross" pos="-0.06 0 0">
                  <joint name="left_ankle_rod_a_u1" type="hinge" axis="0 1 0" range="-3.141592654 3.141592654" armature="0" damping="0.02" frictionloss="0"/>
                  <inertial pos="0 0 0" mass="0.005" fullinertia="1.875e-07 1.875e-07 1.875e-07 0 0 0"/>
                  <body name="left_ankle_rod_a" pos="0 0 0">
                    <joint name="left_ankle_rod_a_u2" type="hinge" axis="1 -0 0" range="-3.141592654 3.141592654" armature="0" damping="0.02" frictionloss="0"/>
                    <inertial pos="0 0 -0.15" mass="0.05" fullinertia="0.00037545 0.00037545 9e-07 0 0 0"/>
                    <geom type="capsule" rgba="0.2 0.6 0.9 1" fromto="0 0 0 0 0 -0.3" size="0.006" contype="0" conaffinity="0"/>
                    <site name="left_ankle_rod_a_end" pos="0 0 -0.3" size="0.005"/>
                  </body>
                </body>
              </body>
              <body name="left_ankle_crank_b_link" pos="-0.07327485624 -0.03 -0.09773329746">
                <joint name="left_ankle_crank_b" type="hinge" axis="0 1 0" range="-1.221730476 0.872664626" armature="0.02" damping="0.3" frictionloss="0.2"/>
                <inertial pos="-0.03 0 0" mass="0.06" fullinertia="4.32e-06 2.016e-05 2.016e-05 0 0 0"/>
                <geom type="capsule" rgba="0.9 0.5 0.1 1" fromto="0 0 0 -0.06 0 0" size="0.012" contype="0" conaffinity="0"/>
                <body name="left_ankle_rod_b_cross" pos="-0.06 0 0">
                  <joint name="left_ankle_rod_b_u1" type="hinge" axis="0 1 0" range="-3.141592654 3.141592654" armature="0" damping="0.02" frictionloss="0"/>
                  <inertial pos="0 0 0" mass="0.005" fullinertia="1.875e-07 1.875e-07 1.875e-07 0 0 0"/>
                  <body name="left_ankle_rod_b" pos="0 0 0">
                    <joint name="left_ankle_rod_b_u2" type="hinge" axis="0.9998079753 0 -0.01959623632" range="-3.141592654 3.141592654" armature="0" damping="0.02" frictionloss="0"/>
                    <inertial pos="-0.00245 0 -0.125" mass="0.05" fullinertia="0.0002608668395 0.0002609667083 9.998688611e-07 0 -5.095350054e-06 0"/>
                    <geom type="capsule" rgba="0.2 0.6 0.9 1" fromto="0 0 0 -0.0049 0 -0.25" size="0.006" contype="0" conaffinity="0"/>
                    <site name="left_ankle_rod_b_end" pos="-0.0049 0 -0.25" size="0.005"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="right_hip_yaw_link" pos="0 -0.09 -0.02">
        <joint name="right_hip_yaw" type="hinge" axis="0 0 1" range="-0.6 0.6" armature="0.04" damping="0.3" frictionloss="0.2"/>
        <inertial pos="0 0 -0.03" mass="0.7" fullinertia="0.0007466666667 0.0007466666667 0.0007466666667 0 0 0"/>
        <body name="right_hip_roll_link" pos="0 0 -0.06">
          <joint name="right_hip_roll" type="hinge" axis="1 0 0" range="-0.6 0.35" armature="0.04" damping="0.3" frictionloss="0.2"/>
          <inertial pos="0 0 0" mass="0.9" fullinertia="0.00096 0.00123 0.00123 0 0 0"/>
          <body name="right_thigh" pos="0 0 0">
            <joint name="right_hip_pitch" type="hinge" axis="0 1 0" range="-1.6 0.7" armature="0.04" damping="0.3" frictionloss="0.2"/>
            <inertial pos="0.04192868531 0 -0.1564799839" mass="3.8" fullinertia="0.04193993785 0.04446 0.009360062155 0 0.009405 0"/>
            <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 0.09317485624 0 -0.3477332975" size="0.05"/>
            <body name="right_shank" pos="0.09317485624 0 -0.3477332975">
              <joint name="right_knee" type="hinge" axis="0 1 0" range="-0.45 2" armature="0.04" damping="0.3" frictionloss="0.2"/>
              <inertial pos="-0.02795245687 0 -0.1043199892" mass="2.57" fullinertia="0.0276105489 0.02936225 0.004964201099 0 -0.0065374375 0"/>
              <geom type="capsule" rgba="0.7 0.7 0.75 1" fromto="0 0 0 -0.09317485624 0 -0.3477332975" size="0.045"/>
              <body name="right_ankle_cross" pos="-0.09317485624 0 -0.3477332975">
                <joint name="right_ankle_pitch" type="hinge" axis="0 1 0" range="-0.6981317008 0.3490658504" armature="0" damping="0.02" frictionloss="0"/>
                <inertial pos="0 0 0" mass="0.08" fullinertia="1.333333333e-05 1.333333333e-05 2.133333333e-05 0 0 0"/>
                <body name="right_foot" pos="0 0 0">
                  <joint name="right_ankle_roll" type="hinge" axis="1 0 0" range="-0.6981317008 0.6981317008" armature="0" damping="0.02" frictionloss="0"/>
                  <inertial pos="0.02 0 -0.035" mass="0.7" fullinertia="0.0005191666667 0.001639166667 0.001866666667 0 0 0"/>
                  <site name="right_ankle_ball_a" pos="-0.045 -0.03 0" size="0.005"/>
                  <site name="right_ankle_ball_b" pos="-0.045 0.03 0" size="0.005"/>
                  <body name="right_sole" pos="0 0 -0.07">
                    <inertial pos="0.03 0 0.01" mass="0.3" fullinertia="7.25e-05 0.00122 0.0012725 0 0 0"/>
                    <geom name="right_sole_geom" type="box" rgba="0.2 0.2 0.2 1" pos="0.03 0 0.01" size="0.11 0.025 0.01" friction="1 0.005 0.0001"/>
                    <site name="right_ft" pos="0 0 0.02" size="0.005"/>
                  </body>
                </body>
              </body>
              <body name="right_ankle_crank_a_link" pos="-0.07817485624 -0.03 -0.04773329746">
                <joint name="right_ankle_crank_a" type="hinge" axis="0 1 0" range="-1.221730476 0.872664626" armature="0.02" damping="0.3" frictionloss="0.2"/>
                <inertial pos="-0.03 0 0" mass="0.06" fullinertia="4.32e-06 2.016e-05 2.016e-05 0 0 0"/>
                <geom type="capsule" rgba="0.9 0.5 0.1 1" fromto="0 0 0 -0.06 0 0" size="0.012" contype="0" conaffinity="0"/>
                <body name="right_ankle_rod_a_cross" pos="-0.06 0 0">
                  <joint name="right_ankle_rod_a_u1" type="hinge" axis="0 1 0" range="-3.141592654 3.141592654" armature="0" damping="0.02" frictionloss="0"/>
                  <inertial pos="0 0 0" mass="0.005" fullinertia="1.875e-07 1.875e-07 1.875e-07 0 0 0"/>
                  <body name="right_ankle_rod_a" pos="0 0 0">
                    <joint name="right_ankle_rod_a_u2" type="hinge" axis="1 -0 0" range="-3.141592654 3.141592654" armature="0" damping="0.02" frictionloss="0"/>
                    <inertial pos="0 0 -0.15" mass="0.05" fullinertia="0.00037545 0.00037545 9e-07 0 0 0"/>
                    <geom type="capsule" rgba="0.2 0.6 0.9 1" fromto="0 0 0 0 0 -0.3" size="0.006" contype="0" conaffinity="0"/>
                    <site name="right_ankle_rod_a_end" pos="0 0 -0.3" size="0.005"/>
                  </body>
                </body>
              </body>
              <body name="right_ankle_crank_b_link" pos="-0.07327485624 0.03 -0.09773329746">
                <joint name="right_ankle_crank_b" type="hinge" axis="0 1 0" range="-1.221730476 0.872664626" armature="0.02" damping="0.3" frictionloss="0.2"/>
                <inertial pos="-0.03 0 0" mass="0.06" fullinertia="4.32e-06 2.016e-05 2.016e-05 0 0 0"/>
                <geom type="capsule" rgba="0.9 0.5 0.1 1" fromto="0 0 0 -0.06 0 0" size="0.012" contype="0" conaffinity="0"/>
                <body name="right_ankle_rod_b_cross" pos="-0.06 0 0">
                  <joint name="right_ankle_rod_b_u1" type="hinge" axis="0 1 0" range="-3.141592654 3.141592654" armature="0" damping="0.02" frictionloss="0"/>
                  <inertial pos="0 0 0" mass="0.005" fullinertia="1.875e-07 1.875e-07 1.875e-07 0 0 0"/>
                  <body name="right_ankle_rod_b" pos="0 0 0">
                    <joint name="right_ankle_rod_b_u2" type="hinge" axis="0.9998079753 0 -0.01959623632" range="-3.141592654 3.141592654" armature="0" damping="0.02" frictionloss="0"/>
                    <inertial pos="-0.00245 0 -0.125" mass="0.05" fullinertia="0.0002608668395 0.0002609667083 9.998688611e-07 0 -5.095350054e-06 0"/>
                    <geom type="capsule" rgba="0.2 0.6 0.9 1" fromto="0 0 0 -0.0049 0 -0.25" size="0.006" contype="0" conaffinity="0"/>
                    <site name="right_ankle_rod_b_end" pos="-0.0049 0 -0.25" size="0.005"/>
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
    <motor name="waist_yaw" joint="waist_yaw" ctrlrange="-80 80"/>
    <motor name="left_shoulder_pitch" joint="left_shoulder_pitch" ctrlrange="-40 40"/>
    <motor name="left_shoulder_roll" joint="left_shoulder_roll" ctrlrange="-40 40"/>
    <motor name="left_shoulder_yaw" joint="left_shoulder_yaw" ctrlrange="-40 40"/>
    <motor name="left_elbow" joint="left_elbow" ctrlrange="-40 40"/>
    <motor name="right_shoulder_pitch" joint="right_shoulder_pitch" ctrlrange="-40 40"/>
    <motor name="right_shoulder_roll" joint="right_shoulder_roll" ctrlrange="-40 40"/>
    <motor name="right_shoulder_yaw" joint="right_shoulder_yaw" ctrlrange="-40 40"/>
    <motor name="right_elbow" joint="right_elbow" ctrlrange="-40 40"/>
    <motor name="left_hip_yaw" joint="left_hip_yaw" ctrlrange="-150 150"/>
    <motor name="left_hip_roll" joint="left_hip_roll" ctrlrange="-150 150"/>
    <motor name="left_hip_pitch" joint="left_hip_pitch" ctrlrange="-150 150"/>
    <motor name="left_knee" joint="left_knee" ctrlrange="-150 150"/>
    <motor name="left_ankle_crank_a" joint="left_ankle_crank_a" ctrlrange="-60 60"/>
    <motor name="left_ankle_crank_b" joint="left_ankle_crank_b" ctrlrange="-60 60"/>
    <motor name="right_hip_yaw" joint="right_hip_yaw" ctrlrange="-150 150"/>
    <motor name="right_hip_roll" joint="right_hip_roll" ctrlrange="-150 150"/>
    <motor name="right_hip_pitch" joint="right_hip_pitch" ctrlrange="-150 150"/>
    <motor name="right_knee" joint="right_knee" ctrlrange="-150 150"/>
    <motor name="right_ankle_crank_a" joint="right_ankle_crank_a" ctrlrange="-60 60"/>
    <motor name="right_ankle_crank_b" joint="right_ankle_crank_b" ctrlrange="-60 60"/>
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
