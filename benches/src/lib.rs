//! The benchmarks of swarf are the targets in `benches/benches/` (`cargo xtask bench`); this
//! library is empty.
