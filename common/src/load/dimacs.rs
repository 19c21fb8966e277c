//! Placeholder: the loader lands in the loaders change.
use crate::{CategoryTable, LoadError, RoadNetwork};
use std::path::Path;

pub fn load(prefix: &Path, _categories: &CategoryTable) -> Result<RoadNetwork, LoadError> {
    Err(LoadError::file(prefix, "dimacs loader not built yet"))
}
