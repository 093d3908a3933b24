python benchmarks/soak.py
