"""Run output: field snapshots (XDMF + HDF5), probe histories (CSV), checkpoints (NPZ)."""
