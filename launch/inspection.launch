<?xml version="1.0"?>
<!-- The main entry: the inspection stack for one drone.
     roslaunch wind_turbine_inspection inspection.launch drone:=sim|bebop2|ardrone2|tum_sim
       rviz:=true        watch it in rviz (rviz/inspection.rviz)
       record:=true      rosbag of all mission topics into output_dir
       output_dir:=DIR   where photos, logs, bags and the report go
       config:=FILE      YAML of parameter overrides, loaded after the defaults
     With a real drone, start its driver first (see README.md). Nodes join this file as they are
     built (docs/architecture.md lists what exists). -->
<launch>
  <arg name="drone" default="sim" doc="sim (built-in simulator), bebop2, ardrone2 or tum_sim"/>
  <arg name="sim_interface" default="bebop2"
       doc="drone:=sim only: which driver's conventions the simulator speaks (bebop2, ardrone2, tum_sim)"/>
  <arg name="rviz" default="false" doc="start rviz with rviz/inspection.rviz"/>
  <arg name="record" default="false" doc="record the mission topics (config/record.yaml) into output_dir"/>
  <arg name="output_dir" default="$(env HOME)/.ros/wind_turbine_inspection" doc="folder for the run's outputs"/>
  <arg name="config" default="" doc="optional YAML file of parameter overrides, loaded last"/>
  <arg name="scenario" default="paper_sim" doc="drone:=sim only: config/scenarios/NAME.yaml, a path, or random:SEED"/>
  <arg name="speed" default="1.0" doc="drone:=sim only: simulated seconds per wall second (0 = as fast as possible)"/>

  <arg name="localisation" default="$(eval 'truth' if drone == 'sim' else 'none')"
       doc="truth (simulator only: ground truth stands in for SLAM) or none (until the SLAM node lands)"/>
  <arg name="distance_to_hub" default="10.0" doc="D, the takeoff-to-hub distance estimate (m)"/>
  <arg name="auto_start" default="false" doc="start the mission at once (else: rosservice call /inspection/start)"/>
  <arg name="mission_config" default="" doc="the mission executive's YAML (default config/mission.yaml)"/>
  <arg name="sync_topics" default="[]"
       doc="drone:=sim only: stamped topics the simulator waits for after each camera frame (lockstep)"/>
  <arg name="detection_config" default="$(eval 'sim' if drone in ('sim', 'tum_sim') else 'outdoor')"
       doc="config/detection/NAME.yaml or a path"/>

  <!-- The adapter the flight code uses: the real drone's, or the one the simulator impersonates. -->
  <arg name="interface" value="$(eval sim_interface if drone == 'sim' else drone)"/>
  <arg name="drone_config" value="$(find wind_turbine_inspection)/config/drones/$(arg interface).yaml"/>

  <param name="/inspection/drone" value="$(arg drone)"/>
  <param name="/inspection/output_dir" value="$(arg output_dir)"/>
  <rosparam command="load" file="$(arg drone_config)" ns="/drone"/>

  <!-- drone:=sim: the built-in simulator stands in for the driver. -->
  <include if="$(eval drone == 'sim')" file="$(dirname)/include/simulator.launch.xml">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="sync_topics" value="$(arg sync_topics)"/>
  </include>

  <!-- Perception: hub and blades from the camera (HSV + Hough on simulator images, Lab + LSD outdoors). -->
  <node pkg="wind_turbine_inspection" type="detector_node" name="detector" output="log">
    <param name="config" value="$(arg detection_config)"/>
  </node>

  <!-- Planning: back-projection at D, the paper's pattern, safety checks; latched plan. -->
  <node pkg="wind_turbine_inspection" type="planner_node" name="planner" output="log">
    <param name="distance_to_hub" value="$(arg distance_to_hub)"/>
  </node>

  <!-- The mission: the executive flying the plan through the drone adapter; photos into output_dir. -->
  <node pkg="wind_turbine_inspection" type="mission_node" name="mission" output="log">
    <param name="auto_start" value="$(arg auto_start)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="mission_config" value="$(arg mission_config)"/>
  </node>

  <!-- Localisation. SLAM (issue 5) is not a node yet; in the simulator its ground truth can stand in. -->
  <node if="$(eval localisation == 'truth')" pkg="wind_turbine_inspection" type="truth_localiser"
        name="truth_localiser" output="log"/>

  <group if="$(arg record)">
    <rosparam command="load" file="$(find wind_turbine_inspection)/config/record.yaml"/>
    <node pkg="wind_turbine_inspection" type="mission_recorder" name="mission_recorder" output="log"
          required="false">
      <param name="output_dir" value="$(arg output_dir)"/>
    </node>
  </group>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find wind_turbine_inspection)/rviz/inspection.rviz"/>

  <!-- Overrides last, so they win over every default above. -->
  <rosparam if="$(eval config != '')" command="load" file="$(arg config)"/>
</launch>
