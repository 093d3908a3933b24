source /opt/ros/jazzy/setup.bash && source install/setup.bash && python benchmarks/soak.py --runs 10 --launcher ros2 --keep /tmp/soak_ros2   # at 7d7a1d5
