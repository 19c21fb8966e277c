//! Placeholder: the profile CSV loader lands in the loaders change.
