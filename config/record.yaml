# Topics that `record:=true` writes into <output_dir>/mission_<stamp>.bag (regular expressions,
# matched against the full topic name). Everything a replay or a post-mortem needs: TF, the
# drone's driver topics, and our own nodes' outputs.
mission_recorder:
  topics:
    - /tf
    - /tf_static
    - /clock
    - /rosout
    - /bebop/.*
    - /ardrone/.*
    - /cmd_vel
    - /ground_truth/.*
    - /sim/.*
    - /detection/.*
    - /depth/.*
    - /slam/.*
    - /planner/.*
    - /inspection/.*
  # Left out: compressed/theora republications of the image streams (image_transport plugins).
  exclude: .*/(compressed|compressedDepth|theora)(/.*)?$
  # Bag prefix inside output_dir; rosbag appends _<date-time>.bag.
  prefix: mission
