//! epicycle-io (under construction).
