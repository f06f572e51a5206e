//! epicycle-drive (under construction).
