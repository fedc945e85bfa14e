//! hpea-plot
