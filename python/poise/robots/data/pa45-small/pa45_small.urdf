<?xml version="1.0"?>
<robot name="pa45">
  <link name="pelvis">
    <inertial><origin xyz="0 0 0.012" rpy="0 0 0"/><mass value="2.788548009"/><inertia ixx="0.008198331147" ixy="0" ixz="0" iyy="0.004350134894" iyz="0" izz="0.009269133583"/></inertial>
  </link>
  <link name="imu"/>
  <joint name="imu_fixed" type="fixed"><parent link="pelvis"/><child link="imu"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <joint name="waist_yaw" type="revolute"><parent link="pelvis"/><child link="torso"/><origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="22.3084" velocity="12.9099"/>
  </joint>
  <link name="torso">
    <inertial><origin xyz="0.008374679485 -3.551292265e-18 0.1475483259" rpy="0 0 0"/><mass value="7.082911944"/><inertia ixx="0.07488054507" ixy="0" ixz="0" iyy="0.06162133391" iyz="0" izz="0.03025819982"/></inertial>
  </link>
  <joint name="left_shoulder_pitch" type="revolute"><parent link="torso"/><child link="left_shoulder_pitch_link"/><origin xyz="0 0.108 0.228" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="1" effort="11.1542" velocity="12.9099"/>
  </joint>
  <link name="left_shoulder_pitch_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1394274005"/><inertia ixx="3.01163185e-05" ixy="0" ixz="0" iyy="3.01163185e-05" iyz="0" izz="3.01163185e-05"/></inertial>
  </link>
  <joint name="left_shoulder_roll" type="revolute"><parent link="left_shoulder_pitch_link"/><child link="left_shoulder_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.3" upper="2.5" effort="11.1542" velocity="12.9099"/>
  </joint>
  <link name="left_shoulder_roll_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1394274005"/><inertia ixx="3.01163185e-05" ixy="0" ixz="0" iyy="3.01163185e-05" iyz="0" izz="3.01163185e-05"/></inertial>
  </link>
  <joint name="left_shoulder_yaw" type="revolute"><parent link="left_shoulder_roll_link"/><child link="left_upper_arm"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" effort="11.1542" velocity="12.9099"/>
  </joint>
  <link name="left_upper_arm">
    <inertial><origin xyz="0 0 -0.078" rpy="0 0 0"/><mass value="0.5577096019"/><inertia ixx="0.001211345255" ixy="0" ixz="0" iyy="0.001211345255" iyz="0" izz="0.0001606203653"/></inertial>
  </link>
  <joint name="left_elbow" type="revolute"><parent link="left_upper_arm"/><child link="left_forearm"/><origin xyz="0 0 -0.156" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.2" upper="0.3" effort="11.1542" velocity="12.9099"/>
  </joint>
  <link name="left_forearm">
    <inertial><origin xyz="0 0 -0.072" rpy="0 0 0"/><mass value="0.3718064012"/><inertia ixx="0.0006834731171" ixy="0" ixz="0" iyy="0.0006834731171" iyz="0" izz="8.198331147e-05"/></inertial>
  </link>
  <joint name="right_shoulder_pitch" type="revolute"><parent link="torso"/><child link="right_shoulder_pitch_link"/><origin xyz="0 -0.108 0.228" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.5" upper="1" effort="11.1542" velocity="12.9099"/>
  </joint>
  <link name="right_shoulder_pitch_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1394274005"/><inertia ixx="3.01163185e-05" ixy="0" ixz="0" iyy="3.01163185e-05" iyz="0" izz="3.01163185e-05"/></inertial>
  </link>
  <joint name="right_shoulder_roll" type="revolute"><parent link="right_shoulder_pitch_link"/><child link="right_shoulder_roll_link"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-2.5" upper="0.3" effort="11.1542" velocity="12.9099"/>
  </joint>
  <link name="right_shoulder_roll_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1394274005"/><inertia ixx="3.01163185e-05" ixy="0" ixz="0" iyy="3.01163185e-05" iyz="0" izz="3.01163185e-05"/></inertial>
  </link>
  <joint name="right_shoulder_yaw" type="revolute"><parent link="right_shoulder_roll_link"/><child link="right_upper_arm"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" effort="11.1542" velocity="12.9099"/>
  </joint>
  <link name="right_upper_arm">
    <inertial><origin xyz="0 0 -0.078" rpy="0 0 0"/><mass value="0.5577096019"/><inertia ixx="0.001211345255" ixy="0" ixz="0" iyy="0.001211345255" iyz="0" izz="0.0001606203653"/></inertial>
  </link>
  <joint name="right_elbow" type="revolute"><parent link="right_upper_arm"/><child link="right_forearm"/><origin xyz="0 0 -0.156" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-2.2" upper="0.3" effort="11.1542" velocity="12.9099"/>
  </joint>
  <link name="right_forearm">
    <inertial><origin xyz="0 0 -0.072" rpy="0 0 0"/><mass value="0.3718064012"/><inertia ixx="0.0006834731171" ixy="0" ixz="0" iyy="0.0006834731171" iyz="0" izz="8.198331147e-05"/></inertial>
  </link>
  <joint name="left_hip_yaw" type="revolute"><parent link="pelvis"/><child link="left_hip_yaw_link"/><origin xyz="0 0.054 -0.012" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-0.6" upper="0.6" effort="41.8282" velocity="19.3649"/>
  </joint>
  <link name="left_hip_yaw_link">
    <inertial><origin xyz="0 0 -0.018" rpy="0 0 0"/><mass value="0.3253306011"/><inertia ixx="0.0001249269508" ixy="0" ixz="0" iyy="0.0001249269508" iyz="0" izz="0.0001249269508"/></inertial>
  </link>
  <joint name="left_hip_roll" type="revolute"><parent link="left_hip_yaw_link"/><child link="left_hip_roll_link"/><origin xyz="0 0 -0.036" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.35" upper="0.6" effort="41.8282" velocity="19.3649"/>
  </joint>
  <link name="left_hip_roll_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.4182822014"/><inertia ixx="0.0001606203653" ixy="0" ixz="0" iyy="0.0002057948431" iyz="0" izz="0.0002057948431"/></inertial>
  </link>
  <joint name="left_hip_pitch" type="revolute"><parent link="left_hip_roll_link"/><child link="left_thigh"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1.6" upper="0.7" effort="41.8282" velocity="19.3649"/>
  </joint>
  <link name="left_thigh">
    <inertial><origin xyz="0.02515721118 0 -0.09388799032" rpy="0 0 0"/><mass value="1.766080406"/><inertia ixx="0.007017091811" ixy="0" ixz="0.001573577642" iyy="0.00743873067" iyz="0" izz="0.001566058961"/></inertial>
  </link>
  <joint name="left_knee" type="revolute"><parent link="left_thigh"/><child link="left_shank"/><origin xyz="0.05590491374 0 -0.2086399785" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-0.45" upper="2" effort="41.8282" velocity="19.3649"/>
  </joint>
  <link name="left_shank">
    <inertial><origin xyz="-0.02133793523 -4.165770792e-20 -0.06398164945" rpy="0 0 0"/><mass value="1.301322404"/><inertia ixx="0.004985288404" ixy="2.21354941e-06" ixz="-0.001222936666" iyy="0.005561721844" iyz="-2.258723888e-05" izz="0.001185003091"/></inertial>
  </link>
  <joint name="left_ankle_pitch" type="revolute"><parent link="left_shank"/><child link="left_ankle_cross"/><origin xyz="-0.05590491374 0 -0.2086399785" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-0.6981317008" upper="0.3490658504" effort="25.0969" velocity="15.4919"/>
  </joint>
  <link name="left_ankle_cross">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.03718064012"/><inertia ixx="2.230838407e-06" ixy="0" ixz="0" iyy="2.230838407e-06" iyz="0" izz="3.569341452e-06"/></inertial>
  </link>
  <joint name="left_ankle_roll" type="revolute"><parent link="left_ankle_cross"/><child link="left_foot"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.6981317008" upper="0.6981317008" effort="16.7313" velocity="15.4919"/>
  </joint>
  <link name="left_foot">
    <inertial><origin xyz="0.012 0 -0.021" rpy="0 0 0"/><mass value="0.3253306011"/><inertia ixx="8.686327049e-05" ixy="0" ixz="0" iyy="0.0002742536967" iyz="0" izz="0.000312317377"/></inertial>
  </link>
  <joint name="left_sole_fixed" type="fixed"><parent link="left_foot"/><child link="left_sole"/><origin xyz="0 0 -0.042" rpy="0 0 0"/>
  </joint>
  <link name="left_sole">
    <inertial><origin xyz="0.018 0 0.006" rpy="0 0 0"/><mass value="0.1394274005"/><inertia ixx="4.350134894e-05" ixy="0" ixz="0" iyy="0.0002041217143" iyz="0" izz="0.0002442768056"/></inertial>
  </link>
  <link name="left_ft"/>
  <joint name="left_ft_fixed" type="fixed"><parent link="left_sole"/><child link="left_ft"/><origin xyz="0 0 0.012" rpy="0 0 0"/></joint>
  <joint name="right_hip_yaw" type="revolute"><parent link="pelvis"/><child link="right_hip_yaw_link"/><origin xyz="0 -0.054 -0.012" rpy="0 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-0.6" upper="0.6" effort="41.8282" velocity="19.3649"/>
  </joint>
  <link name="right_hip_yaw_link">
    <inertial><origin xyz="0 0 -0.018" rpy="0 0 0"/><mass value="0.3253306011"/><inertia ixx="0.0001249269508" ixy="0" ixz="0" iyy="0.0001249269508" iyz="0" izz="0.0001249269508"/></inertial>
  </link>
  <joint name="right_hip_roll" type="revolute"><parent link="right_hip_yaw_link"/><child link="right_hip_roll_link"/><origin xyz="0 0 -0.036" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.6" upper="0.35" effort="41.8282" velocity="19.3649"/>
  </joint>
  <link name="right_hip_roll_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.4182822014"/><inertia ixx="0.0001606203653" ixy="0" ixz="0" iyy="0.0002057948431" iyz="0" izz="0.0002057948431"/></inertial>
  </link>
  <joint name="right_hip_pitch" type="revolute"><parent link="right_hip_roll_link"/><child link="right_thigh"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1.6" upper="0.7" effort="41.8282" velocity="19.3649"/>
  </joint>
  <link name="right_thigh">
    <inertial><origin xyz="0.02515721118 0 -0.09388799032" rpy="0 0 0"/><mass value="1.766080406"/><inertia ixx="0.007017091811" ixy="0" ixz="0.001573577642" iyy="0.00743873067" iyz="0" izz="0.001566058961"/></inertial>
  </link>
  <joint name="right_knee" type="revolute"><parent link="right_thigh"/><child link="right_shank"/><origin xyz="0.05590491374 0 -0.2086399785" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-0.45" upper="2" effort="41.8282" velocity="19.3649"/>
  </joint>
  <link name="right_shank">
    <inertial><origin xyz="-0.02133793523 4.165770792e-20 -0.06398164945" rpy="0 0 0"/><mass value="1.301322404"/><inertia ixx="0.004985288404" ixy="-2.21354941e-06" ixz="-0.001222936666" iyy="0.005561721844" iyz="2.258723888e-05" izz="0.001185003091"/></inertial>
  </link>
  <joint name="right_ankle_pitch" type="revolute"><parent link="right_shank"/><child link="right_ankle_cross"/><origin xyz="-0.05590491374 0 -0.2086399785" rpy="0 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-0.6981317008" upper="0.3490658504" effort="25.0969" velocity="15.4919"/>
  </joint>
  <link name="right_ankle_cross">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.03718064012"/><inertia ixx="2.230838407e-06" ixy="0" ixz="0" iyy="2.230838407e-06" iyz="0" izz="3.569341452e-06"/></inertial>
  </link>
  <joint name="right_ankle_roll" type="revolute"><parent link="right_ankle_cross"/><child link="right_foot"/><origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-0.6981317008" upper="0.6981317008" effort="16.7313" velocity="15.4919"/>
  </joint>
  <link name="right_foot">
    <inertial><origin xyz="0.012 0 -0.021" rpy="0 0 0"/><mass value="0.3253306011"/><inertia ixx="8.686327049e-05" ixy="0" ixz="0" iyy="0.0002742536967" iyz="0" izz="0.000312317377"/></inertial>
  </link>
  <joint name="right_sole_fixed" type="fixed"><parent link="right_foot"/><child link="right_sole"/><origin xyz="0 0 -0.042" rpy="0 0 0"/>
  </joint>
  <link name="right_sole">
    <inertial><origin xyz="0.018 0 0.006" rpy="0 0 0"/><mass value="0.1394274005"/><inertia ixx="4.350134894e-05" ixy="0" ixz="0" iyy="0.0002041217143" iyz="0" izz="0.0002442768056"/></inertial>
  </link>
  <link name="right_ft"/>
  <joint name="right_ft_fixed" type="fixed"><parent link="right_sole"/><child link="right_ft"/><origin xyz="0 0 0.012" rpy="0 0 0"/></joint>
</robot>
