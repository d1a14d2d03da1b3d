<?xml version="1.0"?>
<!-- Gymnasium's Ant (MuJoCo ant.xml, density 5) as URDF. Units: m, kg, rad; z up.
     Inertials are MuJoCo's compiled values (capsule = cylinder + two hemispheres), about each
     link's COM in link axes. Hinge gear = <limit effort>; <limit velocity> is required by URDF
     and unused (MuJoCo has no velocity limit). robots/ant.toml holds what URDF cannot say
     (armature, actuator order); robots/README.md describes both files. -->
<robot name="ant">
  <!-- Torso: sphere r 0.25; its own inertial is the sphere's (the welded aux links carry theirs). -->
  <link name="torso">
    <inertial>
      <mass value="0.3272492347"/>
      <inertia ixx="8.1812308687e-03" ixy="0" ixz="0" iyy="8.1812308687e-03" iyz="0" izz="8.1812308687e-03"/>
    </inertial>
    <collision>
      <geometry><sphere radius="0.25"/></geometry>
    </collision>
  </link>

  <!-- Leg 1: direction (1, 1, 0)/sqrt2. -->
  <link name="front_left_leg">
    <!-- aux_1_geom: capsule (0,0,0)->(0.2, 0.2, 0), welded to the torso -->
    <inertial>
      <origin xyz="0.1 0.1 0"/>
      <mass value="0.0391577537"/>
      <inertia ixx="3.4320399063e-04" ixy="-2.2476209257e-04" ixz="0" iyy="3.4320399063e-04" iyz="0" izz="5.6796608319e-04"/>
    </inertial>
    <collision>
      <origin xyz="0.1 0.1 0" rpy="0 1.5707963268 0.7853981634"/>
      <geometry><capsule radius="0.08" length="0.2828427125"/></geometry>
    </collision>
  </link>
  <joint name="torso_front_left_leg" type="fixed">
    <parent link="torso"/>
    <child link="front_left_leg"/>
  </joint>
  <link name="aux_1">
    <!-- thigh: capsule (0,0,0)->(0.2, 0.2, 0) from the hip -->
    <inertial>
      <origin xyz="0.1 0.1 0"/>
      <mass value="0.0391577537"/>
      <inertia ixx="3.4320399063e-04" ixy="-2.2476209257e-04" ixz="0" iyy="3.4320399063e-04" iyz="0" izz="5.6796608319e-04"/>
    </inertial>
    <collision>
      <origin xyz="0.1 0.1 0" rpy="0 1.5707963268 0.7853981634"/>
      <geometry><capsule radius="0.08" length="0.2828427125"/></geometry>
    </collision>
  </link>
  <joint name="hip_1" type="revolute">
    <origin xyz="0.2 0.2 0"/>
    <parent link="front_left_leg"/>
    <child link="aux_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5235987756" upper="0.5235987756" effort="150" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>
  <link name="shin_1">
    <!-- shin: capsule (0,0,0)->(0.4, 0.4, 0) from the ankle; the foot cap centre is its far end -->
    <inertial>
      <origin xyz="0.2 0.2 0"/>
      <mass value="0.0675922045"/>
      <inertia ixx="1.4421114003e-03" ixy="-1.2326792597e-03" ixz="0" iyy="1.4421114003e-03" iyz="0" izz="2.6747906600e-03"/>
    </inertial>
    <collision>
      <origin xyz="0.2 0.2 0" rpy="0 1.5707963268 0.7853981634"/>
      <geometry><capsule radius="0.08" length="0.5656854249"/></geometry>
    </collision>
  </link>
  <joint name="ankle_1" type="revolute">
    <origin xyz="0.2 0.2 0"/>
    <parent link="aux_1"/>
    <child link="shin_1"/>
    <axis xyz="-0.7071067812 0.7071067812 0"/>
    <limit lower="0.5235987756" upper="1.2217304764" effort="150" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>

  <!-- Leg 2: direction (-1, 1, 0)/sqrt2. -->
  <link name="front_right_leg">
    <!-- aux_2_geom: capsule (0,0,0)->(-0.2, 0.2, 0), welded to the torso -->
    <inertial>
      <origin xyz="-0.1 0.1 0"/>
      <mass value="0.0391577537"/>
      <inertia ixx="3.4320399063e-04" ixy="2.2476209257e-04" ixz="0" iyy="3.4320399063e-04" iyz="0" izz="5.6796608319e-04"/>
    </inertial>
    <collision>
      <origin xyz="-0.1 0.1 0" rpy="0 1.5707963268 2.3561944902"/>
      <geometry><capsule radius="0.08" length="0.2828427125"/></geometry>
    </collision>
  </link>
  <joint name="torso_front_right_leg" type="fixed">
    <parent link="torso"/>
    <child link="front_right_leg"/>
  </joint>
  <link name="aux_2">
    <!-- thigh: capsule (0,0,0)->(-0.2, 0.2, 0) from the hip -->
    <inertial>
      <origin xyz="-0.1 0.1 0"/>
      <mass value="0.0391577537"/>
      <inertia ixx="3.4320399063e-04" ixy="2.2476209257e-04" ixz="0" iyy="3.4320399063e-04" iyz="0" izz="5.6796608319e-04"/>
    </inertial>
    <collision>
      <origin xyz="-0.1 0.1 0" rpy="0 1.5707963268 2.3561944902"/>
      <geometry><capsule radius="0.08" length="0.2828427125"/></geometry>
    </collision>
  </link>
  <joint name="hip_2" type="revolute">
    <origin xyz="-0.2 0.2 0"/>
    <parent link="front_right_leg"/>
    <child link="aux_2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5235987756" upper="0.5235987756" effort="150" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>
  <link name="shin_2">
    <!-- shin: capsule (0,0,0)->(-0.4, 0.4, 0) from the ankle; the foot cap centre is its far end -->
    <inertial>
      <origin xyz="-0.2 0.2 0"/>
      <mass value="0.0675922045"/>
      <inertia ixx="1.4421114003e-03" ixy="1.2326792597e-03" ixz="0" iyy="1.4421114003e-03" iyz="0" izz="2.6747906600e-03"/>
    </inertial>
    <collision>
      <origin xyz="-0.2 0.2 0" rpy="0 1.5707963268 2.3561944902"/>
      <geometry><capsule radius="0.08" length="0.5656854249"/></geometry>
    </collision>
  </link>
  <joint name="ankle_2" type="revolute">
    <origin xyz="-0.2 0.2 0"/>
    <parent link="aux_2"/>
    <child link="shin_2"/>
    <axis xyz="0.7071067812 0.7071067812 0"/>
    <limit lower="-1.2217304764" upper="-0.5235987756" effort="150" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>

  <!-- Leg 3: direction (-1, -1, 0)/sqrt2. -->
  <link name="back_leg">
    <!-- aux_3_geom: capsule (0,0,0)->(-0.2, -0.2, 0), welded to the torso -->
    <inertial>
      <origin xyz="-0.1 -0.1 0"/>
      <mass value="0.0391577537"/>
      <inertia ixx="3.4320399063e-04" ixy="-2.2476209257e-04" ixz="0" iyy="3.4320399063e-04" iyz="0" izz="5.6796608319e-04"/>
    </inertial>
    <collision>
      <origin xyz="-0.1 -0.1 0" rpy="0 1.5707963268 -2.3561944902"/>
      <geometry><capsule radius="0.08" length="0.2828427125"/></geometry>
    </collision>
  </link>
  <joint name="torso_back_leg" type="fixed">
    <parent link="torso"/>
    <child link="back_leg"/>
  </joint>
  <link name="aux_3">
    <!-- thigh: capsule (0,0,0)->(-0.2, -0.2, 0) from the hip -->
    <inertial>
      <origin xyz="-0.1 -0.1 0"/>
      <mass value="0.0391577537"/>
      <inertia ixx="3.4320399063e-04" ixy="-2.2476209257e-04" ixz="0" iyy="3.4320399063e-04" iyz="0" izz="5.6796608319e-04"/>
    </inertial>
    <collision>
      <origin xyz="-0.1 -0.1 0" rpy="0 1.5707963268 -2.3561944902"/>
      <geometry><capsule radius="0.08" length="0.2828427125"/></geometry>
    </collision>
  </link>
  <joint name="hip_3" type="revolute">
    <origin xyz="-0.2 -0.2 0"/>
    <parent link="back_leg"/>
    <child link="aux_3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5235987756" upper="0.5235987756" effort="150" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>
  <link name="shin_3">
    <!-- shin: capsule (0,0,0)->(-0.4, -0.4, 0) from the ankle; the foot cap centre is its far end -->
    <inertial>
      <origin xyz="-0.2 -0.2 0"/>
      <mass value="0.0675922045"/>
      <inertia ixx="1.4421114003e-03" ixy="-1.2326792597e-03" ixz="0" iyy="1.4421114003e-03" iyz="0" izz="2.6747906600e-03"/>
    </inertial>
    <collision>
      <origin xyz="-0.2 -0.2 0" rpy="0 1.5707963268 -2.3561944902"/>
      <geometry><capsule radius="0.08" length="0.5656854249"/></geometry>
    </collision>
  </link>
  <joint name="ankle_3" type="revolute">
    <origin xyz="-0.2 -0.2 0"/>
    <parent link="aux_3"/>
    <child link="shin_3"/>
    <axis xyz="-0.7071067812 0.7071067812 0"/>
    <limit lower="-1.2217304764" upper="-0.5235987756" effort="150" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>

  <!-- Leg 4: direction (1, -1, 0)/sqrt2. -->
  <link name="right_back_leg">
    <!-- aux_4_geom: capsule (0,0,0)->(0.2, -0.2, 0), welded to the torso -->
    <inertial>
      <origin xyz="0.1 -0.1 0"/>
      <mass value="0.0391577537"/>
      <inertia ixx="3.4320399063e-04" ixy="2.2476209257e-04" ixz="0" iyy="3.4320399063e-04" iyz="0" izz="5.6796608319e-04"/>
    </inertial>
    <collision>
      <origin xyz="0.1 -0.1 0" rpy="0 1.5707963268 -0.7853981634"/>
      <geometry><capsule radius="0.08" length="0.2828427125"/></geometry>
    </collision>
  </link>
  <joint name="torso_right_back_leg" type="fixed">
    <parent link="torso"/>
    <child link="right_back_leg"/>
  </joint>
  <link name="aux_4">
    <!-- thigh: capsule (0,0,0)->(0.2, -0.2, 0) from the hip -->
    <inertial>
      <origin xyz="0.1 -0.1 0"/>
      <mass value="0.0391577537"/>
      <inertia ixx="3.4320399063e-04" ixy="2.2476209257e-04" ixz="0" iyy="3.4320399063e-04" iyz="0" izz="5.6796608319e-04"/>
    </inertial>
    <collision>
      <origin xyz="0.1 -0.1 0" rpy="0 1.5707963268 -0.7853981634"/>
      <geometry><capsule radius="0.08" length="0.2828427125"/></geometry>
    </collision>
  </link>
  <joint name="hip_4" type="revolute">
    <origin xyz="0.2 -0.2 0"/>
    <parent link="right_back_leg"/>
    <child link="aux_4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5235987756" upper="0.5235987756" effort="150" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>
  <link name="shin_4">
    <!-- shin: capsule (0,0,0)->(0.4, -0.4, 0) from the ankle; the foot cap centre is its far end -->
    <inertial>
      <origin xyz="0.2 -0.2 0"/>
      <mass value="0.0675922045"/>
      <inertia ixx="1.4421114003e-03" ixy="1.2326792597e-03" ixz="0" iyy="1.4421114003e-03" iyz="0" izz="2.6747906600e-03"/>
    </inertial>
    <collision>
      <origin xyz="0.2 -0.2 0" rpy="0 1.5707963268 -0.7853981634"/>
      <geometry><capsule radius="0.08" length="0.5656854249"/></geometry>
    </collision>
  </link>
  <joint name="ankle_4" type="revolute">
    <origin xyz="0.2 -0.2 0"/>
    <parent link="aux_4"/>
    <child link="shin_4"/>
    <axis xyz="0.7071067812 0.7071067812 0"/>
    <limit lower="0.5235987756" upper="1.2217304764" effort="150" velocity="1000"/>
    <dynamics damping="1"/>
  </joint>
</robot>
