source /opt/ros/jazzy/setup.bash && source install/setup.bash && python benchmarks/soak.py --launcher ros2 --runs 10 --duration 60 --keep /tmp/soak_d/keep   # at 7156508: loop priorities by stage
