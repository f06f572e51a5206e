//! epicycle-analysis (under construction).
