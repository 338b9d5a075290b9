//! Triangle meshes and their loaders (placeholder; filled in by the voxelisation work).
