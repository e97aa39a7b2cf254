//! The checks of a frames file as a whole: its top-level keys, duplicate frame ids, and the
//! list of problems (capped at [`MAX_PROBLEMS`], the rest counted).

use super::{FrameProblem, MAX_PROBLEMS, Parsed};
use crate::error::{FramesError, Problem};
use crate::json;
use crate::spec::{self, FORMAT, Type};
use crate::split::Item;
use std::collections::HashSet;

/// The file-wide part of validation: the top-level keys, duplicate frame ids, the problem list.
#[derive(Default)]
pub(super) struct FileCheck {
    problems: Vec<Problem>,
    total: usize,
    pub(super) n_frames: usize,
    ids: HashSet<String>,
    keys: Vec<String>,
}

impl FileCheck {
    fn problem(
        &mut self,
        frame: Option<String>,
        object: Option<String>,
        field: String,
        message: String,
    ) {
        self.total += 1;
        if self.problems.len() < MAX_PROBLEMS {
            self.problems.push(Problem { frame, object, field, message });
        }
    }

    /// Records a frame's problems; gives the frame back while the file has none.
    pub(super) fn accept<T>(&mut self, parsed: Parsed<T>) -> Option<T> {
        let duplicate = parsed.id.as_ref().is_some_and(|id| !self.ids.insert(id.clone()));
        if duplicate {
            self.problem(
                Some(parsed.label.clone()),
                None,
                "id".into(),
                "duplicate frame id".into(),
            );
        }
        match parsed.value {
            Ok(value) => (self.total == 0).then_some(value),
            Err(found) => {
                for FrameProblem { object, field, message } in found {
                    self.problem(Some(parsed.label.clone()), object, field, message);
                }
                None
            }
        }
    }

    pub(super) fn top_level(&mut self, item: Item) {
        let key = match &item {
            Item::Entry { key, .. } => key.clone(),
            Item::FramesArray => "frames".to_owned(),
            Item::Frame(_) => return,
        };
        if self.keys.contains(&key) {
            self.problem(None, None, key, "duplicate key".into());
            return;
        }
        self.keys.push(key.clone());
        let Item::Entry { value, .. } = item else { return };
        let mut found = Vec::new();
        match (key.as_str(), json::parse(&value.bytes)) {
            (_, Err(e)) => {
                let (line, column) = value.position(e.offset);
                found.push((key.clone(), format!("line {line}, column {column}: {}", e.message)));
            }
            ("format", Ok(v)) => spec::check(&v, &Type::Const(FORMAT), "format", &mut found),
            ("frames", Ok(v)) => found.push((
                "frames".into(),
                format!("expected an array of frames, found {}", v.type_name()),
            )),
            (_, Ok(_)) => {
                found.push((key.clone(), "unknown field, expected one of: format, frames".into()))
            }
        }
        for (field, message) in found {
            self.problem(None, None, field, message);
        }
    }

    pub(super) fn finish(mut self) -> Result<usize, FramesError> {
        for field in ["format", "frames"] {
            if !self.keys.iter().any(|k| k == field) {
                self.problem(None, None, field.into(), "missing required field".into());
            }
        }
        if self.total > 0 {
            return Err(FramesError::Invalid { problems: self.problems, total: self.total });
        }
        Ok(self.n_frames)
    }
}
