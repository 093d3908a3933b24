import sys
from pathlib import Path

# tests/node_processes.py is imported as a plain helper module by the graph tests.
sys.path.insert(0, str(Path(__file__).parent))
