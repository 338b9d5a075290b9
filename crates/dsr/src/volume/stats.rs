//! Volume statistics (placeholder).
