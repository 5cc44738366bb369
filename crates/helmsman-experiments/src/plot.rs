//! SVG plotting helpers (in progress).
