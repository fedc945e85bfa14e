//! hpea-iso15066
