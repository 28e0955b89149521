<?xml version="1.0"?>
<robot name="pa45">
  <link name="pelvis">
    <inertial><origin xyz="0 0 0.02" rpy="0 0 0"/><mass value="6"/><inertia ixx="0.049" ixy="0" ixz="0" iyy="0.026" iyz="0" izz="0.0554"/></inertial>
  </link>
  <link name="imu"/>
  <joint name="imu_fixed" type="fixed"><parent link="pelvis"/><child link="imu"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <joint name="waist_yaw" type="revolute"><parent link="pelvis"/><child link="torso"/><origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="80" velocity="10"/>
  </joint>
  <link name="torso">
    <inertial><origin xyz="0.01395779914 -7.967889982e-18 0.2459138765" rpy="0 0 0"/><mass value="15.24"/><inertia ixx="0.447548" ixy="0" ixz="0" iyy="0.3683" iyz="0" izz="0.180848"/></inertial>
  </link>
  <joint name="left_shoulder_pitch" type="revolute"><parent link="torso"/><child link="left_shoulder_pitch_link"/><origin xyz="0 0.18 0.38" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="1" effort="40" velocity="10"/>
  </joint>
  <link name="left_shoulder_pitch_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.00018" ixy="0" ixz="0" iyy="0.00018" iyz="0" izz="0.00018"/></inertial>
  </link>
  <joint name="left_shoulder_roll" type="revolute"><parent link="left_shoulder_pitch_link"/><child link="left_shoulder_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.3" upper="2.5" effort="40" velocity="10"/>
  </joint>
  <link name="left_shoulder_roll_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.00018" ixy="0" ixz="0" iyy="0.00018" iyz="0" izz="0.00018"/></inertial>
  </link>
  <joint name="left_shoulder_yaw" type="revolute"><parent link="left_shoulder_roll_link"/><child link="left_upper_arm"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" effort="40" velocity="10"/>
  </joint>
  <link name="left_upper_arm">
    <inertial><origin xyz="0 0 -0.13" rpy="0 0 0"/><mass value="1.2"/><inertia ixx="0.00724" ixy="0" ixz="0" iyy="0.00724" iyz="0" izz="0.00096"/></inertial>
  </link>
  <joint name="left_elbow" type="revolute"><parent link="left_upper_arm"/><child link="left_forearm"/><origin xyz="0 0 -0.26" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.2" upper="0.3" effort="40" velocity="10"/>
  </joint>
  <link name="left_forearm">
    <inertial><origin xyz="0 0 -0.12" rpy="0 0 0"/><mass value="0.8"/><inertia ixx="0.004085" ixy="0" ixz="0" iyy="0.004085" iyz="0" izz="0.00049"/></inertial>
  </link>
  <joint name="right_shoulder_pitch" type="revolute"><parent link="torso"/><child link="right_shoulder_pitch_link"/><origin xyz="0 -0.18 0.38" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="1" effort="40" velocity="10"/>
  </joint>
  <link name="right_shoulder_pitch_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.00018" ixy="0" ixz="0" iyy="0.00018" iyz="0" izz="0.00018"/></inertial>
  </link>
  <joint name="right_shoulder_roll" type="revolute"><parent link="right_shoulder_pitch_link"/><child link="right_shoulder_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-2.5" upper="0.3" effort="40" velocity="10"/>
  </joint>
  <link name="right_shoulder_roll_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.00018" ixy="0" ixz="0" iyy="0.00018" iyz="0" izz="0.00018"/></inertial>
  </link>
  <joint name="right_shoulder_yaw" type="revolute"><parent link="right_shoulder_roll_link"/><child link="right_upper_arm"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" effort="40" velocity="10"/>
  </joint>
  <link name="right_upper_arm">
    <inertial><origin xyz="0 0 -0.13" rpy="0 0 0"/><mass value="1.2"/><inertia ixx="0.00724" ixy="0" ixz="0" iyy="0.00724" iyz="0" izz="0.00096"/></inertial>
  </link>
  <joint name="right_elbow" type="revolute"><parent link="right_upper_arm"/><child link="right_forearm"/><origin xyz="0 0 -0.26" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.2" upper="0.3" effort="40" velocity="10"/>
  </joint>
  <link name="right_forearm">
    <inertial><origin xyz="0 0 -0.12" rpy="0 0 0"/><mass value="0.8"/><inertia ixx="0.004085" ixy="0" ixz="0" iyy="0.004085" iyz="0" izz="0.00049"/></inertial>
  </link>
  <joint name="left_hip_yaw" type="revolute"><parent link="pelvis"/><child link="left_hip_yaw_link"/><origin xyz="0 0.09 -0.02" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-0.6" upper="0.6" effort="150" velocity="15"/>
  </joint>
  <link name="left_hip_yaw_link">
    <inertial><origin xyz="0 0 -0.03" rpy="0 0 0"/><mass value="0.7"/><inertia ixx="0.0007466666667" ixy="0" ixz="0" iyy="0.0007466666667" iyz="0" izz="0.0007466666667"/></inertial>
  </link>
  <joint name="left_hip_roll" type="revolute"><parent link="left_hip_yaw_link"/><child link="left_hip_roll_link"/><origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.35" upper="0.6" effort="150" velocity="15"/>
  </joint>
  <link name="left_hip_roll_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.9"/><inertia ixx="0.00096" ixy="0" ixz="0" iyy="0.00123" iyz="0" izz="0.00123"/></inertial>
  </link>
  <joint name="left_hip_pitch" type="revolute"><parent link="left_hip_roll_link"/><child link="left_thigh"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1.6" upper="0.7" effort="150" velocity="15"/>
  </joint>
  <link name="left_thigh">
    <inertial><origin xyz="0.04192868531 0 -0.1564799839" rpy="0 0 0"/><mass value="3.8"/><inertia ixx="0.04193993785" ixy="0" ixz="0.009405" iyy="0.04446" iyz="0" izz="0.009360062155"/></inertial>
  </link>
  <joint name="left_knee" type="revolute"><parent link="left_thigh"/><child link="left_shank"/><origin xyz="0.09317485624 0 -0.3477332975" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-0.45" upper="2" effort="150" velocity="15"/>
  </joint>
  <link name="left_shank">
    <inertial><origin xyz="-0.03556322539 0 -0.1066360824" rpy="0 0 0"/><mass value="2.8"/><inertia ixx="0.0297962021" ixy="1.323e-05" ixz="-0.007309279846" iyy="0.03324144457" iyz="-0.000135" izz="0.007082557462"/></inertial>
  </link>
  <joint name="left_ankle_pitch" type="revolute"><parent link="left_shank"/><child link="left_ankle_cross"/><origin xyz="-0.09317485624 0 -0.3477332975" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-0.6981317008" upper="0.3490658504" effort="90" velocity="12"/>
  </joint>
  <link name="left_ankle_cross">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.08"/><inertia ixx="1.333333333e-05" ixy="0" ixz="0" iyy="1.333333333e-05" iyz="0" izz="2.133333333e-05"/></inertial>
  </link>
  <joint name="left_ankle_roll" type="revolute"><parent link="left_ankle_cross"/><child link="left_foot"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.6981317008" upper="0.6981317008" effort="60" velocity="12"/>
  </joint>
  <link name="left_foot">
    <inertial><origin xyz="0.02 0 -0.035" rpy="0 0 0"/><mass value="0.7"/><inertia ixx="0.0005191666667" ixy="0" ixz="0" iyy="0.001639166667" iyz="0" izz="0.001866666667"/></inertial>
  </link>
  <joint name="left_sole_fixed" type="fixed"><parent link="left_foot"/><child link="left_sole"/><origin xyz="0 0 -0.07" rpy="0 0 0"/>
  </joint>
  <link name="left_sole">
    <inertial><origin xyz="0.03 0 0.01" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="7.25e-05" ixy="0" ixz="0" iyy="0.00122" iyz="0" izz="0.0012725"/></inertial>
  </link>
  <link name="left_ft"/>
  <joint name="left_ft_fixed" type="fixed"><parent link="left_sole"/><child link="left_ft"/><origin xyz="0 0 0.02" rpy="0 0 0"/></joint>
  <joint name="right_hip_yaw" type="revolute"><parent link="pelvis"/><child link="right_hip_yaw_link"/><origin xyz="0 -0.09 -0.02" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-0.6" upper="0.6" effort="150" velocity="15"/>
  </joint>
  <link name="right_hip_yaw_link">
    <inertial><origin xyz="0 0 -0.03" rpy="0 0 0"/><mass value="0.7"/><inertia ixx="0.0007466666667" ixy="0" ixz="0" iyy="0.0007466666667" iyz="0" izz="0.0007466666667"/></inertial>
  </link>
  <joint name="right_hip_roll" type="revolute"><parent link="right_hip_yaw_link"/><child link="right_hip_roll_link"/><origin xyz="0 0 -0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.6" upper="0.35" effort="150" velocity="15"/>
  </joint>
  <link name="right_hip_roll_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.9"/><inertia ixx="0.00096" ixy="0" ixz="0" iyy="0.00123" iyz="0" izz="0.00123"/></inertial>
  </link>
  <joint name="right_hip_pitch" type="revolute"><parent link="right_hip_roll_link"/><child link="right_thigh"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1.6" upper="0.7" effort="150" velocity="15"/>
  </joint>
  <link name="right_thigh">
    <inertial><origin xyz="0.04192868531 0 -0.1564799839" rpy="0 0 0"/><mass value="3.8"/><inertia ixx="0.04193993785" ixy="0" ixz="0.009405" iyy="0.04446" iyz="0" izz="0.009360062155"/></inertial>
  </link>
  <joint name="right_knee" type="revolute"><parent link="right_thigh"/><child link="right_shank"/><origin xyz="0.09317485624 0 -0.3477332975" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-0.45" upper="2" effort="150" velocity="15"/>
  </joint>
  <link name="right_shank">
    <inertial><origin xyz="-0.03556322539 0 -0.1066360824" rpy="0 0 0"/><mass value="2.8"/><inertia ixx="0.0297962021" ixy="-1.323e-05" ixz="-0.007309279846" iyy="0.03324144457" iyz="0.000135" izz="0.007082557462"/></inertial>
  </link>
  <joint name="right_ankle_pitch" type="revolute"><parent link="right_shank"/><child link="right_ankle_cross"/><origin xyz="-0.09317485624 0 -0.3477332975" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-0.6981317008" upper="0.3490658504" effort="90" velocity="12"/>
  </joint>
  <link name="right_ankle_cross">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.08"/><inertia ixx="1.333333333e-05" ixy="0" ixz="0" iyy="1.333333333e-05" iyz="0" izz="2.133333333e-05"/></inertial>
  </link>
  <joint name="right_ankle_roll" type="revolute"><parent link="right_ankle_cross"/><child link="right_foot"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.6981317008" upper="0.6981317008" effort="60" velocity="12"/>
  </joint>
  <link name="right_foot">
    <inertial><origin xyz="0.02 0 -0.035" rpy="0 0 0"/><mass value="0.7"/><inertia ixx="0.0005191666667" ixy="0" ixz="0" iyy="0.001639166667" iyz="0" izz="0.001866666667"/></inertial>
  </link>
  <joint name="right_sole_fixed" type="fixed"><parent link="right_foot"/><child link="right_sole"/><origin xyz="0 0 -0.07" rpy="0 0 0"/>
  </joint>
  <link name="right_sole">
    <inertial><origin xyz="0.03 0 0.01" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="7.25e-05" ixy="0" ixz="0" iyy="0.00122" iyz="0" izz="0.0012725"/></inertial>
  </link>
  <link name="right_ft"/>
  <joint name="right_ft_fixed" type="fixed"><parent link="right_sole"/><child link="right_ft"/><origin xyz="0 0 0.02" rpy="0 0 0"/></joint>
</robot>
