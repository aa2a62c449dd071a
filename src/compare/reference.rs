//! Reading a reference table: the measured or published values a run is compared with, one CSV
//! row per quantity (the layout of `../shared/reference/paper-values.csv`).

use super::CompareError;
use std::path::Path;

/// The columns a reference table must have (others, like the paper's `where in the paper`, are
/// kept as the row's source).
pub const COLUMNS: [&str; 5] = ["quantity", "condition", "with_mat", "without_mat", "unit"];

/// One reference value cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// Empty: the reference gives no value on this side.
    Empty,
    /// A number, in the row's unit.
    Number(f64),
    /// Anything else, e.g. a range `675-688`: kept as written, not compared.
    Text(String),
}

impl Cell {
    fn parse(s: &str) -> Cell {
        let s = s.trim();
        if s.is_empty() {
            Cell::Empty
        } else if let Ok(v) = s.parse::<f64>() {
            Cell::Number(v)
        } else {
            Cell::Text(s.to_string())
        }
    }

    /// The number, if the cell is one.
    pub fn number(&self) -> Option<f64> {
        match self {
            Cell::Number(v) => Some(*v),
            _ => None,
        }
    }
}

/// One row of a reference table.
#[derive(Debug, Clone)]
pub struct Row {
    /// 1-based line of the row in the file (the header is line 1).
    pub line: usize,
    /// What is measured, e.g. `settlement S_v at drop 15`: the key the comparison rules match.
    pub quantity: String,
    /// Under what condition, e.g. `h_d=150 mm`, `h_d=100 and 200 mm`, `lab`, or empty.
    pub condition: String,
    /// The value with the rubber mat, in `unit`.
    pub with_mat: Cell,
    /// The value without the mat, in `unit`.
    pub without_mat: Cell,
    /// The unit the values are written in (`mm`, `kN`, `J`, `%`, `-`).
    pub unit: String,
    /// Where the value comes from (the last column, when there is one).
    pub source: String,
}

impl Row {
    /// The drop heights the condition names [m] (`h_d=100 and 200 mm` gives 0.1 and 0.2); `None`
    /// when the condition names none, and the row holds for any height.
    pub fn heights(&self) -> Option<Vec<f64>> {
        let (_, rest) = self.condition.split_once("h_d=")?;
        let (numbers, _) = rest.split_once("mm")?;
        let heights: Vec<f64> = numbers
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|w| !w.is_empty() && *w != "and")
            .map_while(|w| w.parse::<f64>().ok())
            .map(|mm| mm * 1e-3)
            .collect();
        (!heights.is_empty()).then_some(heights)
    }
}

/// Reads every row of the reference table at `path`.
pub fn read(path: &Path) -> Result<Vec<Row>, CompareError> {
    let err = |source: csv::Error| CompareError::Reference { path: path.to_path_buf(), source };
    let mut reader = csv::ReaderBuilder::new().flexible(true).from_path(path).map_err(err)?;
    let header = reader.headers().map_err(err)?.clone();
    let column = |name: &str| header.iter().position(|h| h.trim() == name);
    let missing: Vec<&str> = COLUMNS.iter().copied().filter(|c| column(c).is_none()).collect();
    if !missing.is_empty() {
        return Err(CompareError::ReferenceColumns { path: path.to_path_buf(), missing: missing.join(", ") });
    }
    let [q, c, w, wo, u] = COLUMNS.map(|name| column(name).unwrap_or_default());
    let source_column = (header.len() > COLUMNS.len()).then(|| header.len() - 1);
    let mut rows = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(err)?;
        let field = |k: usize| record.get(k).unwrap_or("").trim().to_string();
        if field(q).is_empty() {
            continue;
        }
        rows.push(Row {
            line: i + 2,
            quantity: field(q),
            condition: field(c),
            with_mat: Cell::parse(&field(w)),
            without_mat: Cell::parse(&field(wo)),
            unit: field(u),
            source: source_column.map(field).unwrap_or_default(),
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(condition: &str) -> Row {
        Row {
            line: 2,
            quantity: "q".into(),
            condition: condition.into(),
            with_mat: Cell::Empty,
            without_mat: Cell::Empty,
            unit: "mm".into(),
            source: String::new(),
        }
    }

    #[test]
    fn conditions_name_their_drop_heights() {
        assert_eq!(row("h_d=150 mm").heights(), Some(vec![0.15]));
        assert_eq!(row("h_d=150 mm drop 15").heights(), Some(vec![0.15]));
        assert_eq!(row("h_d=100 and 200 mm").heights(), Some(vec![0.1, 0.2]));
        assert_eq!(row("lab").heights(), None);
        assert_eq!(row("").heights(), None);
    }

    #[test]
    fn cells_are_numbers_ranges_or_empty() {
        assert_eq!(Cell::parse(" 65.18 "), Cell::Number(65.18));
        assert_eq!(Cell::parse("675-688"), Cell::Text("675-688".into()));
        assert_eq!(Cell::parse(""), Cell::Empty);
    }
}
