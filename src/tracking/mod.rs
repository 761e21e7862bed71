//! tracking (in progress).
