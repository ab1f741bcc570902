cmake_minimum_required(VERSION 3.10)
project(wind_turbine_inspection)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED COMPONENTS
  cv_bridge
  geometry_msgs
  message_generation
  nav_msgs
  rosbag
  roscpp
  sensor_msgs
  std_msgs
  std_srvs
  tf2_msgs
  tf2_ros
  visualization_msgs
)
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc features2d calib3d)
find_package(Ceres REQUIRED)
find_package(Threads REQUIRED)
# pybind11 builds on FindPython3 once catkin has found it; without this call in our own scope its
# python3_add_library is undefined here
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 REQUIRED)

catkin_python_setup()

add_message_files(FILES
  InspectionPlan.msg
  LineSegment.msg
  MissionState.msg
  TurbineDetection.msg
  Waypoint.msg
)
add_service_files(FILES
  DetectTurbine.srv
  PlanInspection.srv
  RefineRotorPlane.srv
)
generate_messages(DEPENDENCIES geometry_msgs sensor_msgs std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${PROJECT_NAME}_slam
  CATKIN_DEPENDS geometry_msgs message_runtime nav_msgs roscpp sensor_msgs std_msgs std_srvs visualization_msgs
  DEPENDS EIGEN3 OpenCV
)

# catkin's devel/env.sh sources setup.sh with the command's own arguments, and setup.sh hands them on
# to _setup_util.py, which takes -h / --help for itself: `env.sh rosrun PKG TOOL --help` sourced
# catkin's usage text as shell and ran nothing. Sourced from a function, setup.sh sees no arguments.
# catkin writes env.sh at every configure (catkin_make run_tests configures too), before this file.
set(_wti_env_sh "${CATKIN_DEVEL_PREFIX}/env.sh")
if(EXISTS "${_wti_env_sh}")
  file(READ "${_wti_env_sh}" _wti_env_text)
  string(REPLACE ". \"$_CATKIN_SETUP_DIR/setup.sh\"\n"
                 "_wti_setup() { . \"$_CATKIN_SETUP_DIR/setup.sh\"; }\n_wti_setup\n" _wti_env_text "${_wti_env_text}")
  file(WRITE "${_wti_env_sh}" "${_wti_env_text}")
endif()

include_directories(include ${catkin_INCLUDE_DIRS})
include_directories(SYSTEM ${EIGEN3_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})

# --- C++ SLAM core: no ROS includes (include/wind_turbine_inspection/slam, src/slam) -----------------
add_library(${PROJECT_NAME}_slam
  src/slam/camera_rig.cpp
  src/slam/features.cpp
  src/slam/frame.cpp
  src/slam/key_frame.cpp
  src/slam/local_bundle_adjuster.cpp
  src/slam/local_mapper.cpp
  src/slam/map.cpp
  src/slam/map_point.cpp
  src/slam/matcher.cpp
  src/slam/odometry_buffer.cpp
  src/slam/orb_extractor.cpp
  src/slam/pinhole_camera.cpp
  src/slam/pose_optimizer.cpp
  src/slam/pose_parameterization.cpp
  src/slam/relocaliser.cpp
  src/slam/slam_config.cpp
  src/slam/system.cpp
  src/slam/tracker.cpp
  src/slam/trajectory.cpp
  src/slam/triangulation.cpp
)
target_link_libraries(${PROJECT_NAME}_slam ${OpenCV_LIBS} Ceres::ceres Threads::Threads)
target_compile_options(${PROJECT_NAME}_slam PRIVATE -Wall -Wextra)

# --- Detection: the arm measurement, edge segments (and the probabilistic Hough), line geometry and segmentation filters (ROS-free C++), and their Python modules ---
# grouping.py imports wind_turbine_inspection._arm_measurement: it is built into the devel
# space's package folder, beside the generated msg and srv modules.
add_library(${PROJECT_NAME}_detection STATIC src/detection/area_shrink.cpp src/detection/arm_classification.cpp
  src/detection/arm_grouping.cpp src/detection/arm_measurement.cpp src/detection/edge_segments.cpp
  src/detection/heap_policy.cpp src/detection/hub_search.cpp src/detection/lab_conversion.cpp
  src/detection/line_geometry.cpp src/detection/mask_morphology.cpp src/detection/noise_estimate.cpp
  src/detection/polar_sampling.cpp src/detection/probabilistic_hough.cpp src/detection/rotor_completion.cpp
  src/detection/rotor_shape.cpp src/detection/segmentation_filters.cpp src/detection/segmentation_statistics.cpp
  src/detection/standard_hough.cpp)
