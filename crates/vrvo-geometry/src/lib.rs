//! Geometry for V-RVO (work in progress).
