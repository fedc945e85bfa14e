//! hpea-impact
