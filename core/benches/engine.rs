//! Engine speed in simulated seconds per wall second. Placeholder replaced below.
fn main() {}
