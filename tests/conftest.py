import os
import sys
from pathlib import Path

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
# One torch/BLAS thread per test process: `pytest -n 2` on 2 cores runs two already, and a CNN's per-step
# forward and backward pass on one observation is >10x slower when its threads compete with others
os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).parent))
