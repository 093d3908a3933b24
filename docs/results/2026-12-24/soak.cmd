python benchmarks/soak.py   # 10 runs x 60 s, 2 hogs, 2 CPUs; runs 1-4 on the code before the launch precompiles an empty kernel cache (no change to a run with a filled cache)
