//! Volume file loaders and writers (placeholder; filled in by the io work).
