//! The TOML configuration: every field optional, the study's Table 1 as the default.
