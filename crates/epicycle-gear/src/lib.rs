//! epicycle-gear (under construction).
