# Recorded bags the rostests replay in place of Gazebo. tools/make-fixtures renders them with
# record_dataset into .build/fixtures/ (never committed) and re-renders one only when its
# recipe, the simulator's code or its scenario changed.
fixtures:
  - name: sim_hover_tum
    scenario: paper_sim
    trajectory: hover
    interface: tum_sim       # 640x360, ideal camera
    duration: 5.0
    camera_rate: 15.0
    depth_rate: 5.0
  - name: sim_inspection_bebop2
    scenario: paper_sim
    trajectory: inspection
    interface: bebop2        # 856x480, Bebop 2 calibration, odometry
    duration: 12.0
    camera_rate: 10.0
    depth_rate: 2.0
