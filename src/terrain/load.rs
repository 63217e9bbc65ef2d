//! Reading the models an operator names (`--terrain`): files, or directories of them, within a
//! budget of memory and of files.

use std::collections::HashSet;
use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};

use super::surface::Terrain;
use super::{geotiff, hgt};

/// Most model files one instance loads.
pub const MAX_FILES: usize = 1_000;

/// Why the models did not load, in words that name the file and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoadError(String);

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for LoadError {}

/// Whether a directory's entry is a model file: `.tif`, `.tiff` or `.hgt`, in any case.
fn is_model_file(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| ["tif", "tiff", "hgt"].iter().any(|known| e.eq_ignore_ascii_case(known)))
}

/// The files `paths` name, in order of precedence, lowest first: a path named later wins, and
/// in a directory (its `.tif`, `.tiff` and `.hgt` files, not its subdirectories) a later file
/// name. A file named twice counts where it is named last.
fn files(paths: &[PathBuf]) -> Result<Vec<PathBuf>, LoadError> {
    let mut files = Vec::new();
    for path in paths {
        let cannot = |error: std::io::Error| LoadError(format!("terrain {}: cannot read: {error}", path.display()));
        if fs::metadata(path).map_err(cannot)?.is_dir() {
            let mut entries = Vec::new();
            for entry in fs::read_dir(path).map_err(cannot)? {
                let entry = entry.map_err(cannot)?.path();
                if is_model_file(&entry) && entry.is_file() {
                    entries.push(entry);
                }
                if entries.len() > MAX_FILES {
                    break;
                }
            }
            entries.sort_by(|a, b| a.file_name().cmp(&b.file_name()));
            files.extend(entries);
        } else {
            files.push(path.clone());
        }
        if files.len() > MAX_FILES {
            return Err(LoadError(format!("terrain: more than {MAX_FILES} model files (at {})", path.display())));
        }
    }
    let mut seen = HashSet::new();
    let mut unique: Vec<PathBuf> = files
        .into_iter()
        .rev()
        .filter(|file| seen.insert(fs::canonicalize(file).unwrap_or_else(|_| file.clone())))
        .collect();
    unique.reverse();
    Ok(unique)
}

/// Reads every model `paths` name (files, or directories of them) into one surface, their
/// samples within `max_bytes` of memory. A file that cannot be read, is not EPSG:4326, or
/// does not fit the budget is an error naming it.
pub fn load(paths: &[PathBuf], max_bytes: usize) -> Result<Terrain, LoadError> {
    let mut models = Vec::new();
    let mut used = 0_usize;
    for file in files(paths)? {
        let fail = |what: String| LoadError(format!("terrain file {}: {what}", file.display()));
        let over = |needed: usize| {
            LoadError(format!(
                "terrain: the models need more than --terrain-max-bytes ({max_bytes} bytes): {} would bring them to {needed} bytes",
                file.display()
            ))
        };
        let left = max_bytes - used;
        let size = fs::metadata(&file).map_err(|error| fail(format!("cannot read: {error}")))?.len();
        if usize::try_from(size).map_or(true, |size| size > left) {
            return Err(over(used.saturating_add(usize::try_from(size).unwrap_or(usize::MAX))));
        }
        let bytes = fs::read(&file).map_err(|error| fail(format!("cannot read: {error}")))?;
        let name = file.file_name().map_or_else(|| file.display().to_string(), |n| n.to_string_lossy().into_owned());
        let grid = if file.extension().is_some_and(|e| e.eq_ignore_ascii_case("hgt")) {
            // Each 2-byte sample takes 4 in memory.
            if bytes.len().saturating_mul(2) > left {
                return Err(over(used.saturating_add(bytes.len().saturating_mul(2))));
            }
            hgt::read(&name, &bytes)
        } else {
            geotiff::read(&name, &bytes, left)
        }
        .map_err(fail)?;
        used += grid.bytes();
        models.push(grid);
    }
    Ok(Terrain::new(models))
}
