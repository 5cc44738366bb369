//! Standard maneuvers (in progress).
