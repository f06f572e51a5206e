//! epicycle-planetary (under construction).
