//! Placeholder-free: filled in below once the solver exists.
fn main() {}
