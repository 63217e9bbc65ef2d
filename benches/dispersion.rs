// Placeholder created by the lead so the manifest parses; the dispersion engineer replaces it.
fn main() {}
