"""Compare saved runs (.npy from --npy, or reference .csv): max |difference| of each tip column vs the
last file, in % of that column's peak.
Usage: python validation/exudyn_models/compare_runs.py a.npy b.csv ... ref.npy"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from reference_io import compare  # noqa: E402

compare(sys.argv[1:])
