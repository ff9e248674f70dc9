import sys
from pathlib import Path

# The add-on package is plugins/blender/lightgraph_blender.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
