//! Voxelisation of meshes and implicit models (placeholder; filled in by the voxelisation work).
