//! epicycle-plot (under construction).
