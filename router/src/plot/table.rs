//! A plain CSV table (header row, comma-separated, no quoting) read by column name: the summary
//! CSV that `eval --summary-csv` appends to is read this way by the plots.

use std::path::{Path, PathBuf};

#[derive(Debug, Clone)]
pub struct Table {
    pub path: PathBuf,
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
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
