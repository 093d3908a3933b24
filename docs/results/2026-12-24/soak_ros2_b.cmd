source /opt/ros/jazzy/setup.bash && source install/setup.bash && python benchmarks/soak.py --runs 10 --launcher ros2 --keep /tmp/soak_ros2b   # at 2b8356b, p99 in the floor
