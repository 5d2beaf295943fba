<?xml version="1.0"?>
<!-- dualasm: a NEXTAGE-like dual-arm robot. Joint origins, axes and limits are the published
     NEXTAGE OPEN kinematics; link geometry is primitives sized like the real robot; each wrist
     carries a parallel-jaw gripper (0.085 m stroke, approach along the flange +x). -->
<robot name="nextage">
  <link name="WAIST">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="10"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="-0.07 0 -0.13" rpy="0 0 0"/><geometry><box size="0.24 0.26 0.22"/></geometry></visual>
    <collision><origin xyz="-0.07 0 -0.13" rpy="0 0 0"/><geometry><box size="0.24 0.26 0.22"/></geometry></collision>
  </link>
  <link name="CHEST_JOINT0_Link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="8"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="-0.04 0 0.2" rpy="0 0 0"/><geometry><box size="0.2 0.16 0.3"/></geometry></visual>
    <collision><origin xyz="-0.04 0 0.2" rpy="0 0 0"/><geometry><box size="0.2 0.16 0.3"/></geometry></collision>
    <visual><origin xyz="-0.02 0 0.45" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.2"/></geometry></visual>
    <collision><origin xyz="-0.02 0 0.45" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.2"/></geometry></collision>
  </link>
  <link name="HEAD_JOINT0_Link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="HEAD_JOINT1_Link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0.0 0 0.07" rpy="0 0 0"/><geometry><box size="0.16 0.15 0.14"/></geometry></visual>
    <collision><origin xyz="0.0 0 0.07" rpy="0 0 0"/><geometry><box size="0.16 0.15 0.14"/></geometry></collision>
  </link>
  <link name="LARM_JOINT0_Link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 0 0.0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></visual>
    <collision><origin xyz="0 0 0.0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision>
  </link>
  <link name="LARM_JOINT1_Link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 0.095 -0.125" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.22"/></geometry></visual>
    <collision><origin xyz="0 0.095 -0.125" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.22"/></geometry></collision>
  </link>
  <link name="LARM_JOINT2_Link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.04" length="0.09"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.04" length="0.09"/></geometry></collision>
  </link>
  <link name="LARM_JOINT3_Link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 0 -0.115" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.19"/></geometry></visual>
    <collision><origin xyz="0 0 -0.115" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.19"/></geometry></collision>
  </link>
  <link name="LARM_JOINT4_Link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="-0.02 0 -0.055" rpy="0 0 0"/><geometry><box size="0.09 0.07 0.09"/></geometry></visual>
    <collision><origin xyz="-0.02 0 -0.055" rpy="0 0 0"/><geometry><box size="0.09 0.07 0.09"/></geometry></collision>
  </link>
  <link name="LARM_JOINT5_Link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="-0.015 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.035" length="0.03"/></geometry></visual>
    <collision><origin xyz="-0.015 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.035" length="0.03"/></geometry></collision>
  </link>
  <link name="LHAND_Palm">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0.029 0 0" rpy="0 0 0"/><geometry><box size="0.07 0.11 0.05"/></geometry></visual>
    <collision><origin xyz="0.029 0 0" rpy="0 0 0"/><geometry><box size="0.07 0.11 0.05"/></geometry></collision>
  </link>
  <link name="LHAND_Finger1">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 0.005 0" rpy="0 0 0"/><geometry><box size="0.06 0.01 0.02"/></geometry></visual>
    <collision><origin xyz="0 0.005 0" rpy="0 0 0"/><geometry><box size="0.06 0.01 0.02"/></geometry></collision>
  </link>
  <link name="LHAND_Finger2">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 -0.005 0" rpy="0 0 0"/><geometry><box size="0.06 0.01 0.02"/></geometry></visual>
    <collision><origin xyz="0 -0.005 0" rpy="0 0 0"/><geometry><box size="0.06 0.01 0.02"/></geometry></collision>
  </link>
  <link name="RARM_JOINT0_Link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 0 0.0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></visual>
    <collision><origin xyz="0 0 0.0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.1"/></geometry></collision>
  </link>
  <link name="RARM_JOINT1_Link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 -0.095 -0.125" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.22"/></geometry></visual>
    <collision><origin xyz="0 -0.095 -0.125" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.22"/></geometry></collision>
  </link>
  <link name="RARM_JOINT2_Link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 0 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.04" length="0.09"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.04" length="0.09"/></geometry></collision>
  </link>
  <link name="RARM_JOINT3_Link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 0 -0.115" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.19"/></geometry></visual>
    <collision><origin xyz="0 0 -0.115" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.19"/></geometry></collision>
  </link>
  <link name="RARM_JOINT4_Link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="-0.02 0 -0.055" rpy="0 0 0"/><geometry><box size="0.09 0.07 0.09"/></geometry></visual>
    <collision><origin xyz="-0.02 0 -0.055" rpy="0 0 0"/><geometry><box size="0.09 0.07 0.09"/></geometry></collision>
  </link>
  <link name="RARM_JOINT5_Link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.0"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="-0.015 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.035" length="0.03"/></geometry></visual>
    <collision><origin xyz="-0.015 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.035" length="0.03"/></geometry></collision>
  </link>
  <link name="RHAND_Palm">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0.029 0 0" rpy="0 0 0"/><geometry><box size="0.07 0.11 0.05"/></geometry></visual>
    <collision><origin xyz="0.029 0 0" rpy="0 0 0"/><geometry><box size="0.07 0.11 0.05"/></geometry></collision>
  </link>
  <link name="RHAND_Finger1">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 0.005 0" rpy="0 0 0"/><geometry><box size="0.06 0.01 0.02"/></geometry></visual>
    <collision><origin xyz="0 0.005 0" rpy="0 0 0"/><geometry><box size="0.06 0.01 0.02"/></geometry></collision>
  </link>
  <link name="RHAND_Finger2">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0 -0.005 0" rpy="0 0 0"/><geometry><box size="0.06 0.01 0.02"/></geometry></visual>
    <collision><origin xyz="0 -0.005 0" rpy="0 0 0"/><geometry><box size="0.06 0.01 0.02"/></geometry></collision>
  </link>
  <joint name="CHEST_JOINT0" type="revolute">
    <parent link="WAIST"/>
    <child link="CHEST_JOINT0_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.84489" upper="2.84489" effort="100" velocity="0.5"/>
  </joint>
  <joint name="HEAD_JOINT0" type="revolute">
    <parent link="CHEST_JOINT0_Link"/>
    <child link="HEAD_JOINT0_Link"/>
    <origin xyz="0 0 0.5695" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.22173" upper="1.22173" effort="100" velocity="0.5"/>
  </joint>
  <joint name="HEAD_JOINT1" type="revolute">
    <parent link="HEAD_JOINT0_Link"/>
    <child link="HEAD_JOINT1_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.349066" upper="1.22173" effort="100" velocity="0.5"/>
  </joint>
  <joint name="LARM_JOINT0" type="revolute">
    <parent link="CHEST_JOINT0_Link"/>
    <child link="LARM_JOINT0_Link"/>
    <origin xyz="0 0.145 0.370296" rpy="-0.261799 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.53589" upper="1.53589" effort="100" velocity="0.5"/>
  </joint>
  <joint name="LARM_JOINT1" type="revolute">
    <parent link="LARM_JOINT0_Link"/>
    <child link="LARM_JOINT1_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.44346" upper="1.0472" effort="100" velocity="0.5"/>
  </joint>
  <joint name="LARM_JOINT2" type="revolute">
    <parent link="LARM_JOINT1_Link"/>
    <child link="LARM_JOINT2_Link"/>
    <origin xyz="0 0.095 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.75762" upper="0" effort="100" velocity="0.5"/>
  </joint>
  <joint name="LARM_JOINT3" type="revolute">
    <parent link="LARM_JOINT2_Link"/>
    <child link="LARM_JOINT3_Link"/>
    <origin xyz="-0.03 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8326" upper="2.87979" effort="100" velocity="0.5"/>
  </joint>
  <joint name="LARM_JOINT4" type="revolute">
    <parent link="LARM_JOINT3_Link"/>
    <child link="LARM_JOINT4_Link"/>
    <origin xyz="0 0 -0.235" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.74533" upper="1.74533" effort="100" velocity="0.5"/>
  </joint>
  <joint name="LARM_JOINT5" type="revolute">
    <parent link="LARM_JOINT4_Link"/>
    <child link="LARM_JOINT5_Link"/>
    <origin xyz="-0.047 0 -0.09" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.84489" upper="2.84489" effort="100" velocity="0.5"/>
  </joint>
  <joint name="RARM_JOINT0" type="revolute">
    <parent link="CHEST_JOINT0_Link"/>
    <child link="RARM_JOINT0_Link"/>
    <origin xyz="0 -0.145 0.370296" rpy="0.261799 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.53589" upper="1.53589" effort="100" velocity="0.5"/>
  </joint>
  <joint name="RARM_JOINT1" type="revolute">
    <parent link="RARM_JOINT0_Link"/>
    <child link="RARM_JOINT1_Link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.44346" upper="1.0472" effort="100" velocity="0.5"/>
  </joint>
  <joint name="RARM_JOINT2" type="revolute">
    <parent link="RARM_JOINT1_Link"/>
    <child link="RARM_JOINT2_Link"/>
    <origin xyz="0 -0.095 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.75762" upper="0" effort="100" velocity="0.5"/>
  </joint>
  <joint name="RARM_JOINT3" type="revolute">
    <parent link="RARM_JOINT2_Link"/>
    <child link="RARM_JOINT3_Link"/>
    <origin xyz="-0.03 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.87979" upper="1.8326" effort="100" velocity="0.5"/>
  </joint>
  <joint name="RARM_JOINT4" type="revolute">
    <parent link="RARM_JOINT3_Link"/>
    <child link="RARM_JOINT4_Link"/>
    <origin xyz="0 0 -0.235" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.74533" upper="1.74533" effort="100" velocity="0.5"/>
  </joint>
  <joint name="RARM_JOINT5" type="revolute">
    <parent link="RARM_JOINT4_Link"/>
    <child link="RARM_JOINT5_Link"/>
    <origin xyz="-0.047 0 -0.09" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.84489" upper="2.84489" effort="100" velocity="0.5"/>
  </joint>
  <joint name="LHAND_JOINT" type="fixed">
    <parent link="LARM_JOINT5_Link"/>
    <child link="LHAND_Palm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="LHAND_JOINT_FINGER1" type="prismatic">
    <parent link="LHAND_Palm"/>
    <child link="LHAND_Finger1"/>
    <origin xyz="0.094 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.0425" effort="20" velocity="0.1"/>
  </joint>
  <joint name="LHAND_JOINT_FINGER2" type="prismatic">
    <parent link="LHAND_Palm"/>
    <child link="LHAND_Finger2"/>
    <origin xyz="0.094 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.0425" effort="20" velocity="0.1"/>
  </joint>
  <joint name="RHAND_JOINT" type="fixed">
    <parent link="RARM_JOINT5_Link"/>
    <child link="RHAND_Palm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="RHAND_JOINT_FINGER1" type="prismatic">
    <parent link="RHAND_Palm"/>
    <child link="RHAND_Finger1"/>
    <origin xyz="0.094 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.0425" effort="20" velocity="0.1"/>
  </joint>
  <joint name="RHAND_JOINT_FINGER2" type="prismatic">
    <parent link="RHAND_Palm"/>
    <child link="RHAND_Finger2"/>
    <origin xyz="0.094 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.0425" effort="20" velocity="0.1"/>
  </joint>
</robot>
