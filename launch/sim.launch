<?xml version="1.0"?>
<!-- The built-in simulator alone, speaking one real driver's conventions: fly it by hand.
     roslaunch wind_turbine_inspection sim.launch scenario:=paper_sim interface:=bebop2
     then e.g.  rostopic pub -1 /bebop/takeoff std_msgs/Empty
                rostopic pub -r 20 /bebop/cmd_vel geometry_msgs/Twist '{linear: {x: 0.3}}' -->
<launch>
  <arg name="scenario" default="paper_sim" doc="config/scenarios/NAME.yaml, a file path, or random:SEED"/>
  <arg name="interface" default="bebop2" doc="bebop2, ardrone2 or tum_sim: the driver it impersonates"/>
  <arg name="speed" default="1.0" doc="simulated seconds per wall second; 0 = as fast as possible"/>
  <arg name="auto_takeoff" default="false"/>
  <arg name="duration" default="0" doc="simulated seconds to run, 0 = until shut down"/>
  <arg name="stats_file" default="" doc="JSON file for the run's speed figures (benchmarks)"/>
  <arg name="wait_for_subscribers" default="[]" doc="topics that need a subscriber before time starts"/>
  <arg name="rviz" default="false"/>

  <rosparam command="load" file="$(find wind_turbine_inspection)/config/drones/$(arg interface).yaml" ns="/drone"/>
  <include file="$(dirname)/include/simulator.launch.xml">
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="auto_takeoff" value="$(arg auto_takeoff)"/>
    <arg name="duration" value="$(arg duration)"/>
    <arg name="stats_file" value="$(arg stats_file)"/>
    <arg name="wait_for_subscribers" value="$(arg wait_for_subscribers)"/>
  </include>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find wind_turbine_inspection)/rviz/inspection.rviz"/>
</launch>
