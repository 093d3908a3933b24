python benchmarks/soak.py --runs 10 --keep /tmp/soak3
