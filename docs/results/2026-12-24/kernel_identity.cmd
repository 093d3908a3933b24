python benchmarks/kernel_identity.py --other-cpu --ident-bag
