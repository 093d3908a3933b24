"""
rip_sim: the Furuta pendulum plant model (pure core) and the simulated plant node.

Only `rip_sim.plant_node` imports rclpy; everything else is numbers in, numbers out.
"""
