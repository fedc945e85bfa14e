//! hpea-validation
