python benchmarks/foxglove_client.py
