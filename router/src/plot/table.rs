//! A plain CSV table (header row, comma-separated, no quoting) read by column name: the summary
//! CSV that `eval --summary-csv` appends to is read this way by the plots.

use std::path::{Path, PathBuf};

/// A CSV file in memory, cells as text, so the plots can name a missing column or a bad number
/// with its file, row and column.
#[derive(Debug, Clone)]
pub struct Table {
    /// Where it was read from (for error messages).
    pub path: PathBuf,
    /// Column names.
    pub header: Vec<String>,
    /// Data rows, each with one cell per column.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// Reads `path`; errors name the file and the row.
    pub fn read(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header: Vec<String> = lines
            .next()
            .ok_or_else(|| format!("{}: empty file, expected a header row", path.display()))?
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        let mut rows = Vec::new();
        for (i, line) in lines.enumerate() {
            let row: Vec<String> = line.split(',').map(|s| s.trim().to_string()).collect();
            if row.len() != header.len() {
                return Err(format!(
                    "{}: data row {}: expected {} fields, found {}",
                    path.display(),
                    i + 1,
                    header.len(),
                    row.len()
                ));
            }
            rows.push(row);
        }
        Ok(Table {
            path: path.to_path_buf(),
            header,
            rows,
        })
    }

    /// Index of column `name`; the error lists the columns there are.
    pub fn column_index(&self, name: &str) -> Result<usize, String> {
        self.header.iter().position(|h| h == name).ok_or_else(|| {
            format!(
                "{}: no column '{name}' (columns: {})",
                self.path.display(),
                self.header.join(", ")
            )
        })
    }

    /// Column `name` as text.
    pub fn text(&self, name: &str) -> Result<Vec<String>, String> {
        let c = self.column_index(name)?;
        Ok(self.rows.iter().map(|r| r[c].clone()).collect())
    }

    /// Column `name` as numbers; the error names the row.
    pub fn numbers(&self, name: &str) -> Result<Vec<f64>, String> {
        let c = self.column_index(name)?;
        self.rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                r[c].parse::<f64>().map_err(|_| {
                    format!(
                        "{}: data row {}: column '{name}': expected a number, found '{}'",
                        self.path.display(),
                        i + 1,
                        r[c]
                    )
                })
            })
            .collect()
    }
}
