python benchmarks/suite_lanes.py --lanes unit slow --env GLIBC_TUNABLES=glibc.cpu.hwcaps=-FMA,-AVX2
