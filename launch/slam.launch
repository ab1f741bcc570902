<?xml version="1.0"?>
<!-- The localisation: synthetic depth + the RGB-D SLAM node for one drone (docs/slam.md).
     roslaunch wind_turbine_inspection slam.launch drone:=bebop2 depth_mode:=scene distance:=10
       depth:=true      the simulator's true depth (/sim/depth) instead of synthetic depth
     Publishes TF map -> odom (drivers with odometry TF) or map -> base_link, /slam/pose, /slam/path,
     /slam/map_points, /slam/state, /slam/debug_image; services /slam/reset, /slam/save_trajectory.
     inspection.launch includes it with load_drone:=false (it loads /drone itself). -->
<launch>
  <arg name="drone" default="bebop2" doc="config/drones/NAME.yaml: bebop2, ardrone2 or tum_sim"/>
  <arg name="load_drone" default="true" doc="load the drone's file into /drone (false when the includer did)"/>
  <arg name="depth_mode" default="scene" doc="synthetic depth: constant, init_only or scene"/>
  <arg name="distance" default="10.0" doc="D, the takeoff-to-hub distance (m)"/>
  <arg name="depth" default="false" doc="true: use the simulator's true depth instead of synthetic depth"/>
  <arg name="depth_topic" default="$(eval '/sim/depth' if depth else '/depth/image')"/>
  <arg name="image_topic" default="" doc="default: the drone's camera"/>
  <arg name="altitude_source" default="auto"
       doc="scene mode's camera height: auto, odometry, navdata or none (the takeoff height)"/>
  <arg name="node_config" default="$(find wind_turbine_inspection)/config/slam_node.yaml"/>
  <arg name="core_config" default="$(find wind_turbine_inspection)/config/slam.yaml"/>
  <arg name="output" default="log" doc="log or screen"/>

  <rosparam if="$(arg load_drone)" command="load" ns="/drone"
            file="$(find wind_turbine_inspection)/config/drones/$(arg drone).yaml"/>

  <node unless="$(arg depth)" pkg="wind_turbine_inspection" type="synthetic_depth_node" name="synthetic_depth"
        output="$(arg output)">
    <rosparam command="load" file="$(arg node_config)"/>
    <param name="synthetic_depth/mode" type="str" value="$(arg depth_mode)"/>
    <param name="synthetic_depth/distance" value="$(arg distance)"/>
    <param name="synthetic_depth_node/image_topic" value="$(arg image_topic)"/>
    <param name="synthetic_depth_node/depth_topic" value="$(arg depth_topic)"/>
    <param name="synthetic_depth_node/altitude_source" value="$(arg altitude_source)"/>
  </node>

  <!-- respawned if it dies; its new map voids the mission's plan, so the mission lands (docs/reliability.md) -->
  <node pkg="wind_turbine_inspection" type="slam_node" name="slam" output="$(arg output)" respawn="true"
        respawn_delay="1">
    <rosparam command="load" file="$(arg node_config)"/>
    <rosparam command="load" file="$(arg core_config)" ns="core"/>
    <param name="synthetic_depth/mode" type="str" value="$(arg depth_mode)"/>
    <param name="slam_node/depth_mode" type="str" value="$(eval 'true' if depth else depth_mode)"/>
    <param name="slam_node/image_topic" value="$(arg image_topic)"/>
    <param name="slam_node/depth_topic" value="$(arg depth_topic)"/>
  </node>
</launch>
