python benchmarks/suite_lanes.py --lanes unit
