"""The built-in simulator, ROS-free: scenarios, the world, the quadrotor, the camera renderer,
scripted trajectories. `nodes/sim_node` and `nodes/record_dataset` are its thin ROS wrappers."""
