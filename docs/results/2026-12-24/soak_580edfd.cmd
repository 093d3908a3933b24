git checkout 580edfd && python benchmarks/soak.py
