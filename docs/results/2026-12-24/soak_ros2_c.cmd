source /opt/ros/jazzy/setup.bash && source install/setup.bash && python benchmarks/soak.py --runs 4 --launcher ros2 --keep /tmp/soak_ros2c   # at 71893b1, kernels from the install cache
