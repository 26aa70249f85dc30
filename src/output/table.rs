//! CSV tables with a header row and units in the column names.

use super::OutputError;
use std::io::Write;
use std::path::Path;

/// A table to write as CSV: the header names carry the units (`speed_kmh`, `frequency_hz`).
pub struct CsvTable {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl CsvTable {
    pub fn new(header: &[&str]) -> CsvTable {
        CsvTable { header: header.iter().map(|s| s.to_string()).collect(), rows: Vec::new() }
    }
    /// Append a row; its length must match the header.
    #[track_caller]
    pub fn push(&mut self, row: Vec<String>) {
        assert_eq!(row.len(), self.header.len(), "row length must match the header");
        self.rows.push(row);
    }
}

/// Write `table` to `path` atomically.
pub fn write_csv(path: &Path, table: &CsvTable) -> Result<(), OutputError> {
    crate::files::atomic::atomic_write_with(path, |w| {
        writeln!(w, "{}", table.header.join(","))?;
        for (i, r) in table.rows.iter().enumerate() {
            if i % 4096 == 0 {
                crate::interrupt::checkpoint("csv-rows");
                crate::files::atomic::poll_interrupt()?;
            }
            writeln!(w, "{}", r.join(","))?;
        }
        Ok(())
    })
    .map_err(OutputError::io(path))
}
