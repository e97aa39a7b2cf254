//! Columns of Arrow IPC (feather v2) files as plain vectors, whatever physical type the
//! writer chose: pandas and pyarrow write floats as float32 or float64, strings as utf8,
//! large utf8, views or dictionaries.

use crate::DatasetError;
use arrow_array::cast::AsArray;
use arrow_array::types::{Float32Type, Float64Type, Int32Type, Int64Type, UInt64Type};
use arrow_array::{Array, RecordBatch};
use std::path::Path;

/// A whole feather file's record batches and the path they came from.
pub struct Table<'a> {
    path: &'a Path,
    batches: Vec<RecordBatch>,
}

impl<'a> Table<'a> {
    /// Reads every record batch of the file (LZ4 or uncompressed buffers).
    pub fn read(path: &'a Path) -> Result<Table<'a>, DatasetError> {
        let file = std::fs::File::open(path).map_err(|e| DatasetError::io(path, e))?;
        let reader = arrow_ipc::reader::FileReader::try_new(std::io::BufReader::new(file), None)
            .map_err(|e| {
                DatasetError::invalid(
                    path,
                    "the file",
                    format!("not an Arrow IPC (feather) file: {e}"),
                )
            })?;
        let batches = reader.collect::<Result<Vec<_>, _>>().map_err(|e| {
            DatasetError::invalid(path, "a record batch", format!("unreadable: {e}"))
        })?;
        Ok(Table { path, batches })
    }

    /// Rows in all.
    pub fn rows(&self) -> usize {
        self.batches.iter().map(RecordBatch::num_rows).sum()
    }

    /// Whether the file has the column.
    pub fn has(&self, name: &str) -> bool {
        self.batches.first().is_some_and(|b| b.schema().column_with_name(name).is_some())
    }

    fn arrays(&self, name: &str) -> Result<Vec<&dyn Array>, DatasetError> {
        self.batches
            .iter()
            .map(|b| {
                b.column_by_name(name).map(|c| c.as_ref()).ok_or_else(|| {
                    DatasetError::invalid(
                        self.path,
                        format!("column {name:?}"),
                        "missing".to_owned(),
                    )
                })
            })
            .collect()
    }

    fn null_at(&self, name: &str, row: usize) -> DatasetError {
        DatasetError::invalid(self.path, format!("row {row}, column {name:?}"), "null".to_owned())
    }

    /// A numeric column as finite f64 (a NaN or infinity is located).
    pub fn f64s(&self, name: &str) -> Result<Vec<f64>, DatasetError> {
        let mut out = Vec::with_capacity(self.rows());
        for array in self.arrays(name)? {
            let start = out.len();
            if let Some(a) = array.as_primitive_opt::<Float64Type>() {
                for (i, v) in a.iter().enumerate() {
                    out.push(v.ok_or_else(|| self.null_at(name, start + i))?);
                }
            } else if let Some(a) = array.as_primitive_opt::<Float32Type>() {
                for (i, v) in a.iter().enumerate() {
                    out.push(f64::from(v.ok_or_else(|| self.null_at(name, start + i))?));
                }
            } else {
                return Err(self.wrong_type(name, array, "a float column"));
            }
        }
        if let Some((row, v)) = out.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(DatasetError::invalid(
                self.path,
                format!("row {row}, column {name:?}"),
                format!("{v} is not a finite number"),
            ));
        }
        Ok(out)
    }

    /// An integer column as i64.
    pub fn i64s(&self, name: &str) -> Result<Vec<i64>, DatasetError> {
        let mut out = Vec::with_capacity(self.rows());
        for array in self.arrays(name)? {
            let start = out.len();
            let null = |i: usize| self.null_at(name, start + i);
            if let Some(a) = array.as_primitive_opt::<Int64Type>() {
                for (i, v) in a.iter().enumerate() {
                    out.push(v.ok_or_else(|| null(i))?);
                }
            } else if let Some(a) = array.as_primitive_opt::<UInt64Type>() {
                for (i, v) in a.iter().enumerate() {
                    let v = v.ok_or_else(|| null(i))?;
                    out.push(i64::try_from(v).map_err(|_| {
                        DatasetError::invalid(
                            self.path,
                            format!("row {}, column {name:?}", start + i),
                            format!("{v} is too large"),
                        )
                    })?);
                }
            } else if let Some(a) = array.as_primitive_opt::<Int32Type>() {
                for (i, v) in a.iter().enumerate() {
                    out.push(i64::from(v.ok_or_else(|| null(i))?));
                }
            } else {
                return Err(self.wrong_type(name, array, "an integer column"));
            }
        }
        Ok(out)
    }

    /// A string column (plain, large, view or dictionary-encoded).
    pub fn strings(&self, name: &str) -> Result<Vec<String>, DatasetError> {
        let mut out = Vec::with_capacity(self.rows());
        for array in self.arrays(name)? {
            let start = out.len();
            let values =
                strings(array).ok_or_else(|| self.wrong_type(name, array, "a string column"))?;
            for (i, v) in values.into_iter().enumerate() {
                out.push(v.ok_or_else(|| self.null_at(name, start + i))?);
            }
        }
        Ok(out)
    }

    fn wrong_type(&self, name: &str, array: &dyn Array, expected: &str) -> DatasetError {
        DatasetError::invalid(
            self.path,
            format!("column {name:?}"),
            format!("has type {}, expected {expected}", array.data_type()),
        )
    }
}

fn strings(array: &dyn Array) -> Option<Vec<Option<String>>> {
    let owned =
        |it: &mut dyn Iterator<Item = Option<&str>>| it.map(|s| s.map(str::to_owned)).collect();
    if let Some(a) = array.as_string_opt::<i32>() {
        return Some(owned(&mut a.iter()));
    }
    if let Some(a) = array.as_string_opt::<i64>() {
        return Some(owned(&mut a.iter()));
    }
    if let Some(a) = array.as_string_view_opt() {
        return Some(owned(&mut a.iter()));
    }
    let dictionary = array.as_any_dictionary_opt()?;
    let values = strings(dictionary.values().as_ref())?;
    let keys = dictionary.normalized_keys();
    Some(
        (0..array.len())
            .map(|i| if array.is_null(i) { None } else { values.get(keys[i]).cloned().flatten() })
            .collect(),
    )
}
