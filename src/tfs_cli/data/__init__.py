"""Episodes on disk: the HDF5 schema, manifests, validation. Must not import mujoco."""
