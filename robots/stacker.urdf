<?xml version="1.0"?>
<!-- dm_control's stacker arm (suite/stacker.xml, class `arm`, density 500) as URDF.
     Units: m, kg, rad; z up; the arm moves in the x-z plane. Every hinge turns about
     (0, -1, 0) of its frame, so a positive angle tilts the hand toward -x; positive thumb and
     finger angles close the gripper. Inertials are MuJoCo's compiled values (capsule =
     cylinder + two hemispheres) about each link's COM in link axes
     (research/robot-specs.md B.3). Gear = <limit effort>; <limit velocity> is required by URDF
     and unused. robots/stacker.toml holds what URDF cannot say (actuator order, the
     finger = thumb coupling, the fingertip springs); robots/README.md describes both. -->
<robot name="stacker">
  <!-- The world: the arm is mounted on it (insert with a fixed base). -->
  <link name="base"/>

  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0 0.09"/>
      <mass value="0.129852"/>
      <inertia ixx="4.776896e-04" ixy="0" ixz="0" iyy="4.776896e-04" iyz="0" izz="2.530029e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.09"/>
      <geometry><capsule radius="0.02" length="0.18"/></geometry>
    </collision>
  </link>
  <joint name="arm_root" type="continuous">
    <origin xyz="0 0 0.4"/>
    <parent link="base"/>
    <child link="upper_arm"/>
    <axis xyz="0 -1 0"/>
    <limit effort="12" velocity="1000"/>
    <dynamics damping="2"/>
  </joint>

  <link name="middle_arm">
    <inertial>
      <origin xyz="0 0 0.075"/>
      <mass value="0.078384"/>
      <inertia ixx="2.015051e-04" ixy="0" ixz="0" iyy="2.015051e-04" iyz="0" izz="1.102908e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.075"/>
      <geometry><capsule radius="0.017" length="0.15"/></geometry>
    </collision>
  </link>
  <joint name="arm_shoulder" type="revolute">
    <origin xyz="0 0 0.18"/>
    <parent link="upper_arm"/>
    <child link="middle_arm"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.7925268032" upper="2.7925268032" effort="8" velocity="1000"/>
    <dynamics damping="1.5"/>
  </joint>

  <link name="lower_arm">
    <inertial>
      <origin xyz="0 0 0.06"/>
      <mass value="0.042692"/>
      <inertia ixx="7.090493e-05" ixy="0" ixz="0" iyy="7.090493e-05" iyz="0" izz="4.071189e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.06"/>
      <geometry><capsule radius="0.014" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="arm_elbow" type="revolute">
    <origin xyz="0 0 0.15"/>
    <parent link="middle_arm"/>
    <child link="lower_arm"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.7925268032" upper="2.7925268032" effort="4" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>

  <!-- Hand: capsule `hand` (0,0,0)->(0,0,0.03) r 0.011 and the palms (0,0,0.03)->(+-0.03,0,0.045)
       r 0.008; one inertial for the three (0.008490 + 2 x 0.004444 kg). -->
  <link name="hand">
    <inertial>
      <origin xyz="0 0 0.026508"/>
      <mass value="0.017378"/>
      <inertia ixx="4.444874e-06" ixy="0" ixz="0" iyy="7.519439e-06" iyz="0" izz="3.825163e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.015"/>
      <geometry><capsule radius="0.011" length="0.03"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.015 0 0.0375" rpy="0 1.1071487178 0"/>
      <geometry><capsule radius="0.008" length="0.0335410197"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.015 0 0.0375" rpy="0 -1.1071487178 0"/>
      <geometry><capsule radius="0.008" length="0.0335410197"/></geometry>
    </collision>
  </link>
  <joint name="arm_wrist" type="revolute">
    <origin xyz="0 0 0.12"/>
    <parent link="lower_arm"/>
    <child link="hand"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.4434609528" upper="2.4434609528" effort="2" velocity="1000"/>
    <dynamics damping="0.5"/>
  </joint>

  <!-- The `pinch site` body of stacker.xml (explicit mass 1e-6), welded to the hand. -->
  <link name="pinch">
    <inertial>
      <mass value="1e-6"/>
      <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/>
    </inertial>
  </link>
  <joint name="hand_pinch" type="fixed">
    <origin xyz="0 0 0.09"/>
    <parent link="hand"/>
    <child link="pinch"/>
  </joint>

  <!-- Thumb on the +x palm end; its local x runs along the hand's +z, its local z along the
       hand's -x. Capsules (0,0,0)->(0.02,0,-0.01) and (0.02,0,-0.01)->(0.04,0,-0.01), r 0.007. -->
  <link name="thumb">
    <inertial>
      <origin xyz="0.019613 0 -0.007403"/>
      <mass value="0.004697"/>
      <inertia ixx="1.738737e-07" ixy="0" ixz="1.902915e-07" iyy="9.309739e-07" iyz="0" izz="8.651418e-07"/>
    </inertial>
    <collision>
      <origin xyz="0.01 0 -0.005" rpy="0 2.0344439358 0"/>
      <geometry><capsule radius="0.007" length="0.0223606798"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.03 0 -0.01" rpy="0 1.5707963268 0"/>
      <geometry><capsule radius="0.007" length="0.02"/></geometry>
    </collision>
  </link>
  <joint name="thumb" type="revolute">
    <origin xyz="0.03 0 0.045" rpy="0 -1.5707963268 0"/>
    <parent link="hand"/>
    <child link="thumb"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.1745329252" upper="1.0471975512" effort="2" velocity="1000"/>
    <dynamics damping="0.5"/>
  </joint>

  <!-- Thumb tip: two spheres r 0.008 at (-+0.003, 0, 0); passive, on a weak spring. -->
  <link name="thumbtip">
    <inertial>
      <mass value="0.002145"/>
      <inertia ixx="5.490331e-08" ixy="0" ixz="0" iyy="7.420526e-08" iyz="0" izz="7.420526e-08"/>
    </inertial>
    <collision>
      <origin xyz="-0.003 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.003 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
  </link>
  <joint name="thumbtip" type="revolute">
    <origin xyz="0.05 0 -0.01"/>
    <parent link="thumb"/>
    <child link="thumbtip"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6981317008" upper="0.3490658504" effort="0" velocity="1000"/>
    <dynamics damping="0.01"/>
  </joint>

  <!-- Finger: the thumb's mirror image on the -x palm end (same link geometry). -->
  <link name="finger">
    <inertial>
      <origin xyz="0.019613 0 -0.007403"/>
      <mass value="0.004697"/>
      <inertia ixx="1.738737e-07" ixy="0" ixz="1.902915e-07" iyy="9.309739e-07" iyz="0" izz="8.651418e-07"/>
    </inertial>
    <collision>
      <origin xyz="0.01 0 -0.005" rpy="0 2.0344439358 0"/>
      <geometry><capsule radius="0.007" length="0.0223606798"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.03 0 -0.01" rpy="0 1.5707963268 0"/>
      <geometry><capsule radius="0.007" length="0.02"/></geometry>
    </collision>
  </link>
  <joint name="finger" type="revolute">
    <origin xyz="-0.03 0 0.045" rpy="3.1415926536 -1.5707963268 0"/>
    <parent link="hand"/>
    <child link="finger"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.1745329252" upper="1.0471975512" effort="0" velocity="1000"/>
    <dynamics damping="0.5"/>
  </joint>

  <link name="fingertip">
    <inertial>
      <mass value="0.002145"/>
      <inertia ixx="5.490331e-08" ixy="0" ixz="0" iyy="7.420526e-08" iyz="0" izz="7.420526e-08"/>
    </inertial>
    <collision>
      <origin xyz="-0.003 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.003 0 0"/>
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
  </link>
  <joint name="fingertip" type="revolute">
    <origin xyz="0.05 0 -0.01"/>
    <parent link="finger"/>
    <child link="fingertip"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6981317008" upper="0.3490658504" effort="0" velocity="1000"/>
    <dynamics damping="0.01"/>
  </joint>
</robot>