set_target_properties(${PROJECT_NAME}_detection PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(${PROJECT_NAME}_detection ${OpenCV_LIBS})
target_compile_options(${PROJECT_NAME}_detection PRIVATE -Wall -Wextra)

# The Python modules wind_turbine_inspection._<name> (grouping.py: arm_grouping, arm_measurement, line_geometry;
# rotor_shape.py: arm_grouping;
# hub.py: line_geometry; lines.py: edge_segments; segmentation.py: segmentation_filters), each from
# src/detection/<name>_python.cpp; a plain add_library (not pybind11_add_module) so that catkin_lint
# sees the targets
foreach(stem arm_grouping arm_measurement edge_segments line_geometry segmentation_filters)
  add_library(_${stem} MODULE src/detection/${stem}_python.cpp)
  target_link_libraries(_${stem} PRIVATE pybind11::module ${PROJECT_NAME}_detection)
  target_compile_options(_${stem} PRIVATE -Wall -Wextra)
  pybind11_extension(_${stem})  # the module's file name: no lib prefix, Python's own suffix
  set_target_properties(_${stem} PROPERTIES CXX_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})
  install(TARGETS _${stem} LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})
endforeach()

# the offline runner: bags through the core (rosbag, cv_bridge; not part of the core)
add_executable(slam_offline src/slam_offline.cpp)
target_link_libraries(slam_offline ${PROJECT_NAME}_slam ${catkin_LIBRARIES} ${OpenCV_LIBS})
target_compile_options(slam_offline PRIVATE -Wall -Wextra)

# the SLAM node: roscpp around the core (image + depth by exact stamp, TF, pose, path, map points)
add_executable(slam_node src/slam_node.cpp)
target_link_libraries(slam_node ${PROJECT_NAME}_slam ${catkin_LIBRARIES} ${OpenCV_LIBS})
target_compile_options(slam_node PRIVATE -Wall -Wextra)

# --- Python nodes and tools (relays with the configured interpreter in devel and install) -----------
catkin_install_python(PROGRAMS
  nodes/detect_images
  nodes/detector_node
  nodes/evaluate_slam
  nodes/mission_node
  nodes/mission_recorder
  nodes/plan_inspection
  nodes/planner_node
  nodes/record_dataset
  nodes/run_demo
  nodes/run_mission
  nodes/sim_node
  nodes/synthetic_depth_node
  nodes/truth_localiser
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)

install(TARGETS ${PROJECT_NAME}_slam
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
)
install(TARGETS slam_node slam_offline
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
install(DIRECTORY include/${PROJECT_NAME}/
  DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION}
)
install(DIRECTORY config launch rviz
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}
)

# --- Tests: gtest for the C++ core, rostest with a real master (pytest runs from tools/run-tests) ---
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_pinhole_camera test/gtest/test_pinhole_camera.cpp)
  target_link_libraries(test_pinhole_camera ${PROJECT_NAME}_slam)
  target_compile_options(test_pinhole_camera PRIVATE -Wall -Wextra)
  foreach(slam_test test_slam_features test_slam_mapping test_slam_optimization test_slam_tracking)
    catkin_add_gtest(${slam_test} test/gtest/${slam_test}.cpp)
    target_link_libraries(${slam_test} ${PROJECT_NAME}_slam)
    target_compile_options(${slam_test} PRIVATE -Wall -Wextra)
    target_compile_definitions(${slam_test} PRIVATE WTI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()

  find_package(rostest REQUIRED)
  catkin_install_python(PROGRAMS
    test/rostest/test_drone_link.py
    test/rostest/test_inspection_launch.py
    test/rostest/test_mission_closed_loop.py
    test/rostest/test_mission_flight.py
    test/rostest/test_rviz_display.py
    test/rostest/test_bag_replay.py
    test/rostest/test_detector_bad_input.py
    test/rostest/test_detector_replay.py
    test/rostest/test_planner_bad_input.py
    test/rostest/test_planner_replay.py
    test/rostest/test_sim_teleop.py
    test/rostest/test_slam_bad_input.py
    test/rostest/test_slam_levelled.py
    test/rostest/test_slam_replay.py
    test/rostest/test_synthetic_depth_bad_input.py
    DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
  )
  add_rostest(test/rostest/drone_link.test)
  add_rostest(test/rostest/inspection_launch.test)
  add_rostest(test/rostest/mission_closed_loop.test)
  add_rostest(test/rostest/mission_flight.test ARGS interface:=bebop2)
  add_rostest(test/rostest/mission_flight.test ARGS interface:=tum_sim lose_tracking:=true)
  add_rostest(test/rostest/rviz_display.test)
  add_rostest(test/rostest/bag_replay.test)
  add_rostest(test/rostest/detector_bad_input.test)
  add_rostest(test/rostest/detector_replay.test)
  add_rostest(test/rostest/planner_bad_input.test)
  add_rostest(test/rostest/planner_replay.test)
  add_rostest(test/rostest/sim_teleop.test ARGS interface:=bebop2)
  add_rostest(test/rostest/sim_teleop.test ARGS interface:=ardrone2)
  add_rostest(test/rostest/sim_teleop.test ARGS interface:=tum_sim)
  add_rostest(test/rostest/slam_bad_input.test)
  add_rostest(test/rostest/slam_levelled.test)
  add_rostest(test/rostest/slam_levelled.test ARGS stabilised:=true)
  add_rostest(test/rostest/slam_replay.test)
  add_rostest(test/rostest/synthetic_depth_bad_input.test)
endif()
