//! Criterion benchmarks live in this package; see README.md.
