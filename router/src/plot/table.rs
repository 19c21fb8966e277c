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
    /// The file's line number (1-based) of each data row, for messages.
    pub line_of: Vec<usize>,
}

impl Table {
    /// Reads `path`; errors name the file and the line as the loaders do
    /// (`FILE:LINE: ...`, 1-based, the header is line 1). Blank lines are skipped.
    pub fn read(path: &Path) -> Result<Self, String> {
        let text = tdroute_common::load::read_text(path).map_err(|e| e.to_string())?;
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l))
            .filter(|(_, l)| !l.trim().is_empty());
        let header: Vec<String> = lines
            .next()
            .ok_or_else(|| format!("{}: empty file, expected a header row", path.display()))?
            .1
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        let mut rows = Vec::new();
        let mut line_of = Vec::new();
        for (no, line) in lines {
            let row: Vec<String> = line.split(',').map(|s| s.trim().to_string()).collect();
            if row.len() != header.len() {
                return Err(format!(
                    "{}:{no}: expected {} fields as in the header, found {}",
                    path.display(),
                    header.len(),
                    row.len()
                ));
            }
            rows.push(row);
            line_of.push(no);
        }
        Ok(Table {
            path: path.to_path_buf(),
            header,
            rows,
            line_of,
        })
    }

    /// Index of column `name`; the error lists the columns there are.
    pub fn column_index(&self, name: &str) -> Result<usize, String> {
        self.header.iter().position(|h| h == name).ok_or_else(|| {
            format!(
                "{}:1: no column '{name}' (columns: {})",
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

    /// Column `name` as finite numbers; the error names the line (`FILE:LINE: field F:
    /// expected a finite number, found '...'`).
    pub fn numbers(&self, name: &str) -> Result<Vec<f64>, String> {
        let c = self.column_index(name)?;
        self.rows
            .iter()
            .zip(&self.line_of)
            .map(|(r, no)| {
                r[c].parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        format!(
                            "{}:{no}: field {name}: expected a finite number, found '{}'",
                            self.path.display(),
                            r[c]
                        )
                    })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_file_line_as_the_loaders_do() {
        let dir = std::env::temp_dir().join(format!("tdroute-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.csv");
        // Line 1 header, 2 data, 3 blank, 4 data with a bad number, 5 a short row.
        std::fs::write(&p, "a,b\n1,2\n\n3,x\n").unwrap();
        let t = Table::read(&p).unwrap();
        assert_eq!(t.line_of, [2, 4]);
        assert_eq!(t.numbers("a").unwrap(), [1.0, 3.0]);
        assert_eq!(
            t.numbers("b").unwrap_err(),
            format!(
                "{}:4: field b: expected a finite number, found 'x'",
                p.display()
            )
        );
        std::fs::write(&p, "a,b\n1,inf\n").unwrap();
        assert!(Table::read(&p)
            .unwrap()
            .numbers("b")
            .unwrap_err()
            .starts_with(&format!("{}:2: field b", p.display())));
        std::fs::write(&p, "a,b\n1,2\n\n3\n").unwrap();
        assert_eq!(
            Table::read(&p).unwrap_err(),
            format!(
                "{}:4: expected 2 fields as in the header, found 1",
                p.display()
            )
        );
        assert!(t
            .column_index("c")
            .unwrap_err()
            .starts_with(&format!("{}:1: no column 'c'", p.display())));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
