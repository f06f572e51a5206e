//! epicycle-system (under construction).
